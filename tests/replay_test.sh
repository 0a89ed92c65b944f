#!/bin/sh
# Replay: a finished mission's map rebuilt from its record.
#   1. The shipped vortex mission as shipped (five NMPC agents, 300 s),
#      between real processes.
#   2. `replay DIR` rebuilds the field server's map from the store and
#      `replay DIR --journal` agent 2's from its journal: both map checksums
#      the same, bit for bit, as the mission recorded; the store is read
#      only (its bytes unchanged).
#   3. What if: the scenario's own process noise given explicitly gives the
#      recorded checksum again (map.nc and metrics.json written) and the
#      mission's own final RMSE and consistency against the truth rebuilt
#      from the scenario; 500 times more loses information.
#   4. map.nc (the mission's) opens with xarray and CF decoding: latitude
#      and longitude are its coordinates, the time axis decodes, and a
#      stored measurement's cell lies where the closed form on WGS84 puts it;
#      every stored row's own latitude and longitude are the closed form's
#      and lie within half a cell of that cell's in map.nc.
#   5. A row altered by hand fails its check: the replay counts it, says
#      the map differs and exits 1; a directory that is not a mission's
#      record fails with status 2, naming it.
set -u
TOOL=$1
SRC=$2
. "$SRC/tests/lib.sh"
D=${AUVMAP_TEST_DOMAIN:-146}
timeout 250 "$TOOL" run "$SRC/scenarios/vortex.yaml" --duration 300 --domain "$D" --out run \
  --vehicles-dir "$SRC/vehicles" --no-progress 2> run.log || fail "the mission exited $?"
before=$(sha256sum run/measurements.sqlite)
"$TOOL" replay run 2> replay.log || fail "the replay of the store exited $?"
grep -q "the same, bit for bit, as the recorded map of fieldserver" replay.log || fail "the store's replay: $(cat replay.log)"
"$TOOL" replay run --journal run/journals/agent-2.db 2> journal.log || fail "the replay of a journal exited $?"
grep -q "the same, bit for bit, as the recorded map of 2" journal.log || fail "the journal's replay: $(cat journal.log)"
[ "$(sha256sum run/measurements.sqlite)" = "$before" ] || fail "the replay changed the store"
cat replay.log journal.log
q=$(sed -n 's/^ *process_noise: *\([0-9.e-]*\).*/\1/p' "$SRC/scenarios/vortex.yaml" | head -n 1)
[ -n "$q" ] || fail "no process noise in the vortex scenario"
"$TOOL" replay run --process-noise "$q" --out same 2> same.log || fail "the replay with the same noise exited $?"
"$TOOL" replay run --process-noise 1e-3 --out noisy 2> noisy.log || fail "the what-if exited $?"
"$PY" - <<'PYEOF' || fail "the what-ifs"
import json
s = json.load(open("run/summary.json"))
same, noisy = json.load(open("same/metrics.json")), json.load(open("noisy/metrics.json"))
assert same["map_checksum"] == s["map_checksums"]["fieldserver"], (same, s["map_checksums"])
assert abs(same["information_share"] - s["information"]["final_share"]) < 1e-12, (same, s["information"]["final_share"])
assert noisy["map_checksum"] != same["map_checksum"] and noisy["information_share"] < same["information_share"], noisy
# Against the truth rebuilt from the scenario: the what-if with the same
# noise has the mission's own final RMSE and consistency (the simulator's
# truth, sent in its snapshots, is the one rebuilt).
assert abs(same["rmse"] - s["rmse"]["final"]) < 1e-9, (same["rmse"], s["rmse"]["final"])
assert abs(same["consistency"] - s["consistency"]["final"]) < 1e-9, (same["consistency"], s["consistency"]["final"])
assert noisy["rmse"] > 0 and noisy["consistency"] > 0, noisy
print("what if: the scenario's noise gives the recorded map again (share %.4f); 1e-3 gives %.4f" %
      (same["information_share"], noisy["information_share"]))
