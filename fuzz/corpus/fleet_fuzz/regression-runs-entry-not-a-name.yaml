scenario: scenario.yaml
discovery: unicast
security: certs
netns: {subnet: 10.231.0, block_multicast: false}
hosts:
  - {name: sim, kind: netns, runs: [sim]}
  - {name: auv1, kind: netns, address: 10.231.0.11, runs: ["agen":1"]}
  - {name: shore, kind: ssh, ssh: ops@10.0.0.5, address: 10.0.0.2}
  - {kind: pause, process: "agent:1", at_s: 50, resume_after_wall_s: 6}
