"""Writes ocean-model current files shaped as the major products write them.

usage: ocean_files.py PRODUCT OUT --origin LAT,LON [--omega W] [--bias N,E] [--centre N,E] [--coast-east E]

PRODUCT is one of
  cmems  Copernicus Marine: float uo/vo (standard names), (time, depth,
         latitude, longitude), uneven depths positive down, hours since
         1950, _FillValue 1e20 on land;
  hycom  HYCOM: short water_u/water_v packed (scale_factor 0.001,
         _FillValue -30000, no standard names), longitudes in [0, 360],
         hours since 2000;
  roms   ROMS on depth levels: a curvilinear grid turned 30 degrees, 2-D
         lon_rho/lat_rho named by the coordinates attribute, u_eastward/
         v_northward, z positive up, seconds since 2026-12-01;
  roms-native  ROMS's own output: u and v along the grid's axes on its
         staggered (C) grid, turned 30 degrees (angle), on four s-levels of
         a 12 m bathymetry (Vtransform 2), mask_rho, ocean_time;
  fvcom  FVCOM: a triangular mesh (nodes 8 m apart, each square cut in
         two; nv 1-based), u/v at the elements' centroids on five sigma
         layers of a 12 m bathymetry, modified Julian days.
The current is a solid-body rotation at OMEGA rad/s (positive turning
north toward east) about CENTRE (metres north and east of the origin),
growing by a quarter over the file's four hours, plus BIAS (m/s north,
east): u_north = -w (east - e0) + bn, u_east = w (north - n0) + be; land
(fill values; CMEMS and HYCOM) east of COAST_EAST m (80 m by default, beyond
the vortex basin). Nodes
are placed on the WGS84 ellipsoid by its radii of curvature at the origin
(within 1e-9 of the local tangent plane over the few hundred metres the
files cover). The times run hourly from 2026-12-07 00:00 UTC.
"""
import argparse
import math

import netCDF4
import numpy as np

A, F = 6378137.0, 1 / 298.257223563
START_1950_H = 674376.0  # 2026-12-07 00:00 UTC in hours since 1950-01-01
START_2000_H = 236088.0  # the same in hours since 2000-01-01
TIMES_H = np.arange(4.0)


def geodetic(lat0, lon0, north, east):
    e2 = F * (2 - F)
    phi = math.radians(lat0)
    w = 1 - e2 * math.sin(phi) ** 2
    m, n = A * (1 - e2) / w ** 1.5, A / math.sqrt(w)
    return lat0 + np.degrees(north / m), lon0 + np.degrees(east / (n * math.cos(phi)))


def current(a, north, east, t_h):
    w = a.omega * (1 + 0.25 * t_h / 4.0)
    n0, e0 = a.centre
    return -w * (east - e0) + a.bias[0], w * (north - n0) + a.bias[1]


def regular(a, dlat, dlon, lats_m, lons_m):
    """Axes of a regular latitude-longitude grid over the area (metres)."""
    lat, _ = geodetic(a.origin[0], a.origin[1], lats_m, 0.0 * lats_m)
    _, lon = geodetic(a.origin[0], a.origin[1], 0.0 * lons_m, lons_m)
    return lat, lon


def cmems(a, nc):
    north = np.arange(-40.0, 90.0, 10.0)
    east = np.arange(-40.0, 100.0, 10.0)
    lat, lon = regular(a, 0, 0, north, east)
    depth = np.array([0.494, 1.541, 2.646, 3.819, 5.078, 6.441])
    nc.createDimension("time", None)
    nc.createDimension("depth", len(depth))
    nc.createDimension("latitude", len(lat))
    nc.createDimension("longitude", len(lon))
    t = nc.createVariable("time", "f4", ("time",))
    t.units, t.calendar, t.axis, t.standard_name = "hours since 1950-01-01 00:00:00", "gregorian", "T", "time"
    d = nc.createVariable("depth", "f4", ("depth",))
    d.units, d.positive, d.standard_name, d.axis = "m", "down", "depth", "Z"
    la = nc.createVariable("latitude", "f8", ("latitude",))
    la.units, la.standard_name, la.axis = "degrees_north", "latitude", "Y"
    lo = nc.createVariable("longitude", "f8", ("longitude",))
    lo.units, lo.standard_name, lo.axis = "degrees_east", "longitude", "X"
    dims = ("time", "depth", "latitude", "longitude")
    uo = nc.createVariable("uo", "f4", dims, fill_value=np.float32(1e20))
    vo = nc.createVariable("vo", "f4", dims, fill_value=np.float32(1e20))
    uo.standard_name, uo.units = "eastward_sea_water_velocity", "m s-1"
    vo.standard_name, vo.units = "northward_sea_water_velocity", "m s-1"
    t[:], d[:], la[:], lo[:] = START_1950_H + TIMES_H, depth, lat, lon
    nn, ee = np.meshgrid(north, east, indexing="ij")
    land = ee >= a.coast_east
    for k, th in enumerate(TIMES_H):
        un, ue = current(a, nn, ee, th)
        for z in range(len(depth)):
            uo[k, z] = np.ma.masked_where(land, ue)
            vo[k, z] = np.ma.masked_where(land, un)


