#!/usr/bin/env python3
"""The acoustic path against per-measurement DDS gossip at modem rates.

usage: acoustic_bench.py TOOL SRC [--duration S] [--rates 80,600,5000]
                         [--scenarios vortex,channel3d] [--planner P] [--domain D]

For each scenario, with its own planner unless --planner says otherwise
(the vortex's lawnmower leaves the basin after a minute), it runs, with
`auvmap-tool run` in lockstep at most 20x real time:
  - a reference with the comms model off: everything shared at once;
  - for each rate R (bit/s per vehicle), the vehicles submerged for the
    whole mission (no IP path between them or to the shore station), and
      acoustic: modems at R bit/s on one shared medium (TDMA), frames of
        32 bytes at 80 bit/s, 64 at 600 and 256 above (typical modem
        packets), the measurements quantised (common/acoustic);
      DDS: today's per-measurement gossip over the range-limited links,
        each vehicle held to a sending budget of R/8 bytes per second
        (the budget per vehicle, not shared: more than a shared medium
        leaves each vehicle).
Reported: each agent's map information (its share of the best
attainable) at 120 s, 240 s and the end, as a share of the reference
field server's at that time (the mean over the agents); the share of the
peers' measurements each agent holds at the end; and the bytes the fleet
sent per measurement shared with all peers (the peers' holdings over
n - 1; acoustic: whole frames; DDS: the samples' serialized sizes,
without RTPS headers).
"""
import argparse
import json
import os
import re
import sqlite3
import subprocess
import sys
import tempfile

FRAME = {80: 32, 600: 64}


def scenario_text(src, name, comms):
    base = open(os.path.join(src, "scenarios", name + ".yaml")).read()
    base = base[: base.index("\ncomms:")] + "\n"
    return base + comms


def run(tool, src, yaml, out, duration, domain, planner):
    path = out + ".yaml"
    open(path, "w").write(yaml)
    cmd = [tool, "run", path] + (["--planner", planner] if planner else []) + ["--duration", str(duration), "--pace", "20", "--domain",
           str(domain), "--out", out, "--vehicles-dir", os.path.join(src, "vehicles"), "--no-progress"]
    r = subprocess.run(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, timeout=1800)
    if r.returncode != 0:
        sys.exit("acoustic_bench: %s exited %d:\n%s" % (" ".join(cmd), r.returncode, r.stderr[-2000:]))


def reference_series(out):
    db = sqlite3.connect(out + "/measurements.sqlite")
    return dict(db.execute("SELECT CAST(ROUND(t) AS INTEGER), share FROM metrics").fetchall())


def agents(out):
    """Per agent: progress shares by time, peers held, bytes sent."""
    res = {}
    for f in sorted(os.listdir(out + "/logs")):
        m = re.match(r"auvmap-agent-(\d+)\.log$", f)
        if not m:
            continue
        log = open(os.path.join(out, "logs", f)).read()
        a = {"share": {}, "bytes": 0, "peers": 0, "own": 0}
        for t, share in re.findall(r"progress at t = ([0-9.]+) s: information share ([0-9.e+-]+)", log):
            a["share"][int(round(float(t)))] = float(share)
        fin = re.search(r"finished: held \d+ measurements \(own (\d+), peers (\d+)\)", log)
        a["own"], a["peers"] = int(fin.group(1)), int(fin.group(2))
        ac = re.search(r"frames sent \d+ \((\d+) bytes", log)
        dds = re.search(r"sending budget [0-9.]+ bytes/s: \d+ .*?; (\d+) bytes sent", log)
        a["bytes"] = int(ac.group(1)) if ac else int(dds.group(1)) if dds else 0
        a["quantised"] = int(re.search(r"held quantised (\d+)", log).group(1)) if ac else 0
        res[int(m.group(1))] = a
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tool")
    ap.add_argument("src")
    ap.add_argument("--duration", type=int, default=300)
    ap.add_argument("--rates", default="80,600,5000")
    ap.add_argument("--scenarios", default="vortex,channel3d")
    ap.add_argument("--domain", type=int, default=160)
    ap.add_argument("--planner", default="", help="nmpc | lawnmower (default: each scenario's)")
    o = ap.parse_args()
    work = tempfile.mkdtemp(prefix="auvmap-acoustic-bench-")
    domain = o.domain
    times = [t for t in (120, 240) if t < o.duration] + [o.duration]  # the agents' progress lines come every 60 s
    print("| scenario | path | rate | info at %s (of the reference) | peers' measurements held | bytes per measurement shared with all |"
          % ", ".join("%d s" % t for t in times))
    print("| --- | --- | ---: | ---: | ---: | ---: |")
    for name in o.scenarios.split(","):
        ref_out = os.path.join(work, name + "-reference")
        run(o.tool, o.src, scenario_text(o.src, name, "comms: {enabled: false}\n"), ref_out, o.duration, domain, o.planner)
        domain += 1
        ref = reference_series(ref_out)
        ref_at = [ref.get(t) or ref[max(k for k in ref if k <= t)] for t in times]
        print("| %s | reference (comms off) | - | %s | 100%% | - |" % (name, ", ".join("%.3f" % r for r in ref_at)))
        for rate in [int(r) for r in o.rates.split(",")]:
            for path in ("acoustic", "dds"):
                comms = ("comms:\n  enabled: true\n  range_m: 1000\n  loss_at_range: 0.2\n  shore_m: [-5000, 0, 0]\n")
                if path == "acoustic":
                    comms += "  modem: {bit_rate_bps: %d, frame_bytes: %d}\n" % (rate, FRAME.get(rate, 256))
                else:
                    comms += "  bandwidth_bytes_s: %g\n" % (rate / 8.0)
                out = os.path.join(work, "%s-%s-%d" % (name, path, rate))
                run(o.tool, o.src, scenario_text(o.src, name, comms), out, o.duration, domain, o.planner)
                domain += 1
                ag = agents(out)
                n = len(ag)
                own_total = sum(a["own"] for a in ag.values())
                shares = []
                for t, r in zip(times, ref_at):
                    vals = [a["share"].get(t, 0.0) for a in ag.values()]
                    shares.append(sum(vals) / n / r if r > 0 else 0.0)
                held = sum(a["peers"] for a in ag.values()) / float(sum(own_total - a["own"] for a in ag.values()))
                # A measurement is shared once every peer holds it: the peers'
                # holdings over n - 1 count the measurements shared with all.
                shared = sum(a["peers"] for a in ag.values()) / float(n - 1)
                per = sum(a["bytes"] for a in ag.values()) / shared if shared else float("nan")
                label = "acoustic, %d-byte frames" % FRAME.get(rate, 256) if path == "acoustic" else "DDS, %g B/s each" % (
                    rate / 8.0)
                print("| %s | %s | %d bit/s | %s | %.0f%% | %.1f |" % (
                    name, label, rate, ", ".join("%.0f%%" % (100 * s) for s in shares), 100 * held, per))
                sys.stdout.flush()
    print("\nruns in %s" % work)


if __name__ == "__main__":
    main()
