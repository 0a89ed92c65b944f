#!/bin/sh
# A flood (runs unprivileged): a fleet member gone bad (agent-2's valid DDS
# identity) publishes 1,000 measurements a second during a secure fleet3
# mission (60 s at 4x): replays of what it hears, a made-up vehicle, seqs
# beyond any sensor rate, times outside the mission, non-finite values,
# positions outside the grid, made-up values under vehicle 1's name, and
# repair batches of them. Then: the mission completed at speed, nothing of
# the flood is held (every agent and the store hold exactly the fleet's
# measurements, equal checksums), every process's resident memory stayed
# bounded, and the rejects are reported.
set -u
TOOL=$1
SRC=$2
CHECK=$3
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-116}
"$TOOL" certs "$SRC/tests/data/fleet3.yaml" --out certs 2> /dev/null || fail "certs"
timeout 60 "$CHECK" --flood "$D" 18 certs > flood.log 2>&1 &
flood=$!
timeout 120 "$TOOL" run "$SRC/tests/data/fleet3.yaml" --duration 60 --realtime 4 --domain "$D" --out run --security certs \
  --vehicles-dir "$SRC/vehicles" --no-progress 2> run.log || fail "the run exited $?"
wait $flood
cat flood.log
"$PY" "$SRC/tests/check_mission.py" run --min-taken 180 || fail "the fleet's measurements"
"$PY" - <<'PYEOF' || fail "the flood"
import json, re, sqlite3
s = json.load(open("run/summary.json"))
sent = int(re.search(r"flood sent (\d+)", open("flood.log").read()).group(1))
assert sent > 10000, "the flood sent only %d" % sent
origins = dict(sqlite3.connect("run/measurements.sqlite").execute("SELECT origin, COUNT(*) FROM measurement GROUP BY origin").fetchall())
assert set(origins) == {1, 2, 3}, origins
assert s["realtime_factor"] >= 3.0, "the mission stalled: %.2fx real time (4x asked)" % s["realtime_factor"]
peaks = {p["name"]: p["peak_rss_mb"] for p in s["processes"]}
assert all(mb < 200 for mb in peaks.values()), peaks
rejected = {}
for p in ("agent-1", "agent-2", "agent-3", "fieldserver"):
    text = open("run/logs/auvmap-%s.log" % p).read()
    rejected[p] = int(re.findall(r"security on: (\d+) measurements dropped", text)[-1])
assert all(n >= 100 for n in rejected.values()), rejected
print("flood of %d: the mission ran at %.1fx, held only the fleet's measurements; dropped for their signature: %s; "
      "peak memory (MB): %s" % (sent, s["realtime_factor"], rejected, {k: round(v, 1) for k, v in peaks.items()}))
PYEOF
echo "flood test passed"