def hycom(a, nc):
    north = np.arange(-50.0, 100.0, 12.5)
    east = np.arange(-50.0, 100.0, 12.5)
    lat, lon = regular(a, 0, 0, north, east)
    depth = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0])
    nc.createDimension("time", len(TIMES_H))
    nc.createDimension("depth", len(depth))
    nc.createDimension("lat", len(lat))
    nc.createDimension("lon", len(lon))
    t = nc.createVariable("time", "f8", ("time",))
    t.units, t.calendar = "hours since 2000-01-01 00:00:00", "gregorian"
    d = nc.createVariable("depth", "f8", ("depth",))
    d.units, d.positive = "m", "down"
    la = nc.createVariable("lat", "f8", ("lat",))
    la.units = "degrees_north"
    lo = nc.createVariable("lon", "f8", ("lon",))
    lo.units = "degrees_east"
    dims = ("time", "depth", "lat", "lon")
    u = nc.createVariable("water_u", "i2", dims, fill_value=np.int16(-30000))
    v = nc.createVariable("water_v", "i2", dims, fill_value=np.int16(-30000))
    for var in (u, v):
        var.units, var.scale_factor, var.add_offset = "m/s", 0.001, 0.0
    t[:], d[:], la[:], lo[:] = START_2000_H + TIMES_H, depth, lat, lon + 360.0
    nn, ee = np.meshgrid(north, east, indexing="ij")
    land = ee >= a.coast_east
    for k, th in enumerate(TIMES_H):
        un, ue = current(a, nn, ee, th)
        for z in range(len(depth)):
            u[k, z] = np.ma.masked_where(land, ue)
            v[k, z] = np.ma.masked_where(land, un)


def roms(a, nc):
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    xi, eta = np.arange(14.0), np.arange(14.0)
    jj, ii = np.meshgrid(eta, xi, indexing="ij")
    # Nodes 12 m apart on axes turned 30 degrees, the grid's corner at
    # (-40 N, -10 E).
    east = -10.0 + 12.0 * (ii * c - jj * s)
    north = -40.0 + 12.0 * (ii * s + jj * c)
    lat, lon = geodetic(a.origin[0], a.origin[1], north, east)
    z = np.array([-12.0, -6.0, -3.0, -1.0])
    nc.createDimension("ocean_time", len(TIMES_H))
    nc.createDimension("z", len(z))
    nc.createDimension("eta_rho", len(eta))
    nc.createDimension("xi_rho", len(xi))
    t = nc.createVariable("ocean_time", "f8", ("ocean_time",))
    t.units = "seconds since 2026-12-01 00:00:00"
    zz = nc.createVariable("z", "f8", ("z",))
    zz.units, zz.positive = "m", "up"
    lo = nc.createVariable("lon_rho", "f8", ("eta_rho", "xi_rho"))
    lo.standard_name, lo.units = "longitude", "degree_east"
    la = nc.createVariable("lat_rho", "f8", ("eta_rho", "xi_rho"))
    la.standard_name, la.units = "latitude", "degree_north"
    dims = ("ocean_time", "z", "eta_rho", "xi_rho")
    u = nc.createVariable("u_eastward", "f8", dims)
    v = nc.createVariable("v_northward", "f8", dims)
    u.coordinates = v.coordinates = "lon_rho lat_rho"
    u.units = v.units = "m s-1"
    t[:] = 6 * 86400.0 + 3600.0 * TIMES_H
    zz[:], lo[:], la[:] = z, lon, lat
    for k, th in enumerate(TIMES_H):
        un, ue = current(a, north, east, th)
        for level in range(len(z)):
            u[k, level] = ue
            v[k, level] = un


