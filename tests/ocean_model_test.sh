#!/bin/sh
# Missions on ocean-model files: the simulator's truth from one product's
# layout, the agents' forecast from another's, with a different current.
#   1. Files shaped as CMEMS, HYCOM, ROMS (on depth levels and its own
#      s-levels on the staggered grid) and FVCOM write them (ocean/ocean_files.py,
#      the netCDF library): a solid-body rotation placed on the vortex
#      scenario's geodetic origin, hourly from 2026-12-07; the truth at
#      0.01 rad/s, the forecast at 0.008 rad/s with a bias.
#   2. `auvmap flow` reads each back at the map's cell centres at mission
#      time 0 (00:30 UTC, halfway between two forecast times): within 1e-5
#      m/s of the closed form for the float products and 1e-3 for HYCOM's
#      packed shorts (the files' longitudes, latitudes and curvilinear
#      grid placed by GeographicLib); FVCOM's mesh within the current's
#      change across one of its elements (its velocity is constant over each).
#   3. The vortex mission on them (truth CMEMS, forecast HYCOM, both with
#      land east of 30 m, inside the basin; then truth ROMS, forecast CMEMS),
#      three agents, 60 s with the lawnmower, between real processes: the
#      simulator and the agents name their own flows, and nothing is lost
#      (check_mission.py: every measurement stored once, every agent holds
#      all, the checksums agree).
#   4. Land is no part of the map: map.nc (through xarray's CF decoding)
#      has no values on the land cells and values on every other, no
#      measurement was taken ashore, and the metrics count water cells only.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-147}
ORIGIN=41.52,-70.67
"$PY" "$SRC/tests/ocean/ocean_files.py" cmems truth-cmems.nc --origin $ORIGIN --coast-east 30 || fail "writing the CMEMS file"
"$PY" "$SRC/tests/ocean/ocean_files.py" roms truth-roms.nc --origin $ORIGIN || fail "writing the ROMS file"
"$PY" "$SRC/tests/ocean/ocean_files.py" fvcom truth-fvcom.nc --origin $ORIGIN || fail "writing the FVCOM file"
"$PY" "$SRC/tests/ocean/ocean_files.py" roms-native truth-roms-native.nc --origin $ORIGIN || fail "writing ROMS's own file"
"$PY" "$SRC/tests/ocean/ocean_files.py" hycom forecast-hycom.nc --origin $ORIGIN --omega 0.008 --bias 0.02,-0.01 --coast-east 30 ||
  fail "writing the HYCOM file"
"$PY" "$SRC/tests/ocean/ocean_files.py" cmems forecast-cmems.nc --origin $ORIGIN --omega 0.008 --bias 0.02,-0.01 ||
  fail "writing the second CMEMS file"

