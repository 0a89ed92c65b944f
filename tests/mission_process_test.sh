#!/bin/sh
# The whole mission through the launcher (auvmap-tool run): auvmap-sim,
# auvmap-fieldserver and three auvmap-agents as separate processes on a
# DDS domain of their own.
#
# 1. A short lockstep mission, the shipped vortex basin with three of its
#    vehicles for 120 s (lawnmower, so it repeats exactly): summary.json
#    has the keys, every measurement taken is in the field server's store
#    and in every agent's map, all map checksums agree, map.nc has the
#    variables, the plots are PNG images, and the map is honest: final
#    consistency in [0.5, 2] (it measures 0.72; a peer's measurements
#    applied twice would make it about 2.2). The fleet3 test field, dead
#    reckoning across 3 m cells in a cross-lane current, ends at about
#    0.25, conservative: see the README's known limits.
# 2. The same mission by hand with the field server killed (SIGKILL) in
#    mid-mission and started again on its store: the store ends equal, row
#    for row, to what an uninterrupted participant holds.
#    An agent that joins late with an empty journal, when nobody but the
#    field server is left, catches up from it.
# 3. A child killed during a launcher run is reported by name and status
#    while the run goes on; then Ctrl-C (SIGINT) to the launcher stops
#    every child, and none is left.
# 4. A bad scenario fails with status 2 before anything starts.
# 5. An agent paused (SIGSTOP) past the liveliness lease and resumed
#    catches up: every agent ends with every measurement.
set -u
TOOL=$1
SIM=$2
AGENT=$3
FS=$4
SRC=$5
SCN="$SRC/tests/data/fleet3.yaml"
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-96}

# 1. The launcher.
timeout 150 "$TOOL" run "$SRC/scenarios/vortex.yaml" --agents 3 --planner lawnmower --duration 120 --domain "$D" --out run1 \
  --vehicles-dir "$SRC/vehicles" --plot-script "$SRC/tools/plot/auvmap_plot.py" --no-progress 2> run1.log ||
  fail "the run exited $?"
grep -q "DDS domain $D" run1.log || fail "the domain is not printed"
"$PY" - run1 <<'EOF' || fail "summary checks"
import json, sqlite3, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
need = ["scenario", "planner", "seed", "agents", "sim_time_s", "wall_time_s", "realtime_factor", "information",
        "time_to_90pct_s", "rmse", "consistency", "coverage_final", "measurements", "map_checksums",
        "planner_solve_ms", "events", "dds_domain"]
missing = [k for k in need if k not in s]
assert not missing, "missing keys %s" % missing
for k in ["series", "final", "best_attainable"]:
    assert k in s["information"], "information." + k
for k in ["series", "final"]:
    assert k in s["rmse"] and k in s["consistency"], k
for k in ["median", "p99", "max"]:
    assert k in s["planner_solve_ms"], k
v = s["variance_removed"]
for k in ["final_share", "time_to_50pct_s", "time_to_80pct_s", "time_to_90pct_s"]:
    assert k in v, "variance_removed." + k
prior = s["mean_variance"]["prior"]
last = s["mean_variance"]["series"][-1][1]
assert abs(v["final_share"] - (1 - last / prior)) < 1e-9, (v, prior, last)
m = s["measurements"]
for k in ["taken_total", "per_agent_taken", "per_agent_known", "fieldserver"]:
    assert k in m, "measurements." + k
assert s["agents"] == [1, 2, 3], s["agents"]
assert isinstance(s["dds_domain"], int)
taken = m["taken_total"]
assert taken == sum(m["per_agent_taken"].values()) and taken >= 3 * 110, m
for a, n in m["per_agent_known"].items():
    assert n == taken, "agent %s holds %d of %d" % (a, n, taken)
