#!/bin/sh
# A vehicle withdrawn mid-mission (security on): fleet3 at 4x real time,
# its live view over HTTPS; when the simulated clock passes 25 s the
# operator withdraws agent-2 from 5 s before then (`auvmap withdraw ...
# --send`, through the live view, with the operator's token). Then:
# - the field server and agents 1 and 3 removed what they held of vehicle
#   2's measurements since then from their maps, and took none of the
#   measurements and digests agent-2's participant wrote afterwards
#   (counted in their logs by topic), while still taking its plans and
#   statuses;
# - their final maps agree, and the field server's is the store's
#   measurements less those the withdrawal marks (`auvmap replay`
#   reproduces its checksum, and the view withdrawn_measurement lists the
#   stored ones);
# - the store's withdrawal table and every live agent's journal keep the
#   list; a read-only session may not withdraw anyone.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-160}
"$TOOL" certs "$SRC/tests/data/fleet3.yaml" --out certs 2> certs.log || fail "certs: $(cat certs.log)"
timeout 150 "$TOOL" run "$SRC/tests/data/fleet3.yaml" --duration 60 --realtime 4 --domain "$D" --out run --security certs \
  --http 127.0.0.1:0 --http-token-file certs/operator.token --http-viewer-token-file certs/viewer.token \
  --http-cert certs/liveview.pem --http-key certs/liveview.key --vehicles-dir "$SRC/vehicles" --no-progress 2> run.log &
run=$!
clock() { "$PY" -c "import json; print(json.load(open('run/progress.json')).get('clock_step', -1))" 2>/dev/null || echo -1; }
past() { [ "$(clock)" -ge 25 ]; }
wait_for 900 "the mission's clock never passed 25 s" past
k=$(clock)
from=$((k - 5))
URL=$("$PY" -c "import json; print(json.load(open('run/progress.json'))['http_url'])")
# A read-only session may not withdraw.
"$TOOL" withdraw certs agent-2 --from-t "$from" --send "$URL" --token-file certs/viewer.token 2> viewer.log &&
  fail "the viewer's token withdrew a vehicle"
grep -q "refused (403)" viewer.log || fail "the viewer's withdrawal: $(cat viewer.log)"
rm -f certs/withdrawn.txt certs/withdrawn.p7s certs/crl.pem && rm -rf certs/ca-db
"$TOOL" withdraw certs agent-2 --from-t "$from" --send "$URL" --token-file certs/operator.token 2> withdraw.log ||
  fail "withdraw: $(cat withdraw.log)"
cat withdraw.log
grep -q '"revision":1' withdraw.log || fail "the live view did not accept the list"
wait $run || fail "the mission exited $?"
for p in auvmap-fieldserver auvmap-agent-1 auvmap-agent-3; do
  log="run/logs/$p.log"
  grep -q "withdrawals revision 1: agent-2 withdrawn from t = $from s: [0-9]* of its measurements removed" "$log" ||
    fail "$p did not honour the withdrawal"
  n=$(sed -n "s/.*security on: [0-9]* measurements dropped for a missing or invalid origin signature, \([0-9]*\) for a key.*/\1/p" "$log" | tail -n 1)
  cut=$(grep "samples written by withdrawn identities' participants, dropped:" "$log" | tail -n 1)
  echo "$p: $(grep -o "agent-2 withdrawn from t = $from s: [0-9]* of its measurements removed" "$log" | head -n 1); refused ${n:-none} later ones by their signature; dropped what agent-2's participant wrote: ${cut#*dropped: }"
  # agent-2's participant goes on writing: none of its measurements or
  # digests is taken (what reaches here by another's relay is refused by
  # its key); its plans and statuses still are (the vehicle is still in
  # the water, to be avoided).
  m=$(echo "$cut" | sed -n 's|.*auvmap/measurement \([0-9]*\).*|\1|p')
  [ $((${n:-0} + ${m:-0})) -gt 0 ] || fail "$p refused none of vehicle 2's later measurements"
  echo "$cut" | grep -q "auvmap/digest [1-9]" || fail "$p still took vehicle 2's digests after the withdrawal"
  echo "$cut" | grep -q "auvmap/plan\|auvmap/status" && fail "$p dropped vehicle 2's plans or statuses: it must still avoid it"
done
"$PY" - "$from" <<'PYEOF' || fail "the withdrawn measurements"
import json, re, sqlite3, sys
frm = float(sys.argv[1])
db = sqlite3.connect("run/measurements.sqlite")
w = db.execute("SELECT revision, identity, origin, from_t FROM withdrawal").fetchall()
assert w == [(1, "agent-2", 2, frm)], w
marked = db.execute("SELECT COUNT(*) FROM withdrawn_measurement").fetchone()[0]
assert marked == db.execute("SELECT COUNT(*) FROM measurement WHERE origin = 2 AND t >= ?", (frm,)).fetchone()[0]
assert marked >= 1, "no stored measurement of vehicle 2 since %g s is marked" % frm
assert db.execute("SELECT value FROM meta WHERE key = 'withdrawals'").fetchone()[0].startswith("auvmap withdrawals v1")
sums = {"fieldserver": json.load(open("run/summary.json"))["map_checksums"]["fieldserver"]}
for a in (1, 3):
    line = [l for l in open("run/logs/auvmap-agent-%d.log" % a) if "finished: held" in l][-1]
    sums["agent %d" % a] = re.search(r"map checksum ([0-9a-f]+)", line).group(1)
    j = sqlite3.connect("run/journals/agent-%d.db" % a)
    assert "withdraw agent-2" in j.execute("SELECT value FROM meta WHERE key = 'withdrawals'").fetchone()[0], a
assert len(set(sums.values())) == 1, sums
print("withdrawn from %g s: %d stored measurements of vehicle 2 marked, in no map; the maps agree (%s)" % (
    frm, marked, sums["fieldserver"]))
PYEOF
"$TOOL" replay run > replay.log 2>&1 || fail "replay: $(cat replay.log)"
cat replay.log
grep -q "the same, bit for bit, as the recorded map of fieldserver" replay.log || fail "the replay differs"
grep -q "auvmap replay: withdrawals revision 1: agent-2 withdrawn" replay.log || fail "the replay withdrew nothing"
echo "withdraw test passed"
