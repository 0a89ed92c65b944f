#!/bin/sh
# Process faults on netns hosts, driven by the fleet file, in real time at
# 4x, 100 s: vehicle 1's agent killed (SIGKILL) at 15 s and started again 2 s
# later, the field server killed at 25 s and started again, vehicle 2's
# agent paused (SIGSTOP) at 35 s for 5 s (past the 3 s lease) and resumed,
# and vehicle 3's agent stopped for good (SIGTERM) at 70 s (after the
# pause: a paused agent would miss the leaving word and learn it only from
# the silence, after --gone-s), after which vehicles 1 and 2 re-split the
# layer's lanes between them. Then: every
# measurement taken, vehicle 3's included, is in the store and in the two
# live agents once, their checksums agree with the field server's, the
# restarted agent and field server continued from their journal and store,
# and the summary records each fault. Needs root; skipped (77) without.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
need_netns
D=${AUVMAP_TEST_DOMAIN:-68}
{
  printf 'scenario: %s\n' "$SRC/tests/data/fleet3.yaml"
  fleet_hosts
  printf 'faults:\n'
  printf '  - {kind: kill, process: "agent:1", at_s: 15, restart_after_wall_s: 2}\n'
  printf '  - {kind: kill, process: fieldserver, at_s: 25, restart_after_wall_s: 2}\n'
  printf '  - {kind: pause, process: "agent:2", at_s: 35, resume_after_wall_s: 5}\n'
  printf '  - {kind: stop, process: "agent:3", at_s: 70}\n'
} > procs.yaml
timeout 200 "$TOOL" fleet procs.yaml --planner lawnmower --duration 100 --realtime 4 --domain "$D" --out procs \
  --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> procs.log || fail "the fleet exited $?"
for what in "kill auvmap-agent-1" "auvmap-agent-1 started again" "kill auvmap-fieldserver" \
  "auvmap-fieldserver started again" "pause auvmap-agent-2" "auvmap-agent-2 resumed" "stop auvmap-agent-3"; do
  grep -q "$what" procs.log || fail "no '$what' in the launcher's log"
done
"$PY" "$SRC/tests/check_mission.py" procs --live 1,2 --min-taken 200 || fail "nothing lost"
grep -q "measurements restored, own seq continues" procs/logs/auvmap-agent-1.log || fail "agent 1 did not restore its journal"
for a in 1 2; do
  grep -q "vehicle 3 left the mission" "procs/logs/auvmap-agent-$a.log" || fail "agent $a did not hear vehicle 3 leave"
  grep -q "lanes re-split among vehicles 1, 2" "procs/logs/auvmap-agent-$a.log" || fail "agent $a did not take over vehicle 3's lanes"
done
[ "$(grep -c "auvmap-fieldserver: scenario" procs/logs/auvmap-fieldserver.log)" -eq 2 ] || fail "the field server did not start twice"
grep -q "continuing with [1-9][0-9]* measurements" procs/logs/auvmap-fieldserver.log || fail "the field server did not continue from its store"
"$PY" - <<'PYEOF' || fail "the record of the faults"
import json, sqlite3
s = json.load(open("procs/summary.json"))
faults = {(f["kind"], f["process"]): f for f in s["process_faults"]}
assert "restarted_wall_s" in faults[("kill", "auvmap-agent-1")], faults
assert "restarted_wall_s" in faults[("kill", "auvmap-fieldserver")], faults
assert "resumed_wall_s" in faults[("pause", "auvmap-agent-2")], faults
procs = {p["name"]: p for p in s["processes"]}
assert procs["auvmap-agent-1"]["restarts"] == 1 and procs["auvmap-fieldserver"]["restarts"] == 1, procs
assert all(len(p["rss_mb"]) >= 2 and p["peak_rss_mb"] > 0 for p in procs.values()), procs
# Vehicle 3 left at 70 s: all it took is in the store, and it took no more.
j3 = sqlite3.connect("procs/journals/agent-3.db").execute("SELECT COUNT(*) FROM measurement WHERE origin = 3").fetchone()[0]
s3 = sqlite3.connect("procs/measurements.sqlite").execute("SELECT COUNT(*), MAX(t) FROM measurement WHERE origin = 3").fetchone()
assert s3[0] == j3 and s3[1] < 80, (j3, s3)
print("process faults: agent 3 left with %d measurements, all stored; peak RSS %s MB" %
      (j3, {k: round(p["peak_rss_mb"], 1) for k, p in procs.items()}))
PYEOF
echo "fleet process faults test passed"
