#!/bin/sh
# Dropped links: `auvmap-tool fleet` on five network namespaces, in real
# time at 4x, with nftables dropping 30% of the packets at random on every
# link between vehicles and between vehicles and shore, and vehicle 1 cut
# off from the fleet (not from its simulator) for a minute, from 10 s to
# 70 s of the 120 s mission (50 s after the heal, 12 s of wall time at 4x
# for the repairs to be timed while the mission runs). After the
# heal: every measurement any agent took is in every agent's map and in the
# field server's store exactly once, the final map checksums agree, the
# summary times the heal to agreement, and the final information is within
# 5% of the same mission over perfect links.
# Then a partition that never heals and is not transitive: vehicle 1 never
# hears vehicle 3 nor the shore; both hear vehicle 2. Vehicle 1's
# measurements reach them, and theirs reach it, only through vehicle 2's
# repair answers. Last, the scenario's comms model applied as network rules.
# Needs root; skipped (77) without.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
need_netns
D=${AUVMAP_TEST_DOMAIN:-64}
hosts=$(fleet_hosts)
printf 'scenario: %s\n%s\n' "$SRC/tests/data/fleet3.yaml" "$hosts" > clean.yaml
printf 'scenario: %s\n%s\nfaults:\n' "$SRC/tests/data/fleet3.yaml" "$hosts" > faults.yaml
for pair in "auv1, auv2" "auv1, auv3" "auv2, auv3" "auv1, shore" "auv2, shore" "auv3, shore"; do
  printf '  - {kind: loss, between: [%s], share: 0.3}\n' "$pair" >> faults.yaml
done
printf '  - {kind: cut, between: [auv1, "*"], from_s: 10, until_s: 70}\n' >> faults.yaml
for kind in clean faults; do
  timeout 150 "$TOOL" fleet "$kind.yaml" --planner lawnmower --duration 120 --realtime 4 --domain "$D" --out "$kind" \
    --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> "$kind.log" || fail "the $kind fleet exited $?"
  D=$((D + 1))
done
grep -q "cut between auv1 and \* begins" faults.log || fail "the cut did not begin"
grep -q "cut between auv1 and \* ends" faults.log || fail "the cut did not end"
"$PY" "$SRC/tests/check_mission.py" faults --clean clean --min-taken 270 || fail "after the heal"
"$PY" - <<'PYEOF' || fail "the heal was not timed"
import json
cut = [f for f in json.load(open("faults/summary.json"))["faults"] if f["kind"] == "cut"][0]
heal = cut["heal_to_agreement_wall_s"]
assert isinstance(heal, (int, float)) and heal >= 0, cut
print("heal to agreement %.1f s wall" % heal)
PYEOF
# The non-transitive partition, in lockstep.
printf 'scenario: %s\n%s\nfaults:\n  - {kind: cut, between: [auv1, auv3]}\n  - {kind: cut, between: [auv1, shore]}\n' \
  "$SRC/tests/data/fleet3.yaml" "$hosts" > hops.yaml
timeout 150 "$TOOL" fleet hops.yaml --planner lawnmower --duration 60 --domain "$D" --out hops \
  --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> hops.log || fail "the multi-hop fleet exited $?"
"$PY" - <<'PYEOF' || fail "multi-hop"
import json, re
s = json.load(open("hops/summary.json"))
m = s["measurements"]
# The field server never hears vehicle 1's status: count what each agent
# says it took.
lines = [[l for l in open("hops/logs/auvmap-agent-%d.log" % i) if "finished: held" in l][-1] for i in (1, 2, 3)]
taken = sum(int(re.search(r"own (\d+)", l).group(1)) for l in lines)
assert taken >= 3 * 60 and m["fieldserver"] == taken, (taken, m)
for line in lines:
    assert "held %d measurements" % taken in line, line
answers = [int(re.search(r"repair answers (\d+)", [l for l in open("hops/logs/auvmap-agent-%d.log" % i)
                                                   if "finished: held" in l][-1]).group(1)) for i in (1, 2, 3)]
assert answers[1] > 0, "vehicle 2 relayed nothing: %s" % answers
print("multi-hop: %d measurements everywhere; repair answers by agent %s" % (taken, answers))
PYEOF
# The comms model applied by the network: fleet3-comms on the same hosts,
# its link table (written by the simulator) turned into nftables rules as
# the vehicles move. Vehicles 1 and 3 are never in range of each other;
# the shore gateway hears each vehicle only near it.
D=$((D + 1))
printf 'scenario: %s\n%s\n' "$SRC/tests/data/fleet3-comms.yaml" "$hosts" > comms.yaml
timeout 200 "$TOOL" fleet comms.yaml --planner lawnmower --duration 120 --realtime 3 --domain "$D" --out comms \
  --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> comms.log || fail "the comms fleet exited $?"
grep -q "comms model" comms/logs/auvmap-agent-1.log && fail "agents gated what the network already drops"
"$PY" - <<'PYEOF' || fail "comms model in the network"
import json, sqlite3
links = json.load(open("comms/links.json"))
loss = {(a, b): x for a, b, x in links["links"]}
assert loss[(1, 3)] == 1.0 and 0.0 < loss[(1, 2)] < 1.0, loss
def held(path):
    return dict(sqlite3.connect(path).execute("SELECT origin, COUNT(*) FROM measurement GROUP BY origin").fetchall())
j = {a: held("comms/journals/agent-%d.db" % a) for a in (1, 2, 3)}
own = {a: j[a][a] for a in (1, 2, 3)}
# Neither can hear the other, so whatever it holds of the other's came
# through vehicle 2. Completeness by the end is not asserted: the last
# ones may still be on their way over the lossy first hop.
relayed = (j[1].get(3, 0), j[3].get(1, 0))
assert 2 * min(relayed) >= min(own[1], own[3]), "relay through vehicle 2: %s" % j
store = sum(held("comms/measurements.sqlite").values())
assert sum(own.values()) // 10 <= store < sum(own.values()), (store, own)
print("comms in the network: agents 1 and 3 hold %d and %d of each other's %d and %d; the field server %d of %d" %
      (j[1].get(3, 0), j[3].get(1, 0), own[3], own[1], store, sum(own.values())))
PYEOF
echo "fleet faults test passed"
