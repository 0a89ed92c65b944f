#!/bin/sh
# auvmap-sim with a scripted commander, as separate processes over DDS on
# domains of their own (localhost transport): step progression, bit-for-bit
# determinism, the lockstep timeout with a silent vehicle, rejection of bad
# commands, real-time pacing, SIGTERM, and exit status 2 on a bad scenario. Every process is
# bounded by `timeout` and cleaned up on exit.
set -u
SIM=$1
CMD=$2
SRC=$3
SCN="$SRC/scenarios/vortex.yaml"
DIR=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$DIR"' EXIT
cd "$DIR" || exit 1
fail() { echo "FAIL: $*"; for f in *.log; do echo "--- $f"; tail -20 "$f"; done; exit 1; }

# run NAME DOMAIN [sim args] -- [commander args]
run() {
  name=$1 domain=$2; shift 2
  sim_args=""; while [ "$1" != "--" ]; do sim_args="$sim_args $1"; shift; done; shift
  # shellcheck disable=SC2086
  timeout 60 "$SIM" --scenario "$SCN" --domain "$domain" --transport localhost --duration 20 \
    --record "$name.rec" $sim_args 2> "$name.sim.log" &
  sim=$!
  timeout 60 "$CMD" --domain "$domain" --vehicles 1,2,3,4,5 --steps 20 --log "$name.cmd.log" "$@" > /dev/null 2>&1 &
  cmd=$!
  wait $sim; echo $? > "$name.sim.rc"
  wait $cmd; echo $? > "$name.cmd.rc"
}

# 1. Two identical runs: every step once, in order, and the same world.
#    (A long step timeout: a timeout would hold a command and change the
#    world, and a loaded machine can delay a command by more than 500 ms.)
run a 81 --step-timeout-ms 10000 -- &
run b 82 --step-timeout-ms 10000 -- &
wait
for r in a b; do
  [ "$(cat $r.sim.rc)" = 0 ] || fail "sim $r exited $(cat $r.sim.rc)"
  [ "$(cat $r.cmd.rc)" = 0 ] || fail "commander $r exited $(cat $r.cmd.rc)"
done
steps=$(grep '^clock ' a.cmd.log | awk '{print $2}' | tr '\n' ' ')
[ "$steps" = "0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 " ] || fail "clock steps seen: $steps"
# (A commander re-sends its step's commands until the clock moves, so a
# re-sent one can arrive just after the step and count as stale.)
grep -q 'finished at step 20 (t = 20 s).*clamped 0, rejected [0-9]* (unknown vehicle 0, not finite 0, stale [0-9]*, future 0); missed 0' a.sim.log || fail "summary of run a"
[ "$(grep -c '^v,' a.rec)" = 100 ] || fail "record of run a has $(grep -c '^v,' a.rec) vehicle rows"
cmp -s a.rec b.rec || fail "two runs with the same seed and commands differ"
# Samples arrive once each, in order per vehicle (keep-all, reliable).
[ "$(grep -c '^sample ' a.cmd.log)" = "$(grep -c '^s,' a.rec)" ] || fail "samples received $(grep -c '^sample ' a.cmd.log), taken $(grep -c '^s,' a.rec)"
# Truth snapshots every 10 s (the scenario's default): the map grid, the
# field's range (10 degC background, a warm and a cold patch). The one at
# t = 0 may go before the commander's truth reader has matched (keep last
# 1: a later joiner gets the latest only); those at 10 and 20 s arrive.
grep -q '^truth 10 ' a.cmd.log && grep -q '^truth 20 ' a.cmd.log || fail "truth snapshots: $(grep '^truth ' a.cmd.log | tr '\n' ' ')"
grep '^truth 10 ' a.cmd.log | awk '{exit !($3 == 40 && $4 == 40 && $5 == 2 && $6 == 3200 && $7 > 8 && $7 < 10 && $8 > 10.5 && $8 < 12)}' \
  || fail "truth snapshot: $(grep '^truth 10 ' a.cmd.log)"
# Another seed: the same commands give other noise.
run c 83 --seed 7 --step-timeout-ms 10000 --
cmp -s a.rec c.rec && fail "another seed gave the same record"

# 2. Lockstep timeout: vehicle 2 falls silent at step 5. The world waits
#    200 ms for it three times, holds its last command, then stops waiting
#    (a lost vehicle misses no more steps).
start=$(date +%s)
run d 84 --step-timeout-ms 200 -- --silent-vehicle 2 --silent-from-step 5
[ "$(cat d.sim.rc)" = 0 ] || fail "sim d exited $(cat d.sim.rc)"
grep -q 'vehicle 2 sent no command for step 5: holding its last one$' d.sim.log || fail "no miss at step 5"
grep -q 'vehicle 2 sent no command for step 7: holding its last one; it is lost' d.sim.log || fail "not lost at step 7"
grep -q 'finished at step 20 .*missed 3;' d.sim.log || fail "summary of run d: $(grep finished d.sim.log)"
[ $(( $(date +%s) - start )) -lt 30 ] || fail "the silent vehicle stalled the world"
# Held command: vehicle 2 kept moving after step 5.
x5=$(grep '^v,5,2,' d.rec | cut -d, -f4); x20=$(grep '^v,20,2,' d.rec | cut -d, -f4)
[ "$x5" != "$x20" ] || fail "vehicle 2 stopped moving"