def roms_native(a, nc):
    ang = math.radians(30)
    c, s = math.cos(ang), math.sin(ang)
    nx, ny, step = 14, 14, 12.0

    def place(i, j):  # the grid's corner at (-60 N, -10 E)
        return -60.0 + step * (i * s + j * c), -10.0 + step * (i * c - j * s)

    ii, jj = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float))
    north, east = place(ii, jj)
    lat, lon = geodetic(a.origin[0], a.origin[1], north, east)
    s_rho = np.array([-0.875, -0.625, -0.375, -0.125])
    cs_r = np.array([-0.8, -0.5, -0.25, -0.05])
    for name, size in [("ocean_time", len(TIMES_H)), ("s_rho", 4), ("eta_rho", ny), ("xi_rho", nx), ("eta_u", ny),
                       ("xi_u", nx - 1), ("eta_v", ny - 1), ("xi_v", nx)]:
        nc.createDimension(name, size)
    t = nc.createVariable("ocean_time", "f8", ("ocean_time",))
    t.units = "seconds since 2026-12-01 00:00:00"
    sr = nc.createVariable("s_rho", "f8", ("s_rho",))
    sr.standard_name, sr.positive = "ocean_s_coordinate_g2", "up"
    cr = nc.createVariable("Cs_r", "f8", ("s_rho",))
    hc = nc.createVariable("hc", "f8", ())
    vt = nc.createVariable("Vtransform", "i4", ())
    h = nc.createVariable("h", "f8", ("eta_rho", "xi_rho"))
    h.units = "meter"
    an = nc.createVariable("angle", "f8", ("eta_rho", "xi_rho"))
    mk = nc.createVariable("mask_rho", "f8", ("eta_rho", "xi_rho"))
    lo = nc.createVariable("lon_rho", "f8", ("eta_rho", "xi_rho"))
    lo.standard_name, lo.units = "longitude", "degree_east"
    la = nc.createVariable("lat_rho", "f8", ("eta_rho", "xi_rho"))
    la.standard_name, la.units = "latitude", "degree_north"
    u = nc.createVariable("u", "f4", ("ocean_time", "s_rho", "eta_u", "xi_u"))
    v = nc.createVariable("v", "f4", ("ocean_time", "s_rho", "eta_v", "xi_v"))
    u.units = v.units = "meter second-1"
    t[:] = 6 * 86400.0 + 3600.0 * TIMES_H
    sr[:], cr[:], hc[...], vt[...] = s_rho, cs_r, 3.0, 2
    h[:], an[:], mk[:], lo[:], la[:] = 12.0, ang, 1.0, lon, lat
    iu, ju = np.meshgrid(np.arange(nx - 1) + 0.5, np.arange(ny, dtype=float))
    iv, jv = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny - 1) + 0.5)
    nu, eu = place(iu, ju)
    nv_, ev = place(iv, jv)
    for k, th in enumerate(TIMES_H):
        un, ue = current(a, nu, eu, th)
        vn, ve = current(a, nv_, ev, th)
        for level in range(4):
            u[k, level] = ue * c + un * s      # along xi
            v[k, level] = -ve * s + vn * c     # along eta


def fvcom(a, nc):
    n_e = np.arange(-40.0, 90.0, 8.0)
    nodes = [(north, east) for north in n_e for east in n_e]
    side = len(n_e)
    tri = []
    for j in range(side - 1):
        for i in range(side - 1):
            p = j * side + i
            tri += [(p, p + 1, p + side + 1), (p, p + side + 1, p + side)]
    north = np.array([p[0] for p in nodes])
    east = np.array([p[1] for p in nodes])
    lat, lon = geodetic(a.origin[0], a.origin[1], north, east)
    tri = np.array(tri)
    cn, ce = north[tri].mean(axis=1), east[tri].mean(axis=1)
    sig = -(np.arange(5) + 0.5) / 5.0
    nc.createDimension("time", len(TIMES_H))
    nc.createDimension("siglay", len(sig))
    nc.createDimension("node", len(nodes))
    nc.createDimension("nele", len(tri))
    nc.createDimension("three", 3)
    t = nc.createVariable("time", "f8", ("time",))
    t.units, t.format = "days since 1858-11-17 00:00:00", "modified julian day (MJD)"
    lo = nc.createVariable("lon", "f8", ("node",))
    lo.units = "degrees_east"
    la = nc.createVariable("lat", "f8", ("node",))
    la.units = "degrees_north"
    h = nc.createVariable("h", "f4", ("node",))
    h.units, h.positive = "m", "down"
    s = nc.createVariable("siglay", "f4", ("siglay", "node"))
    s.standard_name, s.positive = "ocean_sigma_coordinate", "up"
    nv = nc.createVariable("nv", "i4", ("three", "nele"))
    u = nc.createVariable("u", "f4", ("time", "siglay", "nele"))
    v = nc.createVariable("v", "f4", ("time", "siglay", "nele"))
    u.standard_name, u.units = "eastward_sea_water_velocity", "meters s-1"
    v.standard_name, v.units = "northward_sea_water_velocity", "meters s-1"
    t[:] = 61381.0 + TIMES_H / 24.0  # 2026-12-07 00:00 UTC on
    lo[:], la[:], h[:] = lon, lat, 12.0
    s[:] = np.repeat(sig[:, None], len(nodes), axis=1)
    nv[:] = tri.T + 1
    for k, th in enumerate(TIMES_H):
        un, ue = current(a, cn, ce, th)
        for layer in range(len(sig)):
            u[k, layer] = ue
            v[k, layer] = un


def pair(text):
    return [float(x) for x in text.split(",")]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("product", choices=["cmems", "hycom", "roms", "roms-native", "fvcom"])
    ap.add_argument("out")
    ap.add_argument("--origin", type=pair, required=True)
    ap.add_argument("--omega", type=float, default=0.01)
    ap.add_argument("--bias", type=pair, default=[0.0, 0.0])
    ap.add_argument("--centre", type=pair, default=[20.0, 20.0])
    ap.add_argument("--coast-east", type=float, default=80.0)
    a = ap.parse_args()
    with netCDF4.Dataset(a.out, "w", format="NETCDF4_CLASSIC" if a.product == "cmems" else "NETCDF3_CLASSIC") as nc:
        nc.Conventions = "CF-1.8"
        globals()[a.product.replace("-", "_")](a, nc)


if __name__ == "__main__":
    main()
