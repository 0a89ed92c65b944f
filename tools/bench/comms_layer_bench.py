#!/usr/bin/env python3
"""The NMPC's communication-range layer against the comms model.

usage: comms_layer_bench.py TOOL SRC [--scenario F] [--weights 0,1,10]
                            [--seeds 1-5] [--latency 10] [--json FILE]
                            [--out DIR] [--domain D]

For each weight (planner.alpha_comms, 0: the layer off) and seed it runs
the scenario (default tests/data/fleet3-touch.yaml: three vehicles beside
a shore gateway at a corner of a 600 m square, modems of 150 m range) with
`auvmap-tool run` and reads, from the run's files:
  - where each vehicle was at each second: the positions its own
    measurements were taken at (its journal);
  - each vehicle's share of the mission within the modems' range of a
    peer or of the gateway ("in touch"), and within a chain of such links
    to the gateway ("linked");
  - how many of the fleet's measurements the field server stored within
    LATENCY seconds of their being taken (the store's received_t, on the
    mission clock): what reached the shore in real time; and how many it
    held at the end;
  - the share of the grid's columns (north and east cells) the fleet
    took a measurement in: what keeping in touch costs the survey.
The modems' range and the gateway come from the scenario's `comms:` line
(range_m, shore_m), the grid from its `grid:` line. Prints a table (mean and range over the seeds);
--json writes every run's figures.
"""
import argparse
import json
import math
import os
import re
import sqlite3
import subprocess
import sys
import tempfile


def seeds_of(text):
    if "-" in text:
        lo, hi = text.split("-", 1)
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def comms_of(path):
    """The modems' range and the gateway from the scenario's comms line."""
    text = open(path).read()
    line = re.search(r"^comms:.*$", text, re.M)
    if not line:
        sys.exit("comms_layer_bench: %s: no 'comms:' line" % path)
    rng = re.search(r"range_m:\s*([0-9.eE+-]+)", line.group(0))
    shore = re.search(r"shore_m:\s*\[([^\]]*)\]", line.group(0))
    if not rng or not shore:
        sys.exit("comms_layer_bench: %s: the comms line must give range_m and shore_m in one line: %s" %
                 (path, line.group(0)))
    gateway = tuple(float(v) for v in shore.group(1).split(","))
    if len(gateway) != 3:
        sys.exit("comms_layer_bench: %s: comms.shore_m = [%s]: must hold 3 numbers" % (path, shore.group(1)))
    return float(rng.group(1)), gateway


def grid_of(path):
    """Cells and spacing (north, east) from the scenario's grid line."""
    line = re.search(r"^grid:.*$", open(path).read(), re.M)
    cells = line and re.search(r"cells:\s*\[([^\]]*)\]", line.group(0))
    spacing = line and re.search(r"spacing_m:\s*\[([^\]]*)\]", line.group(0))
    origin = line and re.search(r"origin_m:\s*\[([^\]]*)\]", line.group(0))
    if not (cells and spacing and origin):
        sys.exit("comms_layer_bench: %s: the grid line must give cells, spacing_m and origin_m in one line" % path)
    return ([int(v) for v in cells.group(1).split(",")][:2], [float(v) for v in spacing.group(1).split(",")][:2],
            [float(v) for v in origin.group(1).split(",")][:2])


def with_weight(text, weight, path):
    out, n = re.subn(r"(alpha_comms:\s*)[0-9.eE+-]+", r"\g<1>%g" % weight, text)
    if n != 1:
        sys.exit("comms_layer_bench: %s: planner.alpha_comms must appear once (found %d)" % (path, n))
    return out


def held(path):
    db = sqlite3.connect(path)
    n, distinct = db.execute("SELECT COUNT(*), COUNT(DISTINCT origin * 4294967296 + seq) FROM measurement").fetchone()
    if n != distinct:
        sys.exit("comms_layer_bench: %s holds a measurement twice (%d rows, %d distinct)" % (path, n, distinct))
    return db


def linked_to(points, gateway, rng):
    """The vehicles with a chain of links within range to the gateway."""
    reached, frontier = set(), [gateway]
    while frontier:
        f = frontier.pop()
        for b, p in points.items():
            if b not in reached and math.dist(p, f) <= rng:
                reached.add(b)
                frontier.append(p)
    return reached


