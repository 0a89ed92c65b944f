#!/bin/sh
# A lockstep mission's outcome depends on its seed alone: fleet3 with the
# NMPC for 60 s, run twice on this host, the second beside two busy loops
# (one per core, bounded in time). The map checksums and every figure of
# summary.json (but for times, CPU, memory and the DDS domain) are equal; a
# third run with another seed differs.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-153}
run() {  # run NAME SEED
  timeout 120 "$TOOL" run "$SRC/tests/data/fleet3.yaml" --planner nmpc --duration 60 --seed "$2" --domain "$D" \
    --out "$1" --vehicles-dir "$SRC/vehicles" --http off --no-progress 2> "$1.log" || fail "run $1 exited $?"
  D=$((D + 1))
}
run quiet 3
timeout 60 sh -c 'while :; do :; done' &
b1=$!
timeout 60 sh -c 'while :; do :; done' &
b2=$!
run busy 3
kill "$b1" "$b2" 2>/dev/null
wait "$b1" "$b2" 2>/dev/null
run other 4
"$PY" - <<'PYEOF' || fail "not reproduced"
import json
def flat(d, p=""):
    if isinstance(d, dict):
        return {k2: v2 for k, v in d.items() for k2, v2 in flat(v, p + "." + k).items()}
    if isinstance(d, list):
        return {k2: v2 for i, v in enumerate(d) for k2, v2 in flat(v, "%s[%d]" % (p, i)).items()}
    return {p: d}
timing = ("wall", "realtime_factor", "solve_ms", "rss", "cpu_s", "dds_domain", "pace")
def figures(name):
    return {k: v for k, v in flat(json.load(open(name + "/summary.json"))).items() if not any(t in k for t in timing)}
quiet, busy, other = figures("quiet"), figures("busy"), figures("other")
assert len(quiet) > 50, len(quiet)
diff = sorted(k for k in set(quiet) | set(busy) if quiet.get(k) != busy.get(k))
assert not diff, "differ: %s" % [(k, quiet.get(k), busy.get(k)) for k in diff[:6]]
assert quiet[".map_checksums.1"] != other[".map_checksums.1"], "another seed gave the same map"
rf = [json.load(open(n + "/summary.json"))["realtime_factor"] for n in ("quiet", "busy")]
print("%d figures equal, checksum %s; %.1fx real time alone, %.1fx beside two busy loops" %
      (len(quiet), quiet[".map_checksums.1"], rf[0], rf[1]))
PYEOF
echo "reproducible test passed"
