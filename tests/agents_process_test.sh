#!/bin/sh
# auvmap-sim and three auvmap-agents as separate processes over DDS on a
# domain of their own (localhost transport). Agent 2 is killed with SIGKILL
# in mid-mission and restarted on its journal. At the end every agent holds
# the same measurements, all that any agent took, and the same map
# (checksum); the restarted agent continued its own sequence numbers and
# lost none of its vehicle's samples. Weights published in mission time
# reach every agent.
set -u
SIM=$1
AGENT=$2
SRC=$3
PLANNER=${4:-lawnmower}
WEIGHTS=${5:-}
SCN="$SRC/tests/data/fleet3.yaml"
DIR=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2>/dev/null; rm -rf "$DIR"' EXIT
cd "$DIR" || exit 1
fail() { echo "FAIL: $*"; for f in *.log; do echo "--- $f"; tail -15 "$f"; done; exit 1; }
D=${AUVMAP_TEST_DOMAIN:-92}
common="--scenario $SCN --vehicles-dir $SRC/vehicles --domain $D --transport localhost"
agent_args="$common --planner $PLANNER"

# Real time at 20x: the two minutes take about 6 s, so the kill lands in
# mid-mission.
# shellcheck disable=SC2086
timeout 90 "$SIM" $common --mode realtime --realtime-factor 20 2> sim.log &
sim=$!
for i in 1 3; do
  # shellcheck disable=SC2086
  timeout 90 "$AGENT" $agent_args --id $i --journal a$i.db --linger-s 6 2> agent$i.log &
  eval "agent$i=\$!"
done
# The operator changes the weights in mission time: agents 1 and 3 (and
# the restarted 2, from the transient-local sample) pick them up.
if [ -n "$WEIGHTS" ]; then
  timeout 30 "$WEIGHTS" --domain "$D" --revision 7 --alpha-coll 20 --forbidden-box 90 120 0 40 --readers 2 --linger-s 10 &
fi
# Agent 2 without a wrapper, so the SIGKILL hits the agent itself.
# shellcheck disable=SC2086
"$AGENT" $agent_args --id 2 --journal a2.db --linger-s 6 2> agent2.log &
agent2=$!
sleep 2
kill -9 "$agent2"
wait "$agent2" 2>/dev/null
grep -q 'finished' agent2.log && fail "agent 2 finished before it was killed"
sleep 1
# shellcheck disable=SC2086
timeout 90 "$AGENT" $agent_args --id 2 --journal a2.db --linger-s 6 2> agent2b.log &
agent2b=$!
wait $sim || fail "sim exited $?"
# shellcheck disable=SC2154
for p in "$agent1" "$agent3" "$agent2b"; do wait "$p" || fail "an agent exited $?"; done

grep -q 'finished at step 120' sim.log || fail "the mission did not reach its end"
grep -q 'real-time\|realtime' sim.log || fail "not in real time"
grep -q 'vehicle 2 is back at step' sim.log || fail "vehicle 2 did not come back"
grep -q 'measurements restored, own seq continues at' agent2b.log || fail "agent 2 did not restore its journal"
line() { grep -o 'held [0-9]* measurements.*at step [0-9]*' "$1"; }
a1=$(line agent1.log); a2=$(line agent2b.log); a3=$(line agent3.log)
[ -n "$a1" ] && [ -n "$a2" ] && [ -n "$a3" ] || fail "missing final lines"
held() { echo "$1" | sed 's/held \([0-9]*\) .*/\1/'; }
sum() { echo "$1" | sed 's/.*checksum \([0-9a-f]*\) .*/\1/'; }
[ "$(held "$a1")" = "$(held "$a2")" ] && [ "$(held "$a1")" = "$(held "$a3")" ] || fail "held: $a1 / $a2 / $a3"
[ "$(sum "$a1")" = "$(sum "$a2")" ] && [ "$(sum "$a1")" = "$(sum "$a3")" ] || fail "checksums: $a1 / $a2 / $a3"
# Every sample of every vehicle, one a second (3 x 121): those vehicle 2
# took while its agent was down waited with the simulator's writer, and the
# restarted agent made them into measurements without repeating any.
[ "$(held "$a1")" = 363 ] || fail "held $(held "$a1") measurements, not 363"
echo "$a2" | grep -q '(own 121,' || fail "agent 2: $a2"
echo "$a1" | grep -q 'at step 120' || fail "agent 1 did not reach the last step"
grep -q "planner $PLANNER" agent1.log || fail "agent 1 did not use the $PLANNER planner"
if [ -n "$WEIGHTS" ]; then
  for f in agent1.log agent3.log agent2b.log; do
    grep -q 'weights revision 7 applied: alpha_info 1, alpha_coll 20, alpha_zone 1, 1 zones' $f || fail "$f: weights not applied"
  done
fi
grep -q 'planner fallbacks 0' agent1.log || fail "agent 1's planner fell back"
# SIGTERM: an agent alone (no simulator) stops cleanly with its journal.
# shellcheck disable=SC2086
timeout 30 "$AGENT" $agent_args --id 1 --journal lone.db 2> lone.log &
lone=$!
sleep 1.5
kill -TERM $lone
wait $lone || fail "a terminated agent exited $?"
grep -q 'stopping on signal 15' lone.log || fail "no signal message"
grep -q 'agent 1 finished: held 0 measurements' lone.log || fail "no summary at SIGTERM"
[ -s lone.db ] || fail "no journal"
# A bad configuration: status 2 and the rule, before any DDS entity exists.
# shellcheck disable=SC2086
"$AGENT" $agent_args --id 9 2> bad.log; rc=$?
[ $rc = 2 ] || fail "an unknown vehicle id exited $rc"
grep -q -- '--id = 9: not a vehicle of scenario fleet3' bad.log || fail "no rule message: $(cat bad.log)"
echo "all agent process checks passed ($PLANNER): $a1"
