#!/bin/sh
# Every agent on the huxley driver against auvmap-sim's frontseat emulator
# (Bluefin's payload interface over loopback TCP), through the launcher.
#
# 1. The vortex mission on the sim driver in setpoint mode (lockstep): the
#    reference, and the mission checks (every measurement in the store and
#    in every agent once, equal checksums).
# 2. The same mission with every vehicle behind a frontseat and every agent
#    on the huxley driver (real time x5): the same checks, and its
#    information after 300 s within 10% of the reference's.
# 3. Two vehicles for 120 s with the frontseat's faults on the mission
#    clock: vehicle 1's frontseat refuses control from 10 s for 15 s and
#    takes it back (an abort) at 50 s for 15 s; vehicle 2's drops the link
#    at 40 s, sends a sentence with a wrong checksum and one out of range
#    at 60 s and one out of order at 70 s. The agents stop commanding and
#    say why, resume when control or the link is back, count the bad
#    sentences as rejects and apply none, and nothing is lost.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-130}
set -- --vehicles-dir "$SRC/vehicles" --no-progress

# 1. The reference: the sim driver in setpoint mode.
timeout 240 "$TOOL" run "$SRC/scenarios/vortex.yaml" --command-mode setpoints --domain "$D" --out sp "$@" 2> sp.log ||
  fail "the setpoint-mode run exited $?"
grep -q "setpoints written [1-9]" sp/logs/auvmap-agent-1.log || fail "agent 1 wrote no setpoints"
"$PY" "$SRC/tests/check_mission.py" sp --live 1,2,3,4,5 --min-taken 1400 || fail "the setpoint-mode mission"

# 2. Every agent on the huxley driver.
timeout 240 "$TOOL" run "$SRC/scenarios/vortex.yaml" --frontseat huxley --realtime 5 --domain $((D + 1)) --out hx "$@" \
  2> hx.log || fail "the huxley run exited $?"
for i in 1 2 3 4 5; do
  grep -q "vehicle huxley (Bluefin payload interface)" hx/logs/auvmap-agent-$i.log || fail "agent $i is not on huxley"
done
grep -q "frontseat of vehicle 3: connections 1, .* setpoints taken [1-9]" hx/logs/auvmap-sim.log ||
  fail "vehicle 3's frontseat took no setpoints"
"$PY" "$SRC/tests/check_mission.py" hx --live 1,2,3,4,5 --min-taken 1400 --clean sp --tolerance 0.10 ||
  fail "the huxley mission"

# 3. The frontseat's faults.
timeout 120 "$TOOL" run "$SRC/scenarios/vortex.yaml" --agents 2 --duration 120 --frontseat huxley --realtime 5 \
  --frontseat-faults 1:refuse@10+15,takeback@50+15 --frontseat-faults 2:drop@40,malformed@60,stale@70 \
  --domain $((D + 2)) --out faults "$@" 2> faults.log || fail "the faults run exited $?"
A1=faults/logs/auvmap-agent-1.log
A2=faults/logs/auvmap-agent-2.log
SIM=faults/logs/auvmap-sim.log
grep -q "frontseat vehicle 1: control refused (refuse fault) at t = 1[0-9]" $SIM || fail "no refusal at 10 s"
grep -q "frontseat vehicle 1: control taken back (abort fault) at t = 5[0-9]" $SIM || fail "no abort at 50 s"
grep -q "the frontseat took control back" $A1 || fail "agent 1 did not hear the abort"
[ "$(grep -c "commands stopped: control held by the frontseat" $A1)" -ge 2 ] || fail "agent 1 did not hold off twice"
[ "$(grep -c "commands resumed (was: control held by the frontseat)" $A1)" -ge 2 ] || fail "agent 1 did not resume twice"
# A setpoint sent while the frontseat held control is refused by it: at
# most the one in flight when each of the two control changes came.
refused=$(sed -n 's/.*frontseat of vehicle 1: .* refused \([0-9]*\),.*/\1/p' $SIM)
[ -n "$refused" ] && [ "$refused" -le 2 ] || fail "vehicle 1's frontseat refused $refused setpoints"
grep -q "frontseat vehicle 2: backseat link closed at t = 40" $SIM || fail "no drop at 40 s"
grep -q "frontseat of vehicle 2: connections 2," $SIM || fail "agent 2 did not reconnect"
grep -q "commands stopped: frontseat link down" $A2 || fail "agent 2 kept commanding over a dropped link"
grep -q "frontseat link up (connection 2)" $A2 || fail "agent 2's second connection"
sed -n '/frontseat link up (connection 2)/,$p' $A2 | grep -q "commands resumed" || fail "agent 2 did not resume after the reconnection"
grep -q "rejected: vehicle 2 frontseat: .*checksum" $A2 || fail "the wrong checksum was not a reject"
grep -q "rejected: vehicle 2 frontseat: .*heading" $A2 || fail "the heading out of range was not a reject"
grep -q "rejected: vehicle 2 frontseat: BFNVG at t = .*out of order" $A2 || fail "the sentence out of order was not a reject"
rejected=$(sed -n 's/.*agent 2 finished: .* rejected \([0-9]*\),.*/\1/p' $A2)
[ -n "$rejected" ] && [ "$rejected" -ge 3 ] || fail "agent 2 counted $rejected rejects"
"$PY" "$SRC/tests/check_mission.py" faults --live 1,2 --min-taken 180 || fail "the faults mission lost something"
echo "frontseat test passed"
