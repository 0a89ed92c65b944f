# The vortex mission on seven test hosts of this machine: one network
# namespace per host (auvmap fleet creates and removes them; it needs
# root), the simulator, five vehicles and the shore station.
scenario: ../../scenarios/vortex.yaml
discovery: unicast
netns: {subnet: 10.231.0, block_multicast: true}
hosts:
  - {name: sim, kind: netns, runs: [sim]}
  - {name: auv1, kind: netns, runs: ["agent:1"]}
  - {name: auv2, kind: netns, runs: ["agent:2"]}
  - {name: auv3, kind: netns, runs: ["agent:3"]}
  - {name: auv4, kind: netns, runs: ["agent:4"]}
  - {name: auv5, kind: netns, runs: ["agent:5"]}
  - {name: shore, kind: netns, runs: [fieldserver]}
faults:
  - {kind: cut, between: [auv1, "*"], from_s: 60, until_s: 120}
