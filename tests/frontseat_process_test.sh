#!/bin/sh
# Every agent on the huxley driver against auvmap-sim's frontseat emulator
# (Bluefin's payload interface over loopback TCP), through the launcher.
#
# 1. The vortex mission on its earlier 40 m basin (tests/data/vortex40.yaml)
#    on the sim driver in setpoint mode (lockstep),
#    both planners, seeds 1 and 2: the reference, and the mission checks
#    on each (every measurement in the store and in every agent once,
#    equal checksums).
# 2. The same missions with every vehicle behind a frontseat and every
#    agent on the huxley driver (real time x8): the same checks; the
#    lawnmower's mean information after 300 s within 10% of the
#    reference's (its paths repeat, so the difference is the driver's),
#    and the NMPC's, planning setpoints through the wire, above 1.25 times
#    the lawnmower's. (The NMPC's own missions differ by up to 15% between
#    runs of one seed: its paths part after a few minutes. In lockstep it
#    holds 1.5 to 1.6 times the lawnmower's; through the driver in real
#    time on two loaded cores, 1.46 was seen.)
# 3. Two vehicles for 120 s with the frontseat's faults on the mission
#    clock: vehicle 1's frontseat refuses control from 10 s for 15 s and
#    takes it back (an abort) at 50 s for 15 s; vehicle 2's drops the link
#    at 40 s, sends a sentence with a wrong checksum and one out of range
#    at 60 s and one out of order at 70 s. The agents stop commanding and
#    say why, resume when control or the link is back, count the bad
#    sentences as rejects and apply none, and nothing is lost.
# 4. One vehicle whose samples come from a CTD on the payload's serial
#    line: a pseudo-terminal pair made by socat, fed by this script with an
#    SBE 49's converted-units lines, one in six of them malformed. Only the
#    good lines become measurements (in the agent and the store); each bad
#    one is counted.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-130}
set -- --vehicles-dir "$SRC/vehicles" --no-progress

# 1. The reference: the sim driver in setpoint mode.
timeout 300 "$TOOL" compare "$SRC/tests/data/vortex40.yaml" --planners lawnmower,nmpc --seeds 1-2 --command-mode setpoints \
  --domain "$D" --out sp "$@" 2> sp.log || fail "the setpoint-mode runs exited $?"
grep -q "setpoints written [1-9]" sp/vortex40-nmpc-1/logs/auvmap-agent-1.log || fail "agent 1 wrote no setpoints"
for run in lawnmower-1 lawnmower-2 nmpc-1 nmpc-2; do
  "$PY" "$SRC/tests/check_mission.py" sp/vortex40-$run --live 1,2,3,4,5 --min-taken 1400 ||
    fail "the setpoint-mode mission $run"
done

# 2. Every agent on the huxley driver.
timeout 600 "$TOOL" compare "$SRC/tests/data/vortex40.yaml" --planners lawnmower,nmpc --seeds 1-2 --frontseat huxley --realtime 8 \
  --domain $((D + 1)) --out hx "$@" 2> hx.log || fail "the huxley runs exited $?"
for i in 1 2 3 4 5; do
  grep -q "vehicle huxley (Bluefin payload interface)" hx/vortex40-nmpc-1/logs/auvmap-agent-$i.log ||
    fail "agent $i is not on huxley"
done
grep -q "frontseat of vehicle 3: connections 1, .* setpoints taken [1-9]" hx/vortex40-nmpc-1/logs/auvmap-sim.log ||
  fail "vehicle 3's frontseat took no setpoints"
for run in lawnmower-1 lawnmower-2 nmpc-1 nmpc-2; do
  "$PY" "$SRC/tests/check_mission.py" hx/vortex40-$run --live 1,2,3,4,5 --min-taken 1400 ||
    fail "the huxley mission $run"
done
"$PY" - sp/compare.json hx/compare.json <<'EOF' || fail "the huxley missions' information"
import json, sys
key = "information at 300 s, %"
sp, hx = (json.load(open(f))["metrics"] for f in sys.argv[1:])
for p in ["lawnmower", "nmpc"]:
    a, b = hx[p][key]["mean"], sp[p][key]["mean"]
    print("%s, information after 300 s: huxley %.2f%%, sim driver in setpoint mode %.2f%% (%+.1f%%)" % (
        p, a, b, 100 * (a - b) / b))
a, b = hx["lawnmower"][key]["mean"], sp["lawnmower"][key]["mean"]
assert abs(a - b) <= 0.10 * b, "the lawnmower's: more than 10% apart"
assert hx["nmpc"][key]["mean"] > 1.25 * a, "the NMPC on huxley holds no more than 1.25 times the lawnmower's"
EOF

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

# 4. The payload's serial CTD.
socat PTY,raw,echo=0,link="$DIR/tty-ctd" PTY,raw,echo=0,link="$DIR/tty-feed" > socat.log 2>&1 &
socat=$!
# Stopped on every way out (a failure too): it would hold the test's output open.
trap 'kill $socat 2>/dev/null; kill -9 $(jobs -p) 2>/dev/null; rm -rf "$DIR"' EXIT
wait_for 50 "socat made no pseudo-terminals" test -e "$DIR/tty-ctd" -a -e "$DIR/tty-feed"
sed "s|  - {id: 1, start_m: \[12, 12, 2.5\], heading_deg: 45, start_delay_s: 0}|  - {id: 1, start_m: [12, 12, 2.5], heading_deg: 45, sensor: {rate_hz: 8}, backseat: {driver: huxley, ctd_port: '$DIR/tty-ctd'}}|" \
  "$SRC/scenarios/vortex.yaml" > ctd.yaml
grep -q "ctd_port" ctd.yaml || fail "the scenario has no ctd_port"
timeout 120 "$TOOL" run ctd.yaml --agents 1 --duration 40 --frontseat huxley --realtime 2 --domain $((D + 3)) --out ctd \
  "$@" 2> ctd.log &
run=$!
# Fed once the agent has its navigation (a sample before it has nowhere
# to go): ten lines a second, five of the vehicle's seconds at x2.
wait_for 300 "the agent did not get its navigation" grep -qs "commands resumed" ctd/logs/auvmap-agent-1.log
i=0
while [ $i -lt 60 ]; do
  i=$((i + 1))
  if [ $((i % 6)) -eq 0 ]; then printf ' 20.%03d,  abc,   10.123\r\n' $i; else printf ' 20.%03d,  4.12345,   10.123\r\n' $i; fi
  sleep 0.1
done > "$DIR/tty-feed"
wait $run || fail "the CTD run exited $?"
kill $socat
A=ctd/logs/auvmap-agent-1.log
grep -q "CTD on $DIR/tty-ctd at 9600 baud" $A || fail "agent 1 did not read the serial CTD"
grep -q "CTD lines 60, samples 50, bad 10, partial 0" $A || fail "the CTD's lines: $(grep -o 'CTD lines.*' $A)"
grep -q "agent 1 finished: held 50 measurements (own 50" $A || fail "not every good line is a measurement: $(grep finished $A)"
[ "$(rows ctd/measurements.sqlite)" = 50 ] || fail "the store holds $(rows ctd/measurements.sqlite) measurements, not 50"
grep -q "rejected: CTD line 6: " $A || fail "the first bad line was not named"
echo "frontseat test passed"
