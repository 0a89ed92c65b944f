#!/bin/sh
# Several hosts: `auvmap-tool fleet` with the simulator on one network
# namespace, three agents on three others and the field server on a fifth,
# joined by a bridge; DDS over UDP only (the deploy/ profiles).
#
# 1. Multicast discovery (deploy/dds-multicast.xml): the mission completes
#    and every measurement reaches every agent and the field server; the
#    map checksums agree.
# 2. Unicast discovery (initial peers written from the fleet file) with
#    multicast dropped by nftables in every namespace: the same holds.
# 2b. A discovery server (Fast DDS's, started by the command on the field
#    server's host), multicast dropped: the same holds, the profile names
#    the server's address, and the server is gone afterwards.
# 3. Every namespace is removed afterwards.
# 4. A fleet with ssh hosts, --dry-run: the remote command lines use the
#    host's install prefix and profile; nothing starts, nothing is written.
# 5. A bad fleet file fails with status 2, naming the field.
# Needs root (network namespaces); skipped (77) without. Runs alone among
# the namespace tests (RESOURCE_LOCK netns): it counts the namespaces.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
need_netns
D=${AUVMAP_TEST_DOMAIN:-60}
before=$(ip netns list | wc -l)
hosts=$(fleet_hosts 10.231.0.22)
printf 'scenario: %s\ndiscovery: multicast\n%s\n' "$SRC/tests/data/fleet3.yaml" "$hosts" > multicast.yaml
printf 'scenario: %s\ndiscovery: unicast\nnetns: {block_multicast: true}\n%s\n' "$SRC/tests/data/fleet3.yaml" "$hosts" > unicast.yaml
printf 'scenario: %s\ndiscovery: server\nnetns: {block_multicast: true}\n%s\n' "$SRC/tests/data/fleet3.yaml" "$hosts" > server.yaml
check() {
  "$PY" - "$1" <<'PYEOF' || fail "summary checks of $1"
import json, sqlite3, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
m = s["measurements"]
taken = m["taken_total"]
assert taken >= 3 * 40, m
assert sorted(m["per_agent_known"]) == ["1", "2", "3"], m
for a, n in m["per_agent_known"].items():
    assert n == taken, "agent %s holds %d of %d" % (a, n, taken)
assert m["fieldserver"] == taken, m
assert sqlite3.connect(d + "/measurements.sqlite").execute("SELECT COUNT(*) FROM measurement").fetchone()[0] == taken
assert len(set(s["map_checksums"].values())) == 1 and len(s["map_checksums"]) == 4, s["map_checksums"]
assert all(p["ok"] for p in s["processes"]), s["processes"]
print("%s: %d measurements everywhere, checksum %s" % (d, taken, list(s["map_checksums"].values())[0]))
PYEOF
}
for kind in multicast unicast server; do
  timeout 150 "$TOOL" fleet "$kind.yaml" --planner lawnmower --duration 40 --domain "$D" --out "$kind" \
    --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> "$kind.log" || fail "the $kind fleet exited $?"
  check "$kind"
  D=$((D + 1))
done
grep -q '<address>10.231.0.22</address>' unicast/dds-unicast.xml || fail "the unicast profile lacks a host's address"
grep -q '<maxInitialPeersRange>4</maxInitialPeersRange>' unicast/dds-unicast.xml || fail "the unicast profile's port range"
grep -q '<address>10.231.0.14</address>' server/dds-discovery-server.xml || fail "the client profile lacks the server's address"
grep -q "discovery server on shore (10.231.0.14:11811)" server.log || fail "no discovery server started: $(tail -5 server.log)"
pgrep -f "fast-discovery-server -i 0 -l 10.231.0.14" > /dev/null && fail "the discovery server outlived the mission"
[ "$(ip netns list | wc -l)" -eq "$before" ] || fail "network namespaces left behind: $(ip netns list)"

printf 'scenario: %s\ndiscovery: unicast\nhosts:\n  - {name: sim, kind: netns, runs: [sim]}\n  - {name: auv1, kind: ssh, ssh: ops@192.0.2.11, address: 192.0.2.11, runs: ["agent:1", "agent:2", "agent:3"]}\n  - {name: shore, kind: ssh, ssh: ops@192.0.2.5, address: 192.0.2.5, prefix: /usr, runs: [fieldserver]}\n' \
  "$SRC/tests/data/fleet3.yaml" > ssh.yaml
"$TOOL" fleet ssh.yaml --dry-run --domain "$D" --out dry --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" 2> dry.log ||
  fail "the dry run exited $?"
grep -q "^auvmap-agent-2: ssh -tt -o BatchMode=yes ops@192.0.2.11 \"FASTRTPS_DEFAULT_PROFILES_FILE=/opt/auvmap/share/auvmap/deploy/dds-unicast.xml '/opt/auvmap/bin/auvmap-agent' '--scenario' '/opt/auvmap/share/auvmap/scenarios/fleet3.yaml'" dry.log ||
  fail "the agent's remote command line"
grep -q "^auvmap-fieldserver: ssh .*ops@192.0.2.5 .*'/usr/bin/auvmap-fieldserver'" dry.log || fail "the field server's remote command line"
grep -q "^auvmap-sim: /.*ip netns exec am[0-9]*-sim " dry.log || fail "the simulator's namespace"
grep -q "copy .*dds-unicast.xml to ops@192.0.2.11:/opt/auvmap/share/auvmap/deploy/dds-unicast.xml" dry.log || fail "the profile copy"
[ -e dry ] && fail "a dry run wrote results"
[ "$(ip netns list | wc -l)" -eq "$before" ] || fail "a dry run made namespaces"

printf 'scenario: %s\nhosts:\n  - {name: Sim, kind: netns, runs: [sim]}\n' "$SRC/tests/data/fleet3.yaml" > bad.yaml
"$TOOL" fleet bad.yaml --dry-run 2> bad.log
rc=$?
[ $rc -eq 2 ] || fail "a bad fleet file exited $rc, not 2"
grep -q 'hosts\[0\].name = Sim: must be 1 to 12 characters of a-z, 0-9 and -' bad.log || fail "the error does not name the field: $(cat bad.log)"
echo "fleet netns test passed"
