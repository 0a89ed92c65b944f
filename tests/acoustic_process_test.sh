#!/bin/sh
# The acoustic path between real processes: the vortex mission, five
# lawnmower vehicles, 300 s in lockstep as fast as the processes go (the
# anti-entropy keeps the mission's time, so the catch-up takes the same
# simulated seconds at any pace), the vehicles submerged (the IP path down
# between them and to the shore station) for the first 180 s with acoustic
# modems at 600 bit/s (64-byte frames, TDMA), then a surfacing: a full link
# from 180 s on, through the agents' linger after the end. Run without
# security and with it (each batch signed once by its origin, Ed25519, and
# checked by every receiver). Checked:
#   - the simulator's channel sent frames and its modems heard them; no
#     agent refused a frame or (with security) a batch;
#   - while submerged, every agent held at least half of its peers'
#     measurements, quantised (each agent's count of peers' measurements
#     received quantised, against what its peers had taken by 180 s);
#   - after the surfacing every quantised measurement was replaced by its
#     exact version, and every one of them lay within the documented
#     quantisation bounds of it;
#   - the catch-up repeats less than it did: each agent's duplicates
#     (measurements it got again, by any path) stay below twice its peers'
#     measurements (about three times before repairs stopped repeating
#     each other; 410 to 940 of 1186 measured), and its modem fell quiet
#     once every vehicle was heard over IP;
#   - the shore gateway's modem (the field server's) heard the frames and
#     held at least a quarter of the submerged time's measurements
#     quantised until the exact ones came;
#   - the store holds every measurement exactly once at full precision
#     (each origin's rows the same, bit for bit, as its own journal's),
#     every agent holds all of them, and every map checksum agrees with
#     the field server's (check_mission.py);
#   - then, out of range (fleet3, 60 m modems): what vehicles 1 and 3
#     hold of each other's measurements came only through vehicle 2's
#     relays, and some did.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-140}
{
  sed '/^comms:/,$d' "$SRC/tests/data/vortex40.yaml"
  cat <<'YAML'
comms:
  enabled: true
  range_m: 500
  loss_at_range: 0.3
  shore_m: [-200, 0, 0]
  modem: {bit_rate_bps: 600, frame_bytes: 64}
  full_link_windows_s: [[180, 400]]
YAML
} > acoustic.yaml
grep -q "bit_rate_bps: 600" acoustic.yaml || fail "could not set the modems"
# Without security, then with it (each batch signed once by its origin
# with Ed25519 and checked by every receiver).
"$TOOL" certs acoustic.yaml --out certs 2> certs.log || fail "certs exited $?"
for sec in off on; do
  extra=""
  [ $sec = on ] && extra="--security certs"
  rm -rf run
  # shellcheck disable=SC2086
  timeout 300 "$TOOL" run acoustic.yaml --planner lawnmower --domain "$D" --out run --vehicles-dir "$SRC/vehicles" \
    --no-progress $extra 2> run.log || fail "the run (security $sec) exited $?"
  echo "security $sec:"
  SEC=$sec "$PY" - <<'PYEOF' || fail "the acoustic path (security $sec)"
import os, re, sqlite3
sim = open("run/logs/auvmap-sim.log").read()
m = re.search(r"acoustic channel: frames offered (\d+), refused (\d+) .* sent (\d+); receptions delivered (\d+)", sim)
assert m and int(m.group(3)) > 100 and int(m.group(4)) > 300, m and m.group(0)
print(m.group(0))
db = sqlite3.connect("run/measurements.sqlite")
before = dict(db.execute("SELECT origin, COUNT(*) FROM measurement WHERE t <= 180 GROUP BY origin").fetchall())
for a in range(1, 6):
    log = open("run/logs/auvmap-agent-%d.log" % a).read()
    m = re.search(r"\((\d+) bytes: (\d+) measurements in (\d+) batches.*refused (\d+); peers' measurements held quantised "
                  r"(\d+), replaced by the exact ones (\d+), within the bounds (\d+) of (\d+)", log)
    assert m, "agent %d: no acoustic line" % a
    _, _, batches, refused, quantised, upgraded, within, checked = map(int, m.groups())
    peers = sum(n for o, n in before.items() if o != a)
    fin = re.search(r"peers (\d+)\), .* duplicates (\d+),", log)
    quiet = re.search(r"own slots left quiet with every vehicle on IP (\d+)", log)
    assert fin and quiet, "agent %d: no final line" % a
    held_peers, duplicates = map(int, fin.groups())
    assert duplicates < 2 * held_peers, "agent %d got %d of its %d peers' measurements again" % (a, duplicates, held_peers)
    assert int(quiet.group(1)) > 0, "agent %d: its modem never fell quiet on IP" % a
    assert refused == 0, "agent %d refused %d frames" % (a, refused)
    assert 2 * quantised >= peers, "agent %d: %d quantised of its peers' %d" % (a, quantised, peers)
    assert upgraded == quantised and within == checked == upgraded, "agent %d: %s" % (a, m.group(0))
    if os.environ["SEC"] == "on":
        assert "rejected 0," in log, "agent %d rejected some (a batch signature?)" % a
    print("agent %d: %d of its peers' %d measurements of the first 180 s held quantised (%d batches sent); all %d "
          "replaced, within the bounds; %d duplicates, %s own slots quiet on IP" %
          (a, quantised, peers, batches, upgraded, duplicates, quiet.group(1)))
