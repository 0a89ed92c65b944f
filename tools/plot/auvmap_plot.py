#!/usr/bin/python3
"""Draws a mission's plots from its saved results (summary.json, map.nc,
measurements.sqlite), so they can be redrawn at any time:

  information.png  information over time as a share of the best attainable
                   (the style of the paper's Fig. 4); with --compare, the
                   other runs' curves on the same axes
  map_slices.png   a horizontal slice of the information map at the last
                   snapshot, with the vehicles, their trails (the positions
                   of their measurements), their last planned paths and the
                   flow's streamlines (Fig. 3 style); for 3D grids also the
                   projections on the three back planes (Fig. 5 style)

usage: auvmap_plot.py DIR [--compare OTHER_DIR ...] [--depth-index K]
"""
import argparse
import json
import os
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import netCDF4  # noqa: E402
import numpy as np  # noqa: E402


def load_summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def label(s):
    return "%s (seed %s)" % (s.get("planner", "?"), s.get("seed", "?"))


def information_plot(d, others):
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for run in [d] + others:
        s = load_summary(run)
        info = s.get("information", {})
        series = info.get("series", [])
        best = info.get("best_attainable")
        if not series or not best:
            continue
        t = np.array([p[0] for p in series])
        share = 100.0 * np.array([p[1] for p in series]) / best
        ax.plot(t, share, label=label(s), linewidth=1.8)
    ax.axhline(90.0, color="0.5", linestyle=":", linewidth=1)
    ax.set_xlabel("mission time (s)")
    ax.set_ylabel("information (% of best attainable)")
    ax.set_ylim(0, 100)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("region information, %s" % load_summary(d).get("scenario", ""))
    fig.tight_layout()
    out = os.path.join(d, "information.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def trails_and_plans(d):
    db = os.path.join(d, "measurements.sqlite")
    trails, plans = {}, {}
    if not os.path.exists(db):
        return trails, plans
    con = sqlite3.connect("file:%s?mode=ro" % db, uri=True)
    try:
        for origin, px, py, pz in con.execute("SELECT origin, px, py, pz FROM measurement ORDER BY origin, t"):
            trails.setdefault(origin, []).append((px, py, pz))
        try:
            rows = con.execute("SELECT agent, path FROM plan p WHERE step = (SELECT MAX(step) FROM plan q WHERE q.agent = p.agent)")
            for agent, path in rows:
                pts = []
                for point in path.split(";"):
                    if point:
                        pts.append(tuple(float.fromhex(v) for v in point.split()))
                plans[agent] = pts
        except sqlite3.OperationalError:
            pass
    finally:
        con.close()
    return trails, plans


def map_plot(d, depth_index):
    nc = netCDF4.Dataset(os.path.join(d, "map.nc"))
    x = nc["x"][:]  # north
    y = nc["y"][:]  # east
    z = nc["z"][:]
    last = len(nc["time"]) - 1
    var = np.asarray(nc["variance"][last])  # (z, y, x)
    s = load_summary(d)
    info = s.get("information", {})
    ncell = var.size
    r = ncell / info["best_attainable"] if info.get("best_attainable") else np.min(var)
    share = np.minimum(1.0 / var, 1.0 / r) * r  # 1: known to the sensor's accuracy
    k = depth_index if depth_index is not None else len(z) // 2
    k = max(0, min(len(z) - 1, k))
    trails, plans = trails_and_plans(d)
    three_d = len(z) > 1
    fig = plt.figure(figsize=(12, 9) if three_d else (7.5, 6.5))
    ax = fig.add_subplot(2, 2, 1) if three_d else fig.add_subplot(1, 1, 1)
    extent = [y[0] - (y[1] - y[0]) / 2 if len(y) > 1 else y[0] - 0.5, y[-1] + (y[1] - y[0]) / 2 if len(y) > 1 else y[0] + 0.5,
              x[0] - (x[1] - x[0]) / 2 if len(x) > 1 else x[0] - 0.5, x[-1] + (x[1] - x[0]) / 2 if len(x) > 1 else x[0] + 0.5]
    im = ax.imshow(share[k].T, origin="lower", extent=extent, vmin=0, vmax=1, cmap="viridis", aspect="equal")
    fig.colorbar(im, ax=ax, label="information (share of sensor accuracy)")
    if "v_east" in nc.variables:
        u_n = np.asarray(nc["u_north"][last][k]).T  # (x, y): rows north
        v_e = np.asarray(nc["v_east"][last][k]).T
        if len(x) > 1 and len(y) > 1 and np.any(np.hypot(u_n, v_e) > 0):
            ax.streamplot(np.asarray(y), np.asarray(x), v_e, u_n, color="w", linewidth=0.6, density=1.2, arrowsize=0.7)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for n, (origin, pts) in enumerate(sorted(trails.items())):
        c = colors[n % len(colors)]
        p = np.array(pts)
        ax.plot(p[:, 1], p[:, 0], color=c, linewidth=1.0, alpha=0.9, label="vehicle %d" % origin)
        ax.plot(p[-1, 1], p[-1, 0], "o", color=c, markeredgecolor="k", markersize=7)
        if origin in plans and plans[origin]:
            q = np.array(plans[origin])
            ax.plot(q[:, 1], q[:, 0], "--", color=c, linewidth=1.6)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title("information at depth %.1f m, t = %.0f s (trails solid, plans dashed)" % (z[k], nc["time"][last]))
    if trails:
        ax.legend(loc="upper right", fontsize=8)
    if three_d:
        # Back planes: the mean information along each axis.
        for idx, (axis, title, xl, yl, ext) in enumerate(
            [
                (0, "mean over depth (plan view)", "east (m)", "north (m)", extent),
                (1, "mean over east (north-depth plane)", "north (m)", "depth (m)", [extent[2], extent[3], z[-1], z[0]]),
                (2, "mean over north (east-depth plane)", "east (m)", "depth (m)", [extent[0], extent[1], z[-1], z[0]]),
            ]
        ):
            a = fig.add_subplot(2, 2, idx + 2)
            m = share.mean(axis=axis)
            img = m.T if axis == 0 else m
            a.imshow(img, origin="lower" if axis == 0 else "upper", extent=ext, vmin=0, vmax=1, cmap="viridis",
                     aspect="auto")
            a.set_title(title)
            a.set_xlabel(xl)
            a.set_ylabel(yl)
    fig.tight_layout()
    out = os.path.join(d, "map_slices.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    nc.close()
    return out


def main():
    ap = argparse.ArgumentParser(description="draw a mission's plots from its results directory")
    ap.add_argument("dir")
    ap.add_argument("--compare", nargs="*", default=[], help="other runs' directories for the information plot")
    ap.add_argument("--depth-index", type=int, default=None, help="grid layer of the slice (default: the middle)")
    a = ap.parse_args()
    for d in [a.dir] + a.compare:
        if not os.path.exists(os.path.join(d, "summary.json")):
            print("auvmap plot: %s: no summary.json (not a results directory)" % d, file=sys.stderr)
            return 2
    print(information_plot(a.dir, a.compare))
    if os.path.exists(os.path.join(a.dir, "map.nc")):
        print(map_plot(a.dir, a.depth_index))
    return 0


if __name__ == "__main__":
    sys.exit(main())