# A scenario: the vortex's with its flow replaced by the truth's file and
# a forecast section naming the other.
scenario() {
  "$PY" - "$SRC/tests/data/vortex40.yaml" "$1" "$2" "$3" <<'PYEOF'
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
scenario truth-fvcom.nc forecast-hycom.nc fvcom-hycom.yaml || fail "the third scenario"
scenario truth-roms-native.nc forecast-cmems.nc roms-native-cmems.yaml || fail "the fourth scenario"

# The flows read back against the closed form at mission time 0.
check_flow() {  # scenario, --forecast or "", omega, bias north, bias east, tolerance, checked east of
  "$TOOL" flow "$1" $2 --out flow.csv 2> flow.log || fail "auvmap flow $1 $2: $(cat flow.log)"
  "$PY" - "$3" "$4" "$5" "$6" "$7" <<'PYEOF' || fail "the flow of $1 $2"
import csv, sys
omega, bn, be, tol, east_max = (float(x) for x in sys.argv[1:])
w = omega * (1 + 0.25 * 0.5 / 4.0)  # 00:30, on the files' growth over four hours
worst = 0.0
for r in csv.DictReader(open("flow.csv")):
    x, y = float(r["x"]), float(r["y"])
    if y > east_max:
        continue  # near the coast the resampling mixes water and land
    worst = max(worst, abs(float(r["u"]) - (-w * (y - 20) + bn)), abs(float(r["v"]) - (w * (x - 20) + be)))
assert worst < tol, "largest error %.3g m/s" % worst
print("read back within %.2g m/s of the closed form" % worst)
PYEOF
}
check_flow cmems-hycom.yaml "" 0.01 0 0 1e-5 19
check_flow cmems-hycom.yaml --forecast 0.008 0.02 -0.01 1e-3 17
check_flow roms-cmems.yaml "" 0.01 0 0 1e-5 40
check_flow roms-cmems.yaml --forecast 0.008 0.02 -0.01 1e-5 40
# FVCOM's velocity is constant over each element (its control volume): the
# closed form is met within the current's change across an element.
check_flow fvcom-hycom.yaml "" 0.01 0 0 0.06 40
# ROMS's own u and v, averaged from the staggered points to the rho-points
# (exact for this linear current) and turned by angle.
check_flow roms-native-cmems.yaml "" 0.01 0 0 1e-5 40

mission() {  # scenario, out, domain
  timeout 200 "$TOOL" run "$1" --planner lawnmower --agents 3 --duration 60 --domain "$3" --out "$2" \
    --vehicles-dir "$SRC/vehicles" --no-progress 2> "$2.log" || fail "the mission on $1 exited $?: $(tail -5 "$2.log")"
  grep -q "the true flow: gridded flow from '.*$4'" "$2/logs/auvmap-sim.log" || fail "$1: the simulator's flow"
  grep -q "(the forecast): gridded flow from '.*$5'" "$2/logs/auvmap-agent-1.log" || fail "$1: the agent's flow"
  "$PY" "$SRC/tests/check_mission.py" "$2" --live 1,2,3 --min-taken 100 || fail "the mission on $1"
}
mission cmems-hycom.yaml run-cmems-hycom "$D" truth-cmems.nc forecast-hycom.nc
"$PY" - <<'PYEOF' || fail "land in the first mission"
import json, math, sqlite3
import numpy as np
import xarray as xr
ds = xr.open_dataset("run-cmems-hycom/map.nc", decode_cf=True)
est = ds["estimate"].isel(time=-1).values  # (z, y, x)
east = ds["y"].values
land = np.isnan(est)
assert land.any() and not land.all(), "no land, or nothing but land, in map.nc"
# Land lies east, water west: the forecast's coast (HYCOM's nodes 12.5 m
# apart, resampled) between 20 and 32 m east.
ashore = east[np.where(land.any(axis=(0, 2)))[0]]
afloat = east[np.where((~land).all(axis=(0, 2)))[0]]
assert ashore.min() > 20 and afloat.max() < 32 and ashore.min() > afloat.max(), (ashore, afloat)
assert not np.isnan(ds["variance"].isel(time=-1).values[~land]).any()
rows = sqlite3.connect("run-cmems-hycom/measurements.sqlite").execute("SELECT MAX(py) FROM measurement").fetchone()
assert rows[0] < 32.0, "a measurement at %.1f m east, ashore" % rows[0]
s = json.load(open("run-cmems-hycom/summary.json"))
print("land: %d of %d cells of map.nc without values (east of %.1f m); the farthest measurement east at %.1f m; "
      "final information share %.3f of the water's" % (land.sum(), land.size, ashore.min(), rows[0],
                                                       s["information"]["final_share"]))
PYEOF
mission roms-cmems.yaml run-roms-cmems "$((D + 1))" truth-roms.nc forecast-cmems.nc
mission fvcom-hycom.yaml run-fvcom-hycom "$((D + 2))" truth-fvcom.nc forecast-hycom.nc
mission roms-native-cmems.yaml run-roms-native-cmems "$((D + 3))" truth-roms-native.nc forecast-cmems.nc
echo "ocean-model files: every mission complete, nothing lost"
