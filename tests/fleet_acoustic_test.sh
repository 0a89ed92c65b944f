#!/bin/sh
# Acoustic and IP hosts: `auvmap-tool fleet` with fleet3 on acoustic modems
# (600 bit/s, 64-byte frames, TDMA; a full-link window from 70 s on), the
# simulator, three agents and the field server on five network namespaces.
# The fleet file marks the hosts of vehicles 1 and 2 `links: ip` (a
# surface vehicle's radio, say) and leaves vehicle 3's acoustic, so the
# simulator's IP path (nftables rules in the namespaces) is up between 1,
# 2 and the shore all along and to 3 only in the window. 100 s at 4x real
# time (the launcher follows the link table in wall time). Checked at
# t = 60 s, from each agent's progress line:
#   - agents 1 and 2 held the other's measurements exact (over IP) and
#     vehicle 3's quantised (over the modems);
#   - agent 3 held its peers' measurements quantised only (the rules
#     are set from the start positions before any process starts);
# and at the end every measurement is in every map and in the store once,
# with every map checksum equal (the window's catch-up). A fleet file that
# marks a host's links where the scenario has no modems fails with status
# 2, naming the field. Needs root (network namespaces); skipped (77)
# without.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
need_netns
D=${AUVMAP_TEST_DOMAIN:-144}
sed 's/^comms: .*$/comms: {enabled: true, range_m: 500, loss_at_range: 0.3, shore_m: [0, 60, 0], modem: {bit_rate_bps: 600, frame_bytes: 64}, full_link_windows_s: [[70, 200]]}/' \
  "$SRC/tests/data/fleet3-comms.yaml" > ac3.yaml
grep -q "bit_rate_bps: 600" ac3.yaml || fail "could not set the modems"
fleet_hosts | sed -e 's/name: auv1, kind: netns,/name: auv1, kind: netns, links: ip,/' \
                  -e 's/name: auv2, kind: netns,/name: auv2, kind: netns, links: ip,/' > hosts.yaml
printf 'scenario: %s/ac3.yaml\ndiscovery: multicast\n' "$DIR" | cat - hosts.yaml > fleet.yaml
[ "$(grep -c 'links: ip' fleet.yaml)" -eq 2 ] || fail "could not mark the hosts"
timeout 200 "$TOOL" fleet fleet.yaml --planner lawnmower --duration 100 --pace 4 --domain "$D" --out run \
  --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> run.log || fail "the fleet exited $?"
grep -q "vehicles on IP links: 1, 2; the others' links are acoustic" run/logs/auvmap-sim.log || fail "the simulator's IP vehicles"
"$PY" - <<'PYEOF' || fail "the two paths"
import json, re, sqlite3
held = {}
for a in (1, 2, 3):
    log = open("run/logs/auvmap-agent-%d.log" % a).read()
    m = re.search(r"progress at t = 60 s: .* \(own (\d+), peers (\d+), quantised (\d+)\)", log)
    assert m, "agent %d: no progress line at 60 s" % a
    own, peers, quantised = map(int, m.groups())
    held[a] = (peers - quantised, quantised)
    print("agent %d at 60 s: peers' measurements held exact %d, quantised %d" % (a, peers - quantised, quantised))
for a in (1, 2):
    exact, quantised = held[a]
    assert exact >= 50 and quantised >= 20, "agent %d: %s" % (a, held[a])  # the other IP vehicle's exact, 3's quantised
exact, quantised = held[3]
assert quantised >= 60 and exact == 0, "agent 3: %s" % (held[3],)  # all over the modems, none over IP
s = json.load(open("run/summary.json"))
m = s["measurements"]
taken = m["taken_total"]
assert taken >= 3 * 100, m
assert all(n == taken for n in m["per_agent_known"].values()) and len(m["per_agent_known"]) == 3, m
assert m["fieldserver"] == taken, m
assert sqlite3.connect("run/measurements.sqlite").execute("SELECT COUNT(*) FROM measurement").fetchone()[0] == taken
assert len(set(s["map_checksums"].values())) == 1 and len(s["map_checksums"]) == 4, s["map_checksums"]
print("after the window: %d measurements everywhere, checksum %s" % (taken, list(s["map_checksums"].values())[0]))
PYEOF
printf 'scenario: %s\n' "$SRC/tests/data/fleet3.yaml" | cat - hosts.yaml > nomodem.yaml
"$TOOL" fleet nomodem.yaml --dry-run 2> nomodem.log
rc=$?
[ $rc -eq 2 ] || fail "a mark without modems exited $rc, not 2"
grep -q 'hosts\[1\].links = ip: needs acoustic modems in the scenario (comms.modem of fleet3)' nomodem.log ||
  fail "the error does not name the field: $(cat nomodem.log)"
echo "fleet acoustic test passed"
