# Shared by the cross-process test scripts (sourced, POSIX sh): a work
# directory removed at exit with every background job, Debian's Python,
# and small helpers.
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
DIR=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2>/dev/null; rm -rf "$DIR"' EXIT
cd "$DIR" || exit 1

# fail MESSAGE: prints it and the tails of every log here, exits 1.
fail() {
  echo "FAIL: $*"
  for f in "$DIR"/*.log "$DIR"/*/logs/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 12 "$f"; }; done
  exit 1
}

# wait_for TENTHS WHAT COMMAND...: runs COMMAND every 0.1 s until it
# succeeds; fails with "WHAT" after TENTHS tries.
wait_for() {
  tries=$1
  what=$2
  shift 2
  n=0
  until "$@"; do
    n=$((n + 1))
    [ $n -gt "$tries" ] && fail "$what"
    sleep 0.1
  done
}

# pid_of DOMAIN AGENT_ID: the agent process of a launcher's run.
pid_of() { pgrep -f -- "--domain $1 .*--id $2 " | head -n 1; }

# rows DB: the measurements an SQLite store or journal holds.
rows() {
  "$PY" -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute('SELECT COUNT(*) FROM measurement').fetchone()[0])" "$1" 2>/dev/null
}

# need_netns: exits 77 (skipped) where network namespaces cannot be made.
need_netns() {
  if ! ip netns add "amprobe$$" 2>/dev/null; then
    echo "network namespaces unavailable (not root?): skipped"
    exit 77
  fi
  ip netns del "amprobe$$"
}

# fleet_hosts [AUV2_ADDRESS]: the five test hosts of the fleet tests
# (simulator, three agents, field server), as a fleet file's hosts list.
fleet_hosts() {
  auv2=""
  [ -n "${1:-}" ] && auv2=", address: $1"
  printf 'hosts:\n'
  printf '  - {name: sim, kind: netns, runs: [sim]}\n'
  printf '  - {name: auv1, kind: netns, runs: ["agent:1"]}\n'
  printf '  - {name: auv2, kind: netns%s, runs: ["agent:2"]}\n' "$auv2"
  printf '  - {name: auv3, kind: netns, runs: ["agent:3"]}\n'
  printf '  - {name: shore, kind: netns, runs: [fieldserver]}\n'
}

# Cyclone DDS on the loopback interface with unicast discovery, as the
# launcher's localhost transport does for Fast DDS.
CYCLONE_LOOPBACK='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