assert m["fieldserver"] == taken, m
db = sqlite3.connect(d + "/measurements.sqlite")
rows = db.execute("SELECT COUNT(*) FROM measurement").fetchone()[0]
assert rows == taken, "store holds %d of %d" % (rows, taken)
sums = set(s["map_checksums"].values())
assert len(s["map_checksums"]) == 4 and len(sums) == 1, s["map_checksums"]
c = s["consistency"]["final"]
assert 0.5 <= c <= 2.0, "final consistency %s" % c
assert s["sim_time_s"] == 120.0, s["sim_time_s"]
assert len(s["information"]["series"]) == 13, s["information"]["series"]
for p in ["information.png", "map_slices.png"]:
    b = open(d + "/" + p, "rb").read()
    assert b[:8] == b"\x89PNG\r\n\x1a\n" and len(b) > 10000, p
print("summary ok: %d measurements, checksum %s, consistency %.2f" % (taken, sums.pop(), c))
EOF
ncdump -h run1/map.nc > nc.txt || fail "map.nc does not open"
for v in "float estimate(time, z, y, x)" "float variance(time, z, y, x)" "float truth(time, z, y, x)" \
  ':Conventions = "CF-1.8"' 'z:positive = "down"'; do
  grep -qF "$v" nc.txt || fail "map.nc lacks $v"
done

# 2. The field server killed and restarted in mid-mission (real time at
# 10x, so the kill lands at about 20 s of the 60). Its store must end with
# exactly what an uninterrupted participant holds: agent 1's journal (the
# same table, every measurement of the fleet once).
D2=$((D + 1))
common="--scenario $SCN --vehicles-dir $SRC/vehicles --domain $D2 --transport localhost --duration 60"
mkdir run2
# shellcheck disable=SC2086
"$FS" --scenario "$SCN" --domain "$D2" --transport localhost --duration 60 --out run2 2> fs1.log &
fs1=$!
for i in 1 2 3; do
  # shellcheck disable=SC2086
  timeout 90 "$AGENT" $common --id $i --planner lawnmower --journal a$i.db --linger-s 8 2> agent$i.log &
done
# shellcheck disable=SC2086
timeout 90 "$SIM" $common --mode realtime --realtime-factor 10 --seed 3 2> sim2.log &
sim=$!
sleep 3
kill -9 "$fs1"
wait "$fs1" 2>/dev/null
sleep 1
timeout 90 "$FS" --scenario "$SCN" --domain "$D2" --transport localhost --duration 60 --out run2 2> fs2.log &
fs2=$!
wait "$sim" || fail "sim exited $?"
sleep 9  # the agents linger and gossip
# A late joiner with an empty journal, when only the field server is left,
# catches up from it alone (digest, repair request, repair answers).
"$AGENT" $common --id 1 --planner lawnmower --journal late.db 2> late.log &
late=$!
total=$(rows run2/measurements.sqlite)
caught_up() { [ "$(rows late.db)" = "$total" ]; }
wait_for 150 "the late joiner did not catch up from the field server" caught_up
kill -TERM "$late"
wait "$late" || fail "the late joiner exited $?"
grep -q "held $total measurements" late.log || fail "the late joiner does not hold all $total measurements"
kill -TERM "$fs2"
wait "$fs2" || fail "the restarted field server exited $?"
grep -q "continuing with" fs2.log || fail "the restarted field server did not continue its store"
# Every column but received_t, which is each copy's own arrival time.
dump() { "$PY" -c "import sqlite3,sys; [print(r) for r in sqlite3.connect(sys.argv[1]).execute('SELECT origin, seq, t, px, py, pz, cxx, cxy, cxz, cyy, cyz, czz, value, r, chk, sig, lat, lon FROM measurement ORDER BY origin, seq')]" "$1"; }
dump a1.db > store1.txt
dump run2/measurements.sqlite > store2.txt
[ -s store1.txt ] || fail "empty store"
cmp -s store1.txt store2.txt || fail "the restarted store differs: $(wc -l < store1.txt) rows against $(wc -l < store2.txt)"

# 3. Ctrl-C to the launcher.
D3=$((D + 2))
"$TOOL" run "$SCN" --planner lawnmower --domain "$D3" --out run3 --realtime 5 --vehicles-dir "$SRC/vehicles" \
  --no-progress 2> run3.log &