# The shore gateway (200 m off the basin, within the modems' range) heard
# the frames: its live map held at least a quarter of the fleet's
# measurements of the submerged time quantised until the exact ones came
# (a fifth with signed batches, whose signatures leave a frame less room:
# 212 of 885 in one run); the store took only those.
fs = open("run/logs/auvmap-fieldserver.log").read()
m = re.search(r"acoustic gateway: frames received (\d+), refused (\d+); measurements held quantised (\d+), replaced by "
              r"the exact ones (\d+)", fs)
assert m, "the field server has no acoustic gateway line"
frames, refused, quantised, upgraded = map(int, m.groups())
taken = sum(before.values())  # the fleet's measurements of the submerged time
share = 5 if os.environ["SEC"] == "on" else 4
assert frames > 100 and refused == 0 and share * quantised >= taken and upgraded == quantised, "%s (of %d)" % (m.group(0), taken)
print(m.group(0))
# Full precision: the store's rows of each origin are, bit for bit, the
# origin's own journal's.
cols = "origin, seq, t, px, py, pz, cxx, cxy, cxz, cyy, cyz, czz, value, r"
for a in range(1, 6):
    own = sqlite3.connect("run/journals/agent-%d.db" % a).execute(
        "SELECT %s FROM measurement WHERE origin = ? ORDER BY seq" % cols, (a,)).fetchall()
    stored = db.execute("SELECT %s FROM measurement WHERE origin = ? ORDER BY seq" % cols, (a,)).fetchall()
    assert own and own == stored, "origin %d: the store's %d rows differ from its journal's %d" % (a, len(stored), len(own))
print("the store's rows are the origins' own, at full precision")
PYEOF
  "$PY" "$SRC/tests/check_mission.py" run --live 1,2,3,4,5 || fail "after the surfacing (security $sec)"
done

# Out of range: fleet3's three vehicles on lanes 40 m apart with modems of
# 60 m range and the shore station out of reach, two minutes submerged.
# Vehicles 1 and 3 never hear each other: what each holds of the other
# came through vehicle 2's relays. (Signed relays are checked in the
# link's unit tests: with a signature on every batch of three or four
# measurements, the middle's share of the channel carried too few whole
# relayed batches here to count on.)
sed 's/^comms: .*$/comms: {enabled: true, range_m: 60, loss_at_range: 0.3, shore_m: [-500, 60, 0], modem: {bit_rate_bps: 600, frame_bytes: 64}}/' \
  "$SRC/tests/data/fleet3-comms.yaml" > line.yaml
grep -q "range_m: 60," line.yaml || fail "could not set the line's modems"
rm -rf run
timeout 200 "$TOOL" run line.yaml --planner lawnmower --domain "$D" --out run --vehicles-dir "$SRC/vehicles" \
  --no-progress 2> run.log || fail "the line's run exited $?"
"$PY" - <<'PYEOF' || fail "relays across the line"
import re
held, relayed = {}, {}
for a in (1, 2, 3):
    log = open("run/logs/auvmap-agent-%d.log" % a).read()
    m = re.search(r"; (\d+) batches relayed, .*refused (\d+);", log)
    o = re.search(r"peers' measurements held by origin \(of them quantised\): (.*)", log)
    assert m and o and "rejected 0," in log, "agent %d: %s" % (a, m and m.group(0))
    assert m.group(2) == "0", "agent %d refused frames" % a
    relayed[a] = int(m.group(1))
    held[a] = {int(k): int(n) for k, n, q in re.findall(r"(\d+): (\d+) \((\d+)\)", o.group(1))}
    print("agent %d relayed %d batches; holds of its peers %s" % (a, relayed[a], held[a]))
assert relayed[2] > 0 and relayed[1] == relayed[3] == 0, relayed
# A relayed batch crosses whole or not at all (three frames of 64 bytes,
# each lost at random at 40 m): runs have carried 0 to 16 each way, so the
# check is that some crossed, not that both directions did.
assert held[1].get(3, 0) + held[3].get(1, 0) > 0, held
PYEOF
echo "acoustic test passed"
