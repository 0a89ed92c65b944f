#!/usr/bin/env python3
"""Missions on a forecast that is not the truth.

usage: flow_error_bench.py MISSION_BENCHMARK SRC [--scenarios vortex,channel3d]
                           [--errors 0,0.1,0.3] [--durations shipped,900]
                           [--seed N] [--error-seed N]

For each scenario (at its shipped seed, and at each of the durations:
"shipped" or seconds) and each flow error F it
runs the one-process mission (the simulator's world, ideal gossip) with
the lawnmower and the shipped NMPC, the agents' maps and planners carried
with the true flow plus a seeded random error whose RMS speed over the map
grid is F times the flow's (forecast.error.fraction; its length scale is
the scenario's cell size times 8, at least 10 m), first with the map
unaware of the error (no stated uncertainty), then with the matching
stated uncertainty (forecast.uncertainty_m_s = the error's RMS speed,
uncertainty_time_s = its length scale over the flow's RMS speed: the time
the error goes on pushing the same water).
Reported at the end of the mission: the share of the prior variance
removed, region information (share of the best attainable, capped per
cell at the sensor's noise), RMSE against the truth, and consistency (the mean
normalised squared error of the measured cells, those under half the prior
variance; 1 is honest; "-" while there are none).
"""
import argparse
import os
import re
import subprocess
import sys

PLANNERS = [("lawnmower", "lawnmower"), ("NMPC", "nmpc, variable horizon")]


def run(bench, src, scenario, duration, fraction, length, matched, label, seed, error_seed):
    cmd = [bench, "--scenario", os.path.join(src, "scenarios", scenario + ".yaml"), "--only", label]
    if duration != "shipped":
        cmd += ["--duration", duration]
    if fraction > 0:
        cmd += ["--flow-error", str(fraction), "--flow-error-length", str(length), "--flow-error-seed", str(error_seed)]
        if matched:
            cmd += ["--flow-uncertainty", "match", "--uncertainty-time", "match"]
    if seed:
        cmd += ["--seed", str(seed)]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=3600)
    if r.returncode != 0:
        sys.exit("flow_error_bench: %s exited %d:\n%s" % (" ".join(cmd), r.returncode, r.stderr[-2000:]))
    rms = re.search(r"random ([0-9.e-]+) m/s RMS", r.stdout)
    tau = re.search(r"flow uncertainty [0-9.e-]+ m/s over ([0-9.e+-]+) s", r.stdout)
    seconds = re.search(r"vehicles?, ([0-9.]+) s,", r.stdout).group(1)
    row = [l for l in r.stdout.splitlines() if l.startswith(label)][-1]
    # The variance removed and the region information, then (after the
    # solve time) RMSE and consistency.
    removed, info = re.search(r"([0-9.]+%)\s+([0-9.]+%)", row[len(label):]).groups()
    # (consistency "-": no cell counts as measured)
    rmse, nees = re.search(r"ms\s+([0-9.]+)\s+([0-9.]+|-)\s", row).groups()
    return {"seconds": seconds, "removed": removed, "info": info, "rmse": rmse, "nees": nees,
            "rms": float(rms.group(1)) if rms else 0.0, "tau": float(tau.group(1)) if tau else 0.0}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bench")
    ap.add_argument("src")
    ap.add_argument("--scenarios", default="vortex,channel3d")
    ap.add_argument("--errors", default="0,0.1,0.3")
    ap.add_argument("--durations", default="shipped")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--error-seed", type=int, default=1)
    a = ap.parse_args()
    def length_of(scenario):  # the scenario's horizontal cell size times 8, at least 10 m
        text = open(os.path.join(a.src, "scenarios", scenario + ".yaml")).read()
        spacing = re.search(r"spacing_m:\s*\[\s*([0-9.]+)\s*,\s*([0-9.]+)", text)
        return max(10.0, 8.0 * min(float(spacing.group(1)), float(spacing.group(2)))) if spacing else 10.0
    lengths = {s: length_of(s) for s in a.scenarios.split(",")}
    print("| scenario | duration | flow error | map told | lawnmower: variance removed | information | RMSE | consistency "
          "| NMPC: variance removed | information | RMSE | consistency |")
    print("| --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for scenario, duration in [(s, d) for s in a.scenarios.split(",") for d in a.durations.split(",")]:
        for fraction in [float(f) for f in a.errors.split(",")]:
            for matched in ([False] if fraction == 0 else [False, True]):
                cells, rms, seconds, tau = [], 0.0, "", 0.0
                for _, label in PLANNERS:
                    o = run(a.bench, a.src, scenario, duration, fraction, lengths[scenario], matched, label, a.seed,
                            a.error_seed)
                    rms, seconds, tau = o["rms"], o["seconds"], o["tau"]
                    cells += [o["removed"], o["info"], o["rmse"], o["nees"]]
                told = "-" if fraction == 0 else ("%.3f m/s for %.0f s" % (rms, tau) if matched else "nothing")
                error = "none (the truth)" if fraction == 0 else "%d%% (%.3f m/s)" % (round(100 * fraction), rms)
                print("| %s | %s | %s | %s | %s |" % (scenario, seconds + " s", error, told, " | ".join(cells)), flush=True)


if __name__ == "__main__":
    main()
