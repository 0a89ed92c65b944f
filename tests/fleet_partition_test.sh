#!/bin/sh
# A partition of an hour: `auvmap-tool fleet` on five network namespaces,
# in lockstep, vehicle 1 cut off from the fleet and the shore (not from its
# simulator) from 30 s to 3630 s of a 3700 s mission. After the heal every
# measurement is in every map and in the store exactly once and the map
# checksums agree: each late measurement was replayed at its own step,
# however old. Vehicle 1's hour of measurements reached the others by
# repair answers (vehicle 1's own, and those of whoever held a part first
# and relayed it: who answers which part is a race) and by the writers'
# transient-local history on rediscovery, its map history held
# a few dozen checkpoints, and the summary times the heal to agreement.
# Needs root; skipped (77) without.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
need_netns
D=${AUVMAP_TEST_DOMAIN:-152}
printf 'scenario: %s\n%s\nfaults:\n  - {kind: cut, between: [auv1, "*"], from_s: 30, until_s: 3630}\n' \
  "$SRC/tests/data/fleet3.yaml" "$(fleet_hosts)" > hour.yaml
# At most 150x real time: the cut lasts 24 s of wall time or more, longer
# than the profile's 10 s lease, so the peers drop vehicle 1 and its hour
# comes back by the repair protocol (a cut shorter than the lease is healed
# by DDS's own resends, as a short fade at sea would be).
timeout 250 "$TOOL" fleet hour.yaml --planner lawnmower --duration 3700 --pace 150 --domain "$D" --out hour \
  --vehicles-dir "$SRC/vehicles" --deploy-dir "$SRC/deploy" --no-progress 2> hour.log || fail "the fleet exited $?"
"$PY" "$SRC/tests/check_mission.py" hour --min-taken $((3 * 3600)) || fail "after the heal"
"$PY" - <<'PYEOF' || fail "the partition"
import json, re
log = open("hour.log").read()
begins = float(re.search(r"t = (\d+) s: cut between auv1 and \* begins", log).group(1))
ends = float(re.search(r"t = (\d+) s: cut between auv1 and \* ends", log).group(1))
assert ends - begins >= 3500, (begins, ends)  # applied on the simulated clock, within a poll
cut = [f for f in json.load(open("hour/summary.json"))["faults"] if f["kind"] == "cut"][0]
assert isinstance(cut["heal_to_agreement_wall_s"], (int, float)), cut
finished = {i: [l for l in open("hour/logs/auvmap-agent-%d.log" % i) if "finished: held" in l][-1] for i in (1, 2, 3)}
answers = {i: int(re.search(r"repair answers (\d+)", l).group(1)) for i, l in finished.items()}
checkpoints = {i: int(re.search(r"checkpoints held (\d+)", l).group(1)) for i, l in finished.items()}
shore = [l for l in open("hour/logs/auvmap-fieldserver.log") if "fieldserver finished" in l][-1]
answers["shore"] = int(re.search(r"repair answers (\d+)", shore).group(1))
# Only vehicle 1 had its hour of measurements to give, so it answered.
# The hour (about 3600) comes back by two paths that race: repair answers,
# and the last 4096 per writer that DDS resends on rediscovery (transient
# local). Runs have seen 1900 to 3700 by repair; that nothing was lost is
# check_mission's job above, so this asks only that the repair carried a
# large part.
assert answers[1] >= 1 and sum(answers.values()) >= 1000, answers
assert all(c <= 60 for c in checkpoints.values()), checkpoints
print("cut for %.0f s of simulated time; heal to agreement %.1f s wall; repair answers %s; checkpoints held %s" %
      (ends - begins, cut["heal_to_agreement_wall_s"], answers, checkpoints))
PYEOF
echo "fleet partition test passed"
