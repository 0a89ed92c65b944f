"""Checks a mission's results directory after faults: nothing lost.

usage: check_mission.py RUN_DIR [--clean CLEAN_DIR] [--tolerance SHARE] [--live 1,2,3] [--min-taken N]

- every measurement any agent took is in the field server's store exactly
  once, and every live agent says at its end that it holds all of them;
- the live agents' final map checksums and the field server's agree;
- with --clean, the final information is within --tolerance (default 5%)
  of that run's.

Prints one line of figures; exits non-zero with the reason on failure.
"""
import argparse
import json
import re
import sqlite3
import sys


def last_word(run, agent):
    """The agent's own last log line: what it held, its map checksum."""
    lines = [l for l in open("%s/logs/auvmap-agent-%d.log" % (run, agent)) if "finished: held" in l]
    if not lines:
        raise AssertionError("agent %d never finished" % agent)
    return lines[-1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--clean")
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--live", default="1,2,3")
    ap.add_argument("--min-taken", type=int, default=0)
    a = ap.parse_args()
    s = json.load(open(a.run + "/summary.json"))
    live = [int(x) for x in a.live.split(",") if x]
    db = sqlite3.connect(a.run + "/measurements.sqlite")
    stored = db.execute("SELECT COUNT(*) FROM measurement").fetchone()[0]
    distinct = db.execute("SELECT COUNT(*) FROM (SELECT DISTINCT origin, seq FROM measurement)").fetchone()[0]
    # What was taken, the most any witness reports: the agents' statuses,
    # the live agents' own counts at their end, and the highest seq of each
    # origin in the store (seqs start at 1 with no gaps).
    per_origin = dict(db.execute("SELECT origin, MAX(seq) FROM measurement GROUP BY origin").fetchall())
    own = {}
    for i in live:
        own[i] = int(re.search(r"own (\d+)", last_word(a.run, i)).group(1))
        per_origin[i] = max(per_origin.get(i, 0), own[i])
    taken = max(s["measurements"]["taken_total"], sum(per_origin.values()))
    assert taken >= a.min_taken, "only %d measurements taken (expected >= %d)" % (taken, a.min_taken)
    assert stored == taken and distinct == taken, "store: %d rows, %d distinct, %d taken" % (stored, distinct, taken)
    assert s["measurements"]["fieldserver"] == taken, s["measurements"]
    sums = {"fieldserver": s["map_checksums"]["fieldserver"]}
    for i in live:
        line = last_word(a.run, i)
        assert "held %d measurements" % taken in line, "agent %d: %s" % (i, line.strip())
        sums["agent %d" % i] = re.search(r"map checksum ([0-9a-f]+)", line).group(1)
    assert len(set(sums.values())) == 1, sums
    figures = "%d measurements in the store and in agents %s once, checksum %s" % (taken, a.live, sums["fieldserver"])
    if a.clean:
        c = json.load(open(a.clean + "/summary.json"))
        fi, ci = s["information"]["final"], c["information"]["final"]
        assert abs(fi - ci) <= a.tolerance * ci, "information %.2f, against %.2f: more than %g%% apart" % (
            fi, ci, 100 * a.tolerance)
        figures += ", information %.2f against %.2f (%+.1f%%)" % (fi, ci, 100 * (fi - ci) / ci)
    print(figures)


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print("check_mission: %s" % e)
        sys.exit(1)