PYEOF
[ -s noisy/map.nc ] || fail "the what-if wrote no map.nc"
# The vortex is placed on the Earth: map.nc, opened with xarray and CF
# decoding, has latitude and longitude as coordinates, a decoded time axis
# and the variable's standard name; the cell of a stored measurement lies
# where the closed form on the WGS84 ellipsoid puts it (small offsets from
# the origin).
"$PY" - <<'PYEOF' 2> xarray.log || { cat xarray.log; fail "map.nc through xarray"; }
import math, sqlite3
import numpy as np
import xarray as xr
ds = xr.open_dataset("run/map.nc", decode_cf=True)
assert "latitude" in ds.coords and "longitude" in ds.coords, list(ds.coords)
lat, lon, x, y = ds["latitude"], ds["longitude"], ds["x"].values, ds["y"].values
assert lat.dims == ("y", "x") and lat.attrs["units"] == "degrees_north" and lon.attrs["units"] == "degrees_east"
assert ds["estimate"].attrs["standard_name"] == "sea_water_temperature"
assert np.issubdtype(ds["time"].dtype, np.datetime64), ds["time"].dtype
a, f = 6378137.0, 1 / 298.257223563
e2 = f * (2 - f)
lat0, lon0 = 41.52, -70.67
phi = math.radians(lat0)
w = 1 - e2 * math.sin(phi) ** 2
m, n = a * (1 - e2) / w ** 1.5, a / math.sqrt(w)
rows = sqlite3.connect("run/measurements.sqlite").execute("SELECT px, py, lat, lon FROM measurement").fetchall()
assert rows and all(r[2] is not None and r[3] is not None for r in rows), "rows without latitude and longitude"
for px, py, plat, plon in rows:
    # The store's own latitude and longitude: the closed form's.
    assert abs(plat - (lat0 + math.degrees(px / m))) < 1e-7, (px, plat)
    assert abs(plon - (lon0 + math.degrees(py / (n * math.cos(phi))))) < 1e-7, (py, plon)
px, py, plat, plon = rows[0]
i = min(range(len(x)), key=lambda k: abs(x[k] - px))
j = min(range(len(y)), key=lambda k: abs(y[k] - py))
want = (lat0 + math.degrees(x[i] / m), lon0 + math.degrees(y[j] / (n * math.cos(phi))))
got = (float(lat.isel(y=j, x=i)), float(lon.isel(y=j, x=i)))
assert abs(got[0] - want[0]) < 1e-7 and abs(got[1] - want[1]) < 1e-7, (got, want)
# map.nc's cell and the store's position agree within half a cell.
hx, hy = 0.5 * abs(x[1] - x[0]), 0.5 * abs(y[1] - y[0])
assert abs(got[0] - plat) <= math.degrees(hx / m) + 1e-9 and abs(got[1] - plon) <= math.degrees(hy / (n * math.cos(phi))) + 1e-9, (
    got, plat, plon, hx, hy)
print("%d stored measurements carry the closed form's latitude and longitude; one at %.1f m north, %.1f m east "
      "(%.7f N, %.7f E) lies in the cell map.nc puts at %.7f N, %.7f E" % (len(rows), px, py, plat, plon, got[0], got[1]))
PYEOF
cp -r run altered
"$PY" -c "import sqlite3; db = sqlite3.connect('altered/measurements.sqlite'); db.execute('UPDATE measurement SET value = value + 1 WHERE origin = 1 AND seq = 5'); db.commit()"
"$TOOL" replay altered 2> altered.log
rc=$?
[ $rc -eq 1 ] || fail "an altered store replayed with status $rc, not 1: $(cat altered.log)"
grep -q "(1 rows failed their check, 0 refused)" altered.log && grep -q "differs from the recorded map of fieldserver" altered.log ||
  fail "the altered row was not reported: $(cat altered.log)"
"$TOOL" replay nowhere 2> nowhere.log
rc=$?
[ $rc -eq 2 ] || fail "a missing directory exited $rc, not 2"
grep -q "replay: nowhere: not a directory" nowhere.log || fail "the error does not name it: $(cat nowhere.log)"
echo "replay test passed"
