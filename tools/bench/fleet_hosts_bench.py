#!/usr/bin/env python3
"""A fleet over many hosts: discovery by initial peers against a discovery server.

usage: fleet_hosts_bench.py TOOL SRC [--agents 64] [--hosts 8] [--discovery unicast,server]
                            [--planner lawnmower] [--duration S] [--domain D]

Runs paper65 (the paper's grid) with N vehicles, their agents spread over
H network-namespace hosts (`auvmap-tool fleet`, root), the simulator and
the field server on two hosts of their own, multicast dropped in every
namespace, in lockstep, once per discovery kind:
  - unicast: Fast DDS's simple discovery with every host as an initial peer;
  - server: every process a client of a Fast DDS discovery server on the
    field server's host.
For each it reports the wall time to the mission's start and the whole run,
the real-time factor, the UDP packets and bytes the hosts sent to DDS's
discovery ports (the fleet's nftables counters) and to its data ports, and
whether every participant was discovered (every agent holds every vehicle's
measurements), nothing was lost and every map checksum is equal.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fleet_bench import scenario_text  # noqa: E402


def fleet_text(scenario, n, hosts, discovery):
    lines = ["scenario: %s" % scenario, "discovery: %s" % discovery, "netns: {block_multicast: true}", "hosts:",
             "  - {name: sim, kind: netns, runs: [sim]}", "  - {name: shore, kind: netns, runs: [fieldserver]}"]
    for h in range(hosts):
        agents = ", ".join('"agent:%d"' % (i + 1) for i in range(n) if i % hosts == h)
        if agents:
            lines.append("  - {name: h%d, kind: netns, runs: [%s]}" % (h + 1, agents))
    return "\n".join(lines) + "\n"


def run(tool, src, work, n, hosts, discovery, planner, duration, domain):
    scenario = os.path.join(work, "paper65-%d.yaml" % n)
    if not os.path.exists(scenario):
        open(scenario, "w").write(scenario_text(src, n))
    fleet = os.path.join(work, "fleet-%s.yaml" % discovery)
    open(fleet, "w").write(fleet_text(scenario, n, hosts, discovery))
    out = os.path.join(work, discovery)
    cmd = [tool, "fleet", fleet, "--planner", planner, "--duration", str(duration), "--domain", str(domain), "--out", out,
           "--vehicles-dir", os.path.join(src, "vehicles"), "--deploy-dir", os.path.join(src, "deploy"), "--http", "off",
           "--no-progress"]
    r = subprocess.run(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, timeout=7200)
    if r.returncode != 0:
        sys.exit("fleet_hosts_bench: %s exited %d:\n%s" % (" ".join(cmd), r.returncode, r.stderr[-3000:]))
    s = json.load(open(out + "/summary.json"))
    sent = s["network"]["sent_by_host"].values()
    total = {k: {u: sum(h[k][u] for h in sent) for u in ("packets", "bytes")} for k in ("discovery", "data")}
    m = s["measurements"]
    taken = m["taken_total"]
    known = m["per_agent_known"]
    return {
        "start_s": s["wall_time_s"] - s["sim_wall_time_s"],
        "wall_s": s["wall_time_s"],
        "rtf": s["realtime_factor"],
        "total": total,
        "sim_s": s["sim_time_s"],
        "everyone": "yes" if len(known) == n and all(v == taken for v in known.values()) else "NO",
        "ok": "yes (%d)" % taken if m["fieldserver"] == taken and all(v == taken for v in known.values()) else "NO",
        "equal": "yes" if len(set(s["map_checksums"].values())) == 1 and len(s["map_checksums"]) == n + 1 else "NO",
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tool")
    ap.add_argument("src")
    ap.add_argument("--agents", type=int, default=64)
    ap.add_argument("--hosts", type=int, default=8)
    ap.add_argument("--discovery", default="unicast,server")
    ap.add_argument("--planner", default="lawnmower")
    ap.add_argument("--duration", type=float, default=60)
    ap.add_argument("--domain", type=int, default=210)
    a = ap.parse_args()
    if os.geteuid() != 0:
        sys.exit("fleet_hosts_bench: network namespaces need root")
    print("| discovery | agents on hosts | wall s to the start | wall s in all | real-time factor "
          "| discovery packets (MB) | per agent per sim s | data packets (MB) | per agent per sim s "
          "| every participant discovered | nothing lost (measurements) | checksums equal |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as work:
        domain = a.domain
        for kind in a.discovery.split(","):
            o = run(a.tool, a.src, work, a.agents, a.hosts, kind, a.planner, a.duration, domain)
            domain += 1
            d, u = o["total"]["discovery"], o["total"]["data"]
            per = lambda p: p / o["sim_s"] / a.agents  # noqa: E731
            print("| %s | %d on %d | %.0f | %.0f | %.2f | %d (%.1f) | %.1f | %d (%.1f) | %.1f | %s | %s | %s |" %
                  (kind, a.agents, a.hosts, o["start_s"], o["wall_s"], o["rtf"], d["packets"], d["bytes"] / 1e6,
                   per(d["packets"]), u["packets"], u["bytes"] / 1e6, per(u["packets"]), o["everyone"], o["ok"],
                   o["equal"]), flush=True)


if __name__ == "__main__":
    main()
