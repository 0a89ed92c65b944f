#!/usr/bin/env python3
"""Fleets of growing size on one host: what each agent costs.

usage: fleet_bench.py TOOL SRC [--sizes 8,16,32,64] [--planners lawnmower,nmpc]
                      [--duration S] [--domain D]

For each planner and fleet size N it runs paper65 (the paper's 65 x 43 x 16
grid) with N vehicles spread along its inflow edge at three depths, with
`auvmap-tool run` in lockstep as fast as the processes go, for the
duration (60 s by default), and reports:
  - the real-time factor (simulated seconds per wall second);
  - CPU seconds per simulated second per agent (user and system, from the
    launcher's wait4 of each agent), and the simulator's;
  - the peak resident memory of an agent (the largest) and of the field
    server;
  - UDP datagrams sent on this host per agent per simulated second (the
    kernel's Udp OutDatagrams over the run: run nothing else meanwhile);
  - whether nothing was lost (every measurement taken is in every agent's
    map and in the store) and every map checksum is equal.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def scenario_text(src, n):
    base = open(os.path.join(src, "scenarios", "paper65.yaml")).read()
    head = base[: base.index("\nvehicles:")] + "\nvehicles:\n"
    tail = base[base.index("\nplanner:"):]
    rows = []
    for i in range(n):
        y = 10 + (195.0 * i) / max(1, n - 1)
        z = (6, 16, 26)[i % 3]
        rows.append("  - {id: %d, start_m: [10, %.1f, %d], heading_deg: 0}" % (i + 1, y, z))
    return head + "\n".join(rows) + tail


def udp_out():
    for line in open("/proc/net/snmp"):
        if line.startswith("Udp:") and "OutDatagrams" not in line:
            return int(line.split()[4])
    return 0


def run(tool, src, work, n, planner, duration, domain):
    path = os.path.join(work, "paper65-%d.yaml" % n)
    open(path, "w").write(scenario_text(src, n))
    out = os.path.join(work, "%s-%d" % (planner, n))
    cmd = [tool, "run", path, "--planner", planner, "--duration", str(duration), "--domain", str(domain), "--out", out,
           "--vehicles-dir", os.path.join(src, "vehicles"), "--http", "off", "--no-progress"]
    before = udp_out()
    r = subprocess.run(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, timeout=7200)
    sent = udp_out() - before
    if r.returncode != 0:
        sys.exit("fleet_bench: %s exited %d:\n%s" % (" ".join(cmd), r.returncode, r.stderr[-2000:]))
    s = json.load(open(out + "/summary.json"))
    sim_s = s["sim_time_s"]
    procs = s["processes"]
    agents = [p for p in procs if p["name"].startswith("auvmap-agent")]
    sim = [p for p in procs if p["name"] == "auvmap-sim"][0]
    fs = [p for p in procs if p["name"] == "auvmap-fieldserver"][0]
    m = s["measurements"]
    taken = m["taken_total"]
    held = all(v == taken for v in m["per_agent_known"].values()) and m["fieldserver"] == taken
    equal = len(set(s["map_checksums"].values())) == 1
    return {
        "rtf": s["realtime_factor"],
        "cpu_agent": sum(p["cpu_s"] for p in agents) / sim_s / len(agents),
        "cpu_sim": sim["cpu_s"] / sim_s,
        "rss_agent": max(p["peak_rss_mb"] for p in agents),
        "rss_fs": fs["peak_rss_mb"],
        "udp": sent / sim_s / len(agents),
        "ok": "yes (%d)" % taken if held else "NO (%s)" % m,
        "equal": "yes" if equal else "NO",
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tool")
    ap.add_argument("src")
    ap.add_argument("--sizes", default="8,16,32,64")
    ap.add_argument("--planners", default="lawnmower,nmpc")
    ap.add_argument("--duration", type=float, default=60)
    ap.add_argument("--domain", type=int, default=200)
    a = ap.parse_args()
    print("| planner | agents | real-time factor | CPU s per sim s per agent | simulator's | peak memory per agent (MB) "
          "| field server's | UDP datagrams per agent per sim s | nothing lost (measurements) | checksums equal |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |")
    with tempfile.TemporaryDirectory() as work:
        domain = a.domain
        for planner in a.planners.split(","):
            for n in [int(x) for x in a.sizes.split(",")]:
                o = run(a.tool, a.src, work, n, planner, a.duration, domain)
                domain += 1
                print("| %s | %d | %.2f | %.3f | %.3f | %.1f | %.1f | %.0f | %s | %s |" %
                      (planner, n, o["rtf"], o["cpu_agent"], o["cpu_sim"], o["rss_agent"], o["rss_fs"], o["udp"], o["ok"],
                       o["equal"]), flush=True)


if __name__ == "__main__":
    main()