def figures(run_dir, rng, gateway, latency, grid):
    journals = sorted(f for f in os.listdir(run_dir + "/journals") if re.fullmatch(r"agent-\d+\.db", f))
    at = {}
    for f in journals:
        a = int(f[6:-3])
        db = held(os.path.join(run_dir, "journals", f))
        at[a] = {round(t): (x, y, z) for t, x, y, z in
                 db.execute("SELECT t, px, py, pz FROM measurement WHERE origin = ?", (a,))}
    touch = {}
    for a, track in at.items():
        near = sum(any(math.dist(p, q) <= rng for q in [gateway] + [at[b][t] for b in at if b != a and t in at[b]])
                   for t, p in track.items())
        touch[a] = near / max(1, len(track))
    common = set.intersection(*(set(track) for track in at.values()))
    linked = {a: 0 for a in at}
    for t in common:
        for b in linked_to({a: at[a][t] for a in at}, gateway, rng):
            linked[b] += 1
    (ni, nj), (di, dj), (oi, oj) = grid
    columns = {(int((p[0] - oi) // di), int((p[1] - oj) // dj)) for track in at.values() for p in track.values()}
    columns = {c for c in columns if 0 <= c[0] < ni and 0 <= c[1] < nj}
    store = held(run_dir + "/measurements.sqlite")
    live = store.execute("SELECT COUNT(*) FROM measurement WHERE received_t - t <= ?", (latency,)).fetchone()[0]
    stored = store.execute("SELECT COUNT(*) FROM measurement").fetchone()[0]
    return {"in_touch": {str(a): touch[a] for a in sorted(touch)},
            "linked": {str(a): linked[a] / max(1, len(common)) for a in sorted(linked)},
            "taken": sum(len(track) for track in at.values()), "live": live, "stored": stored,
            "columns": len(columns) / (ni * nj)}


def spread(values, fmt):
    values = list(values)
    mean = sum(values) / len(values)
    if len(values) == 1:
        return fmt % mean
    return (fmt + " (" + fmt + " to " + fmt + ")") % (mean, min(values), max(values))


def main():
    ap = argparse.ArgumentParser(description="the NMPC's communication-range layer against the comms model")
    ap.add_argument("tool")
    ap.add_argument("src")
    ap.add_argument("--scenario", default=None, help="default: tests/data/fleet3-touch.yaml")
    ap.add_argument("--weights", default="0,1,10", help="planner.alpha_comms values, comma-separated")
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--latency", type=float, default=10.0, help="s: stored this soon after being taken is real time")
    ap.add_argument("--json", default=None)
    ap.add_argument("--out", default=None, help="keep the runs here (default: a temporary directory)")
    ap.add_argument("--domain", type=int, default=186)
    a = ap.parse_args()
    scenario = a.scenario or os.path.join(a.src, "tests", "data", "fleet3-touch.yaml")
    rng, gateway = comms_of(scenario)
    grid = grid_of(scenario)
    text = open(scenario).read()
    weights = [float(w) for w in a.weights.split(",")]
    seeds = seeds_of(a.seeds)
    out = a.out or tempfile.mkdtemp(prefix="comms-layer-")
    os.makedirs(out, exist_ok=True)
    runs = []
    domain = a.domain
    for w in weights:
        for seed in seeds:
            name = os.path.join(out, "w%g-s%d" % (w, seed))
            open(name + ".yaml", "w").write(with_weight(text, w, scenario))
            cmd = [a.tool, "run", name + ".yaml", "--seed", str(seed), "--domain", str(domain), "--out", name,
                   "--vehicles-dir", os.path.join(a.src, "vehicles"), "--http", "off", "--no-progress"]
            domain += 1
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=1200)
            if r.returncode != 0:
                sys.exit("comms_layer_bench: %s exited %d:\n%s" % (" ".join(cmd), r.returncode, r.stderr[-2000:]))
            f = figures(name, rng, gateway, a.latency, grid)
            f.update({"weight": w, "seed": seed})
            runs.append(f)
            print("alpha_comms %g, seed %d: in touch %s; linked %s; stored within %g s %d of %d, by the end %d; "
                  "columns measured %.1f%%" %
                  (w, seed, ", ".join("%.2f" % v for v in f["in_touch"].values()),
                   ", ".join("%.2f" % v for v in f["linked"].values()), a.latency, f["live"], f["taken"],
                   f["stored"], 100.0 * f["columns"]), file=sys.stderr)
    print("| alpha_comms | least share in touch | share linked to the gateway | stored within %g s | stored by the end "
          "| columns measured |" % a.latency)
    print("| ---: | ---: | ---: | ---: | ---: | ---: |")
    for w in weights:
        mine = [f for f in runs if f["weight"] == w]
        print("| %g | %s | %s | %s | %s | %s |" % (
            w, spread((min(f["in_touch"].values()) for f in mine), "%.2f"),
            spread((sum(f["linked"].values()) / len(f["linked"]) for f in mine), "%.2f"),
            spread((100.0 * f["live"] / f["taken"] for f in mine), "%.0f%%"),
            spread((100.0 * f["stored"] / f["taken"] for f in mine), "%.0f%%"),
            spread((100.0 * f["columns"] for f in mine), "%.1f%%")))
    print("(%s, seeds %s, modems' range %g m, gateway at %s)" % (os.path.basename(scenario), a.seeds, rng, list(gateway)))
    if a.json:
        json.dump({"scenario": scenario, "range_m": rng, "gateway": gateway, "latency_s": a.latency, "runs": runs},
                  open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
