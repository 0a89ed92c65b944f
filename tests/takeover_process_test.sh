#!/bin/sh
# A vehicle stopped for good, both planners (runs unprivileged): the basin3
# mission on this host, lockstep paced at 20x real time; agent 3 leaves the
# mission at 40 s of mission time (`--leave 3@40`: it stops at the first
# clock step past 40 s, taking no sample after it, whatever the machine's
# load, so what it measured is the same in every run), before
# it has mapped much of its third of the basin (the cells nearer its start
# than the others' starts, y > 40 m). Then:
# - nothing is lost: its measurements are in the store and in agents 1
#   and 2, whose checksums agree with the field server's;
# - agents 1 and 2 heard that it left;
# - they cover its area as they cover their own: after the stop they
#   measure at least half as many of the third's cells as of each of the
#   other two thirds on average, and at least 50 of its 300 (fixed lanes,
#   which leave the third to vehicle 3, measure 38 of them, all by drifting
#   over its edge). The NMPC solves with a budget of 1 s, so a solve ends by
#   its iteration limit whatever the machine's load; which peer plans an
#   agent has when it plans still depends on timing, so the NMPC's count
#   varies between runs (57 to 81 seen), the lawnmower's does not.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-82}
for planner in nmpc lawnmower; do
  out="stop-$planner"
  stopped_at=40
  timeout 120 "$TOOL" run "$SRC/tests/data/basin3.yaml" --planner "$planner" --pace 20 --domain "$D" --out "$out" \
    --leave "3@$stopped_at" --time-budget-ms 1000 --vehicles-dir "$SRC/vehicles" --no-progress 2> "$out.log" || fail "$planner: the run exited $?"
  grep -q "leaving the mission at step 41" "$out/logs/auvmap-agent-3.log" || fail "$planner: agent 3 did not leave at step 41"
  "$PY" - "$out" "$stopped_at" <<'PYEOF' || fail "$planner: agent 3 measured after it left"
import sqlite3, sys
db = sqlite3.connect(sys.argv[1] + "/measurements.sqlite")
(last,) = db.execute("SELECT max(t) FROM measurement WHERE origin = 3").fetchone()
assert last is not None and float(sys.argv[2]) - 1.0 < last <= float(sys.argv[2]), last
PYEOF
  "$PY" "$SRC/tests/check_mission.py" "$out" --live 1,2 --min-taken 1000 || fail "$planner: nothing lost"
  for a in 1 2; do
    grep -q "vehicle 3 left the mission" "$out/logs/auvmap-agent-$a.log" || fail "$planner: agent $a did not hear vehicle 3 leave"
  done
  "$PY" - "$out" "$stopped_at" <<'PYEOF' || fail "$planner: the others did not cover vehicle 3's area"
import sqlite3, sys
run, stop = sys.argv[1], float(sys.argv[2])
db = sqlite3.connect(run + "/measurements.sqlite")
cells = lambda where, *args: {(int(x // 2), int(y // 2)) for (x, y) in db.execute("SELECT px, py FROM measurement WHERE " + where, args)}
after = cells("origin != 3 AND t > ?", stop)
third = lambda n: {(i, j) for i in range(30) for j in range(10 * n, 10 * n + 10)}  # 20 m bands across the lanes
own = [len(after & third(n)) for n in (0, 1)]
took = len(after & third(2))
print("vehicle 3 stopped at %.0f s after measuring %d of the 300 cells of its third; after that vehicles 1 and 2 measured "
      "%d of them, and %d and %d of the two other thirds" % (stop, len(cells("origin = 3") & third(2)), took, *own))
assert took >= 50 and took >= 0.5 * sum(own) / 2
PYEOF
  D=$((D + 1))
done
echo "take-over test passed"