launcher=$!
wait_for 300 "the mission did not start" grep -q '"clock_step": *[1-9]' run3/progress.json
# A child that crashes is reported with its name and status; the run goes on.
victim=$(pid_of "$D3" 2)
[ -n "$victim" ] || fail "agent 2 of the launcher's run not found"
kill -9 "$victim"
wait_for 50 "the launcher did not report the crashed agent" grep -q "auvmap-agent-2 killed by signal 9" run3.log
kill -0 "$launcher" 2>/dev/null || fail "the launcher stopped when an agent crashed"
kill -INT "$launcher"
wait "$launcher"
rc=$?
[ $rc -eq 130 ] || fail "the launcher exited $rc after SIGINT, not 130"
sleep 0.5
left=$(pgrep -f -- "--domain $D3 " | wc -l)
[ "$left" -eq 0 ] || fail "$left processes left behind: $(pgrep -af -- "--domain $D3 ")"
grep -q '"interrupted": true' run3/summary.json || fail "the summary does not say it was interrupted"
"$PY" -c "import json,sys; e=json.load(open(sys.argv[1]))['events']; assert any(x.get('kind') == 'crash' and x.get('process') == 'auvmap-agent-2' for x in e), e" run3/summary.json || fail "the crash is not among the summary's events"

# 5. A paused agent (SIGSTOP past the 3 s liveliness lease, in real time
#    at 4x), resumed: it works through the samples its vehicle took
#    meanwhile, and at the end every agent holds every measurement.
D4=$((D + 3))
"$TOOL" run "$SCN" --planner lawnmower --domain "$D4" --out run5 --realtime 4 --duration 60 --vehicles-dir "$SRC/vehicles" \
  --no-progress 2> run5.log &
launcher=$!
wait_for 300 "the mission did not start" grep -q '"clock_step": *[1-9][0-9]' run5/progress.json
paused=$(pid_of "$D4" 3)
[ -n "$paused" ] || fail "agent 3 of the launcher's run not found"
kill -STOP "$paused"
sleep 5
kill -CONT "$paused"
wait "$launcher" || fail "the run with a paused agent exited $?"
"$PY" - run5 <<'PYEOF' || fail "after the pause"
import json, re, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
taken = s["measurements"]["taken_total"]
assert taken == 3 * 61, s["measurements"]
sums = set()
for i in (1, 2, 3):
    line = [l for l in open("%s/logs/auvmap-agent-%d.log" % (d, i)) if "finished: held" in l][-1]
    assert "held %d measurements" % taken in line, line
    sums.add(re.search(r"map checksum ([0-9a-f]+)", line).group(1))
assert s["measurements"]["fieldserver"] == taken
sums.add(s["map_checksums"]["fieldserver"])
assert len(sums) == 1, sums
print("pause: %d measurements everywhere, checksum %s" % (taken, sums.pop()))
PYEOF

# 4. A bad scenario: status 2, nothing started, nothing written.
printf 'grid: {cells: [4, 4, 0]}\n' > bad.yaml
"$TOOL" run bad.yaml --out run4 --domain "$D3" 2> bad.log
rc=$?
[ $rc -eq 2 ] || fail "a bad scenario exited $rc, not 2"
grep -q 'grid.cells\[2\] (down) = 0' bad.log || fail "the error does not name the field"
[ -e run4 ] && fail "a bad scenario left a results directory"
"$TOOL" run "$SCN" --pace 4 --realtime 4 --out run4 --domain "$D3" 2> pace.log
rc=$?
[ $rc -eq 2 ] || fail "--pace with --realtime exited $rc, not 2"
grep -q -- '--pace = 4: paces a lockstep run; it cannot go with --realtime' pace.log || fail "no --pace rule message"
[ -e run4 ] && fail "a refused run left a results directory"
"$TOOL" compare "$SCN" --times=600,-5 --out run4 --domain "$D3" 2> times.log
rc=$?
[ $rc -eq 2 ] || fail "compare --times with a negative time exited $rc, not 2"
grep -q -- '--times: -5: every time must be >= 0 s' times.log || fail "no --times rule message: $(cat times.log)"
[ -e run4 ] && fail "a refused compare left a results directory"
echo "mission process test passed"
