#!/bin/sh
# Lossy links without namespaces (runs unprivileged): the fleet3 mission on
# this host, once over perfect links and once with every agent and the
# field server dropping 30% of the gossip datagrams they send (Fast DDS's
# test transport, `--link-loss 0.3`; the simulator's links stay lossless).
# Then nothing is lost: every measurement in the store and in every agent
# once, equal checksums, the information within 5% of the lossless run,
# and the transport did drop about 30% of the datagrams.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-72}
for loss in 0 0.3; do
  timeout 120 "$TOOL" run "$SRC/tests/data/fleet3.yaml" --duration 60 --domain "$D" --out "loss-$loss" \
    --link-loss "$loss" --vehicles-dir "$SRC/vehicles" --no-progress 2> "loss-$loss.log" || fail "the run with loss $loss exited $?"
  D=$((D + 1))
done
"$PY" "$SRC/tests/check_mission.py" loss-0.3 --clean loss-0 --min-taken 180 || fail "nothing lost"
"$PY" - <<'PYEOF' || fail "the loss"
import glob, re
for f in sorted(glob.glob("loss-0.3/logs/auvmap-*.log")):
    if "sim" in f:
        continue
    m = re.search(r"dropped (\d+) of (\d+) gossip datagrams", open(f).read())
    assert m, "%s: no link-loss line" % f
    dropped, total = int(m.group(1)), int(m.group(2))
    assert total > 50 and 0.2 <= dropped / total <= 0.4, "%s: dropped %d of %d" % (f, dropped, total)
    print("%s: dropped %d of %d datagrams" % (f.split("/")[-1], dropped, total))
PYEOF
grep -q "link loss" loss-0/logs/auvmap-agent-1.log && fail "the lossless run dropped datagrams"
echo "loss test passed"
