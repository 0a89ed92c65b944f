#!/bin/sh
# The discovery-server profile (deploy/dds-discovery-server.xml) on this
# host's loopback (runs unprivileged): with the address set to 127.0.0.1
# and a port of the test's own,
# - without the server nothing meets: after 10 s the field server has not
#   heard the simulator's clock (so the profile really is a client's, and
#   no multicast discovery works behind its back);
# - with the discovery server (`fastdds discovery`) running, a fleet3 mission of 30 s completes
#   and every measurement reaches both agents and the store.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-126}
PORT=$((21000 + D))
sed -e "s|<address>192.168.10.1</address>|<address>127.0.0.1</address>|" -e "s|<port>11811</port>|<port>$PORT</port>|" \
  "$SRC/deploy/dds-discovery-server.xml" > ds.xml
grep -q "<port>$PORT</port>" ds.xml || fail "the profile has no server port to set"
export FASTRTPS_DEFAULT_PROFILES_FILE="$DIR/ds.xml"
set -- --planner lawnmower --agents 2 --duration 30 --domain "$D" --transport default --vehicles-dir "$SRC/vehicles" --no-progress
# 1. No server: nobody meets.
timeout 60 "$TOOL" run "$SRC/tests/data/fleet3.yaml" "$@" --out alone 2> alone.log &
alone=$!
sleep 10
clock=$("$PY" -c "import json; print(json.load(open('alone/progress.json')).get('clock_step', -1))" 2>/dev/null || echo -1)
kill -TERM $alone 2>/dev/null
wait $alone
[ "$clock" = "-1" ] || fail "without the discovery server the field server heard the clock (step $clock)"
# 2. With the server.
# (fast-discovery-server is what `fastdds discovery` runs; started directly
# it is the job this script kills at exit, not a grandchild.)
fast-discovery-server -i 0 -l 127.0.0.1 -p "$PORT" > server.log 2>&1 &
server=$!
sleep 1
kill -0 $server 2>/dev/null || fail "fastdds discovery did not start: $(cat server.log)"
timeout 120 "$TOOL" run "$SRC/tests/data/fleet3.yaml" "$@" --out with 2> with.log || fail "the run with the discovery server exited $?"
kill -TERM $server
"$PY" "$SRC/tests/check_mission.py" with --live 1,2 --min-taken 55 || fail "the mission with the discovery server"
echo "discovery server test passed"
