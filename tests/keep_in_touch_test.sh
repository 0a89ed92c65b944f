#!/bin/sh
# The NMPC's communication-range layer (planner.alpha_comms) in the comms
# model, through `./auvmap bench comms-layer`: tests/data/fleet3-touch.yaml,
# three vehicles launched beside a shore gateway at a corner of a 600 m
# square, the modems' range 150 m and the layer's 130 m, run for 600 s
# with the layer off and on (weight 10), seed 3. The bench reads where
# each vehicle was at each second from its own journal and when the field
# server stored each measurement from its store (received_t).
# The checks, which the run with the layer on must pass and the run with
# it off must fail:
#   - every vehicle spends at least SHARE of the mission within the
#     modems' range of a peer or of the gateway;
#   - the field server stored at least LIVE of the fleet's measurements
#     within 10 s of their being taken (what reached the shore in real
#     time, through the gateway and the relays).
# And with the layer on the field server stores at least RATIO times as
# many in real time as with it off. Run to run (real time, two loaded
# cores) the least share in touch with the layer on was 0.74 to 1.00 in
# seven runs, and with it off 0.33 to 0.87, while the field server stored
# 1273 to 1499 measurements within 10 s with the layer and 343 to 356
# without: the share in touch asks only for 0.7, the store tells the two
# apart. Nothing is held twice anywhere (the
# bench stops on a duplicate).
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-170}
SHARE=0.7
LIVE=0.5
RATIO=1.5
timeout 600 "$PY" "$SRC/tools/bench/comms_layer_bench.py" "$TOOL" "$SRC" --weights 0,10 --seeds 3 --domain "$D" \
  --out runs --json layer.json > layer.md 2> layer.log || fail "the bench exited $?"
cat layer.log layer.md
"$PY" - "$SHARE" "$LIVE" "$RATIO" <<'PYEOF' || fail "the communication-range layer"
import json, sys
share_wanted, live_wanted, ratio_wanted = (float(a) for a in sys.argv[1:])
off, on = json.load(open("layer.json"))["runs"]
assert off["weight"] == 0 and on["weight"] == 10, (off["weight"], on["weight"])
def passes(f):
    return min(f["in_touch"].values()) >= share_wanted and f["live"] >= live_wanted * f["taken"]
assert passes(on), "with the layer on: a vehicle in touch less than %s of the time, or less than %s in real time" % (
    share_wanted, live_wanted)
assert not passes(off), "the layer off passes the checks too: the scenario shows nothing"
assert on["live"] >= ratio_wanted * off["live"], "the field server stored %d in real time with the layer, %d without" % (
    on["live"], off["live"])
PYEOF
echo "keep-in-touch test passed"
