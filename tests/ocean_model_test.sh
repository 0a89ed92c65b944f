#!/bin/sh
# Missions on ocean-model files: the simulator's truth from one product's
# layout, the agents' forecast from another's, with a different current.
#   1. Files shaped as CMEMS, HYCOM and ROMS write them (ocean/ocean_files.py,
#      the netCDF library): a solid-body rotation placed on the vortex
#      scenario's geodetic origin, hourly from 2026-12-07; the truth at
#      0.01 rad/s, the forecast at 0.008 rad/s with a bias.
#   2. `auvmap flow` reads each back at the map's cell centres at mission
#      time 0 (00:30 UTC, halfway between two forecast times): within 1e-5
#      m/s of the closed form for the float products and 1e-3 for HYCOM's
#      packed shorts (the files' longitudes, latitudes and curvilinear
#      grid placed by GeographicLib).
#   3. The vortex mission on them (truth CMEMS, forecast HYCOM; then truth
#      ROMS, forecast CMEMS), three agents, 60 s with the lawnmower, between
#      real processes: the simulator and the agents name their own flows,
#      and nothing is lost (check_mission.py: every measurement stored once,
#      every agent holds all, the checksums agree).
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-147}
ORIGIN=41.52,-70.67
"$PY" "$SRC/tests/ocean/ocean_files.py" cmems truth-cmems.nc --origin $ORIGIN || fail "writing the CMEMS file"
"$PY" "$SRC/tests/ocean/ocean_files.py" roms truth-roms.nc --origin $ORIGIN || fail "writing the ROMS file"
"$PY" "$SRC/tests/ocean/ocean_files.py" hycom forecast-hycom.nc --origin $ORIGIN --omega 0.008 --bias 0.02,-0.01 ||
  fail "writing the HYCOM file"
"$PY" "$SRC/tests/ocean/ocean_files.py" cmems forecast-cmems.nc --origin $ORIGIN --omega 0.008 --bias 0.02,-0.01 ||
  fail "writing the second CMEMS file"

# A scenario: the vortex's with its flow replaced by the truth's file and
# a forecast section naming the other.
scenario() {
  "$PY" - "$SRC/scenarios/vortex.yaml" "$1" "$2" "$3" <<'PYEOF'
import re, sys
text = open(sys.argv[1]).read()
flow = ("flow:\n  kind: netcdf\n  file: %s\n  start_utc: 2026-12-07T00:30:00Z\n"
        "forecast:\n  flow: {kind: netcdf, file: %s, start_utc: 2026-12-07T00:30:00Z}\n" % (sys.argv[2], sys.argv[3]))
text, n = re.subn(r"\nflow:\n(  .*\n)+", "\n" + flow, text)
assert n == 1, "no flow section in the vortex scenario"
open(sys.argv[4], "w").write(text)
PYEOF
}
scenario truth-cmems.nc forecast-hycom.nc cmems-hycom.yaml || fail "the first scenario"
scenario truth-roms.nc forecast-cmems.nc roms-cmems.yaml || fail "the second scenario"

# The flows read back against the closed form at mission time 0.
check_flow() {  # scenario, --forecast or "", omega, bias north, bias east, tolerance
  "$TOOL" flow "$1" $2 --out flow.csv 2> flow.log || fail "auvmap flow $1 $2: $(cat flow.log)"
  "$PY" - "$3" "$4" "$5" "$6" <<'PYEOF' || fail "the flow of $1 $2"
import csv, sys
omega, bn, be, tol = (float(x) for x in sys.argv[1:])
w = omega * (1 + 0.25 * 0.5 / 4.0)  # 00:30, on the files' growth over four hours
worst = 0.0
for r in csv.DictReader(open("flow.csv")):
    x, y = float(r["x"]), float(r["y"])
    worst = max(worst, abs(float(r["u"]) - (-w * (y - 20) + bn)), abs(float(r["v"]) - (w * (x - 20) + be)))
assert worst < tol, "largest error %.3g m/s" % worst
print("read back within %.2g m/s of the closed form" % worst)
PYEOF
}
check_flow cmems-hycom.yaml "" 0.01 0 0 1e-5
check_flow cmems-hycom.yaml --forecast 0.008 0.02 -0.01 1e-3
check_flow roms-cmems.yaml "" 0.01 0 0 1e-5
check_flow roms-cmems.yaml --forecast 0.008 0.02 -0.01 1e-5

mission() {  # scenario, out, domain
  timeout 200 "$TOOL" run "$1" --planner lawnmower --agents 3 --duration 60 --domain "$3" --out "$2" \
    --vehicles-dir "$SRC/vehicles" --no-progress 2> "$2.log" || fail "the mission on $1 exited $?: $(tail -5 "$2.log")"
  grep -q "the true flow: gridded flow from '.*$4'" "$2/logs/auvmap-sim.log" || fail "$1: the simulator's flow"
  grep -q "(the forecast): gridded flow from '.*$5'" "$2/logs/auvmap-agent-1.log" || fail "$1: the agent's flow"
  "$PY" "$SRC/tests/check_mission.py" "$2" --live 1,2,3 --min-taken 100 || fail "the mission on $1"
}
mission cmems-hycom.yaml run-cmems-hycom "$D" truth-cmems.nc forecast-hycom.nc
mission roms-cmems.yaml run-roms-cmems "$((D + 1))" truth-roms.nc forecast-cmems.nc
echo "ocean-model files: both missions complete, nothing lost"
