#!/bin/sh
# The comms model on one host (receive gates): fleet3 with 60 m range, loss
# growing with distance, a shore gateway and a 3 kB/s sending budget per
# vehicle (the agents pace themselves to it), two minutes in lockstep at
# up to 8x real time (the gates, the budget and the anti-entropy keep the
# mission's time; in runs at 2x to 100x agents 1 and 3 ended with 88 to
# 116 of each other's 121 measurements).
# Vehicles 1 and 3 fly lanes 60 m
# or more apart, so they never hear each other: what each took reaches the
# other only through vehicle 2's repair answers. Checked: every gate lost
# messages to range, every process paced itself, agents 1 and 3 end holding
# at least half of each other's measurements (none could come directly),
# no store or journal holds a measurement twice, and the field server,
# often out of range, holds a part (at least a tenth) of what was taken.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-76}
# With a sending budget of 3 kB/s per vehicle on top.
sed 's/shore_m: \[0, 60, 0\]}/shore_m: [0, 60, 0], bandwidth_bytes_s: 3000}/' "$SRC/tests/data/fleet3-comms.yaml" > comms.yaml
grep -q "bandwidth_bytes_s: 3000" comms.yaml || fail "could not set the budget"
timeout 200 "$TOOL" run comms.yaml --vehicles-dir "$SRC/vehicles" --duration 120 --pace 8 --domain "$D" --out comms \
  --no-progress 2> comms.log || fail "the run exited $?"
"$PY" - <<'PYEOF' || fail "the comms model"
import re, sqlite3
for f in ["auvmap-agent-1", "auvmap-agent-2", "auvmap-agent-3", "auvmap-fieldserver"]:
    m = re.search(r"comms model: admitted (\d+), lost to range (\d+), lost to bandwidth (\d+)",
                  open("comms/logs/%s.log" % f).read())
    assert m and int(m.group(2)) > 0, "%s: %s" % (f, m and m.group(0))
    b = re.search(r"sending budget 3000 bytes/s: (\d+)", open("comms/logs/%s.log" % f).read())
    assert b, "%s: no sending budget line" % f
    print("%s: %s; %s skipped for the budget" % (f, m.group(0), b.group(1)))
def held(path):
    db = sqlite3.connect(path)
    n, distinct = db.execute("SELECT COUNT(*), COUNT(DISTINCT origin * 4294967296 + seq) FROM measurement").fetchone()
    assert n == distinct, "%s holds duplicates" % path
    return dict(db.execute("SELECT origin, COUNT(*) FROM measurement GROUP BY origin").fetchall())
j = {a: held("comms/journals/agent-%d.db" % a) for a in (1, 2, 3)}
own = {a: j[a][a] for a in (1, 2, 3)}
# Neither can hear the other, so whatever it holds of the other's came
# through vehicle 2. Completeness by the end is not asserted: the last
# ones may still be on their way over the lossy first hop.
relayed = (j[1].get(3, 0), j[3].get(1, 0))
assert 2 * min(relayed) >= min(own[1], own[3]), "relay through vehicle 2: %s" % j
store = held("comms/measurements.sqlite")
total = sum(own.values())
assert total // 10 <= sum(store.values()) < total, (store, own)
print("agents 1 and 3 hold %d and %d of each other's %d and %d; the field server %d of %d" %
      (j[1].get(3, 0), j[3].get(1, 0), own[3], own[1], sum(store.values()), total))
PYEOF
echo "comms test passed"