# 3. Bad commands are rejected or clamped, counted and logged; the run goes
#    on. (The commander spaces them by 100 ms, so the step waits longer.)
run e 85 --step-timeout-ms 3000 -- --bad
[ "$(cat e.sim.rc)" = 0 ] || fail "sim e exited $(cat e.sim.rc)"
grep -q 'clamped 1, rejected [0-9]* (unknown vehicle 0, not finite 1, stale [1-9][0-9]*, future 1); missed 0' e.sim.log || fail "summary of run e: $(grep finished e.sim.log)"
grep -q 'stale: actuators\[vehicle 1, step 2\].step = 2: stale, the world is at step 3' e.sim.log || fail "no stale message"
grep -q 'future: actuators\[vehicle 1, step 8\].step = 8: must not be ahead of the world (step 3)' e.sim.log || fail "no future message"
grep -q 'not_finite: actuators\[vehicle 1, step 3\].rudder_rad = nan: must be a finite number' e.sim.log || fail "no NaN message"
# A command naming vehicle 999, written in vehicle 1's partition: refused
# before the board, whatever it names.
grep -q "actuator command refused: vehicle_id = 999, written in the partition vehicle-1: a vehicle's actuator command is taken only from its own partition (vehicle-999)" e.sim.log || fail "no foreign-command message"
grep -q 'commands refused for naming another vehicle than the partition they were written in: 1$' e.sim.log || fail "foreign commands not counted: $(grep 'commands refused' e.sim.log)"

# 4. Real time x10: 20 simulated seconds take about 2 s of wall time, and
#    the commands still reach the vehicles.
run h 88 --mode realtime --realtime-factor 10 --
[ "$(cat h.sim.rc)" = 0 ] || fail "sim h exited $(cat h.sim.rc)"
wall=$(sed -n 's/.*finished at step 20 .* in \([0-9.]*\) s wall.*/\1/p' h.sim.log)
[ -n "$wall" ] && awk "BEGIN{exit !($wall >= 1.9 && $wall < 10)}" || fail "real-time run took '$wall' s"
grep -q 'real-time mode\|realtime mode' h.sim.log || fail "not in real-time mode"
x20=$(grep '^v,20,1,' h.rec | cut -d, -f4)
[ "$x20" != "$(grep '^v,1,1,' h.rec | cut -d, -f4)" ] || fail "vehicle 1 did not move in real time"

# 4b. Lockstep paced at 10x: 20 simulated seconds take about 2 s, and the
#     world is the unpaced one's (pacing only waits).
run p 89 --step-timeout-ms 10000 --pace 10 --
[ "$(cat p.sim.rc)" = 0 ] || fail "paced sim exited $(cat p.sim.rc)"
wall=$(sed -n 's/.*finished at step 20 .* in \([0-9.]*\) s wall.*/\1/p' p.sim.log)
[ -n "$wall" ] && awk "BEGIN{exit !($wall >= 1.9 && $wall < 10)}" || fail "paced run took '$wall' s"
cmp -s a.rec p.rec || fail "pacing changed the world"
"$SIM" --scenario "$SCN" --domain 89 --mode realtime --pace 5 2> pbad.sim.log; rc=$?
[ $rc = 2 ] || fail "--pace in real-time mode exited $rc"
grep -q -- '--pace = 5.000000: only in lockstep mode' pbad.sim.log || fail "no --pace rule message"

# 5. SIGTERM while waiting for the first commands: a clean, quick exit.
timeout 60 "$SIM" --scenario "$SCN" --domain 86 --transport localhost 2> f.sim.log &
sim=$!
sleep 2
kill -TERM $sim
t0=$(date +%s)
wait $sim; rc=$?
[ $rc = 0 ] || fail "sim exited $rc on SIGTERM"
[ $(( $(date +%s) - t0 )) -le 3 ] || fail "slow exit on SIGTERM"
grep -q 'stopping on signal 15' f.sim.log || fail "no signal message"

# 6. A bad scenario: status 2 and the rule, before any DDS entity exists.
printf 'name: x\nduration_s: -1\n' > bad.yaml
"$SIM" --scenario bad.yaml --domain 87 2> g.sim.log; rc=$?
[ $rc = 2 ] || fail "bad scenario exited $rc"
grep -q 'duration_s = -1: must be in (0, 864000]' g.sim.log || fail "no rule message"
echo "all simulator process checks passed"
