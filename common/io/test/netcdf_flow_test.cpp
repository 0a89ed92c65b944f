// A flow read from a NetCDF file: coordinates and interpolation in NED,
// and every bad file refused with a clear message.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/local_frame.hpp"
#include "auvmap/common/netcdf_flow.hpp"

namespace auvmap {
namespace {

using ::testing::HasSubstr;

// NetCDF: each test writes its own small file from CDL text with ncgen.
class NetcdfFlowTest : public ::testing::Test {
 protected:
  std::string Make(const std::string& name, const std::string& cdl) {
    const std::string dir = ::testing::TempDir();
    const std::string cdl_path = dir + "/" + name + ".cdl", nc_path = dir + "/" + name + ".nc";
    std::ofstream(cdl_path) << cdl;
    const std::string cmd = "ncgen -o '" + nc_path + "' '" + cdl_path + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return nc_path;
  }
  static std::string Cdl(const std::string& u_attrs, const std::string& u_data, const std::string& extra_var = "",
                         const std::string& depth_attrs = "depth:positive = \"down\" ;",
                         const std::string& x_data = "0, 10, 20") {
    return "netcdf flow {\n dimensions: x = 3 ; y = 2 ; depth = 2 ;\n variables:\n"
           "  double x(x) ; x:units = \"m\" ;\n  double y(y) ; y:units = \"m\" ;\n  double depth(depth) ; " +
           depth_attrs +
           "\n  double u(depth, y, x) ; " + u_attrs +
           "\n  double v(depth, y, x) ; v:standard_name = \"northward_sea_water_velocity\" ;\n" + extra_var +
           " data:\n  x = " + x_data + " ;\n  y = 0, 5 ;\n  depth = 0, 4 ;\n  u = " + u_data +
           " ;\n  v = 0, 0, 0, 1, 1, 1, 0, 0, 0, 1, 1, 1 ;\n}\n";
  }
};

TEST_F(NetcdfFlowTest, LoadsAndInterpolatesInNed) {
  const std::string path = Make(
      "good", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;", "0, 0.1, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2",
                  "  double w(depth, y, x) ; w:standard_name = \"upward_sea_water_velocity\" ;\n") +
                  "");
  // The CDL above has no data for w: ncgen fills it, which must be refused.
  EXPECT_THROW(LoadNetcdfFlow(path), InputError);
  const std::string ok = Make("ok", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;",
                                        "0, 0.1, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2"));
  const auto flow = LoadNetcdfFlow(ok);
  // p_W = (north = y, east = x, down = depth).
  const Vector3 u = flow->Velocity(Vector3(2.5, 5.0, 2.0), 0.0);
  EXPECT_NEAR(u[1], 0.05, 1e-12);  // eastward, halfway between x = 0 and 10
  EXPECT_NEAR(u[0], 0.5, 1e-12);   // northward, halfway between y = 0 and 5
  EXPECT_NEAR(u[2], 0.0, 1e-12);   // no upward variable: zero
  EXPECT_TRUE(flow->IsTimeInvariant());
  // Held at the edge outside the grid.
  EXPECT_NEAR(flow->Velocity(Vector3(100, 100, 100), 0.0)[1], 0.2, 1e-12);
}

TEST_F(NetcdfFlowTest, BadFilesGetClearErrors) {
  auto message = [](const std::string& path) {
    try {
      LoadNetcdfFlow(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unnamed =
      "netcdf flow {\n dimensions: x = 2 ; y = 2 ; depth = 1 ;\n variables:\n double x(x) ; double y(y) ;\n"
      "  double depth(depth) ; depth:positive = \"down\" ;\n  double east(depth, y, x) ; double north(depth, y, x) ;\n"
      " data:\n x = 0, 1 ; y = 0, 1 ; depth = 0 ; east = 0,0,0,0 ; north = 0,0,0,0 ;\n}\n";
  EXPECT_THAT(message(Make("missing", unnamed)),
              HasSubstr("no variable with standard_name 'eastward_sea_water_velocity' and 'northward_sea_water_velocity', "
                        "nor a pair named uo/vo"));
  EXPECT_THAT(message(Make("backwards", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;", "0,0,0,0,0,0,0,0,0,0,0,0", "",
                                           "depth:positive = \"down\" ;", "0, 10, 5"))),
              HasSubstr("coordinate 'x' must be strictly increasing (index 2)"));
  const std::string wrong_dims =
      "netcdf flow {\n dimensions: x = 3 ; y = 2 ;\n variables:\n double x(x) ; double y(y) ;\n"
      "  double u(y, x) ; u:standard_name = \"eastward_sea_water_velocity\" ;\n"
      "  double v(y, x) ; v:standard_name = \"northward_sea_water_velocity\" ;\n"
      " data:\n x = 0, 1, 2 ; y = 0, 1 ; u = 0,0,0,0,0,0 ; v = 0,0,0,0,0,0 ;\n}\n";
  EXPECT_THAT(message(Make("dims", wrong_dims)), HasSubstr("has 2 dimensions: must be (time, depth, y, x), (depth, y, x) or (time, y, x)"));
  EXPECT_THAT(message(::testing::TempDir() + "/does-not-exist.nc"), HasSubstr("cannot open"));
}

// NaN marks land as a fill value does: no water and no current there.
TEST_F(NetcdfFlowTest, NanIsLand) {
  const auto flow = LoadNetcdfFlow(Make("nan", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;",
                                                   "0,0,0,0,NaN,0,0,0,0,0,0,0")));
  EXPECT_FALSE(flow->IsWater(Vector3(5, 10, 0)));  // [depth 0, y 1, x 1]
  EXPECT_EQ(flow->Velocity(Vector3(5, 10, 0), 0.0), Vector3::Zero());
  EXPECT_TRUE(flow->IsWater(Vector3(0, 0, 0)));
}

TEST_F(NetcdfFlowTest, HeightAxisIsTurnedIntoDepth) {
  const std::string path = Make("up", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;",
                                          "1, 1, 1, 1, 1, 1, 3, 3, 3, 3, 3, 3", "", "depth:positive = \"up\" ;"));
  // Heights 0 and 4 m become depths -4 and 0: the second level (u = 3) is the
  // shallower one, at depth -4.
  const auto flow = LoadNetcdfFlow(path);
  EXPECT_NEAR(flow->Velocity(Vector3(0, 0, -4.0), 0.0)[1], 3.0, 1e-12);
  EXPECT_NEAR(flow->Velocity(Vector3(0, 0, 0.0), 0.0)[1], 1.0, 1e-12);
}

TEST_F(NetcdfFlowTest, UnevenMetricAxesAreResampled) {
  const std::string path = Make("uneven", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;",
                                              "0, 0.1, 0.25, 0, 0.1, 0.25, 0, 0.1, 0.25, 0, 0.1, 0.25", "",
                                              "depth:positive = \"down\" ;", "0, 10, 25"));
  const auto flow = LoadNetcdfFlow(path);
  EXPECT_EQ(flow->x_east().step, 5.0);  // the finest spacing (y: 5 m)
  EXPECT_NEAR(flow->Velocity(Vector3(0, 5.0, 0), 0.0)[1], 0.05, 1e-12);
  EXPECT_NEAR(flow->Velocity(Vector3(0, 20.0, 0), 0.0)[1], 0.2, 1e-12);  // between 10 (0.1) and 25 (0.25)
}

// The products' layouts, each made with ncgen as the product writes it.
const GeodeticOrigin kOrigin{41.52, -70.67};

// Copernicus Marine (CMEMS): uo/vo as float on (time, depth, latitude,
// longitude), uneven depths, hours since 1950, _FillValue on land.
TEST_F(NetcdfFlowTest, CopernicusMarineLayout) {
  const std::string path = Make("cmems", R"(netcdf cmems {
dimensions: time = 2 ; depth = 3 ; latitude = 3 ; longitude = 4 ;
variables:
  float time(time) ; time:units = "hours since 1950-01-01 00:00:00" ; time:calendar = "gregorian" ; time:axis = "T" ;
  float depth(depth) ; depth:units = "m" ; depth:positive = "down" ; depth:standard_name = "depth" ;
  float latitude(latitude) ; latitude:units = "degrees_north" ; latitude:standard_name = "latitude" ;
  float longitude(longitude) ; longitude:units = "degrees_east" ; longitude:standard_name = "longitude" ;
  float uo(time, depth, latitude, longitude) ; uo:standard_name = "eastward_sea_water_velocity" ;
    uo:units = "m s-1" ; uo:_FillValue = 1.e+20f ;
  float vo(time, depth, latitude, longitude) ; vo:standard_name = "northward_sea_water_velocity" ;
    vo:units = "m s-1" ; vo:_FillValue = 1.e+20f ;
data:
  time = 674376, 674377 ;
  depth = 0.494, 1.541, 8 ;
  latitude = 41.52, 41.521, 41.522 ;
  longitude = -70.67, -70.6687, -70.6674, -70.6661 ;
  uo = 0.1, 0.1, 0.1, 1e20,  0.1, 0.1, 0.1, 1e20,  0.1, 0.1, 0.1, 1e20,
       0.2, 0.2, 0.2, 1e20,  0.2, 0.2, 0.2, 1e20,  0.2, 0.2, 0.2, 1e20,
       0.4, 0.4, 0.4, 1e20,  0.4, 0.4, 0.4, 1e20,  0.4, 0.4, 0.4, 1e20,
       0.3, 0.3, 0.3, 1e20,  0.3, 0.3, 0.3, 1e20,  0.3, 0.3, 0.3, 1e20,
       0.4, 0.4, 0.4, 1e20,  0.4, 0.4, 0.4, 1e20,  0.4, 0.4, 0.4, 1e20,
       0.6, 0.6, 0.6, 1e20,  0.6, 0.6, 0.6, 1e20,  0.6, 0.6, 0.6, 1e20 ;
  vo = 0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,
       0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,
       0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20,  0, 0, 0, 1e20 ;
}
)");
  NetcdfFlowOptions o;
  o.origin = kOrigin;
  EXPECT_THAT([&] { try { LoadNetcdfFlow(path); } catch (const InputError& e) { return std::string(e.what()); } return std::string(); }(),
              HasSubstr("coordinate 'longitude' is a longitude: the scenario must give geodetic_origin"));
  const auto flow = LoadNetcdfFlow(path, o);
  EXPECT_EQ(flow->depths_m().size(), 3u);
  EXPECT_EQ(flow->times_s(), (std::vector<double>{0.0, 3600.0}));
  // A node of the file, placed on the origin's tangent plane by
  // GeographicLib: its value, at the first time and halfway to the next.
  const LocalFrame frame(kOrigin);
  const Vector3 node = frame.ToNed(41.521, -70.6687, 1.541);
  // (The file's values are single precision.)
  EXPECT_NEAR(flow->Velocity(node, 0.0)[1], 0.2, 1e-6);
  EXPECT_NEAR(flow->Velocity(node, 1800.0)[1], 0.3, 1e-6);
  EXPECT_NEAR(flow->Velocity(frame.ToNed(41.521, -70.6687, 4.7705), 0.0)[1], 0.3, 1e-6);  // between uneven levels
  // The easternmost column is land: no water, no current.
  EXPECT_TRUE(flow->IsWater(node));
  const Vector3 coast = frame.ToNed(41.521, -70.6661, 1.541);
  EXPECT_FALSE(flow->IsWater(coast));
  EXPECT_EQ(flow->Velocity(coast, 0.0), Vector3::Zero());
  EXPECT_LT(flow->WaterShare(), 1.0);
  // Mission time 0 given in UTC on the file's axis: 1950-01-01 + 674376.5 h.
  o.start_utc = "2026-12-07T00:30:00Z";
  EXPECT_NEAR(LoadNetcdfFlow(path, o)->times_s()[0], -1800.0, 1e-6);
}

// HYCOM: water_u/water_v packed as short (scale_factor 0.001, _FillValue
// -30000), longitudes in [0, 360], no standard_name (found by name).
TEST_F(NetcdfFlowTest, HycomLayoutPackedAndEastOf180) {
  const std::string path = Make("hycom", R"(netcdf hycom {
dimensions: time = 1 ; depth = 2 ; lat = 2 ; lon = 3 ;
variables:
  double time(time) ; time:units = "hours since 2000-01-01 00:00:00" ;
  double depth(depth) ; depth:units = "m" ; depth:positive = "down" ;
  double lat(lat) ; lat:units = "degrees_north" ;
  double lon(lon) ; lon:units = "degrees_east" ;
  short water_u(time, depth, lat, lon) ; water_u:units = "m/s" ; water_u:scale_factor = 0.001 ;
    water_u:add_offset = 0. ; water_u:_FillValue = -30000s ;
  short water_v(time, depth, lat, lon) ; water_v:units = "m/s" ; water_v:scale_factor = 0.001 ;
    water_v:add_offset = 0. ; water_v:_FillValue = -30000s ;
data:
  time = 235000 ; depth = 0, 10 ; lat = 41.51, 41.53 ; lon = 289.32, 289.33, 289.34 ;
  water_u = 250, 250, 250, 250, 250, 250, 125, 125, 125, 125, 125, 125 ;
  water_v = -100, -100, -100, -100, -100, -30000, -50, -50, -50, -50, -50, -50 ;
}
)");
  NetcdfFlowOptions o;
  o.origin = kOrigin;
  const auto flow = LoadNetcdfFlow(path, o);
  const LocalFrame frame(kOrigin);
  const Vector3 p = frame.ToNed(41.51, -70.67, 0.0);  // 289.33 deg east
  EXPECT_NEAR(flow->Velocity(p, 0.0)[1], 0.25, 1e-9);
  EXPECT_NEAR(flow->Velocity(p, 0.0)[0], -0.1, 1e-9);
  EXPECT_NEAR(flow->Velocity(frame.ToNed(41.51, -70.67, 5.0), 0.0)[1], 0.1875, 1e-9);
  EXPECT_FALSE(flow->IsWater(frame.ToNed(41.53, -70.66, 0.0)));  // the filled node
}

// ROMS on depth levels: a curvilinear grid rotated 30 degrees, 2-D
// lon_rho/lat_rho named by the coordinates attribute, u_eastward and
// v_northward, z positive up (heights), seconds since a date.
TEST_F(NetcdfFlowTest, RomsCurvilinearLayout) {
  const LocalFrame frame(kOrigin);
  // Nodes 100 m apart along axes turned 30 deg from north and east.
  const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
  std::string lons, lats, us;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 5; ++i) {
      const double east = 100.0 * (i * c - j * s), north = 100.0 * (i * s + j * c);
      const auto [lat, lon] = frame.ToGeodetic(Vector3(north, east, 0.0));
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s%.10f", lons.empty() ? "" : ", ", lon);
      lons += buf;
      std::snprintf(buf, sizeof buf, "%s%.10f", lats.empty() ? "" : ", ", lat);
      lats += buf;
      std::snprintf(buf, sizeof buf, "%s%g", us.empty() ? "" : ", ", 0.01 * i);  // grows along xi
      us += buf;
    }
  std::string us2 = us + ", " + us;
  std::string zeros;
  for (int k = 0; k < 40; ++k) zeros += k ? ", 0" : "0";
  const std::string path = Make("roms", R"(netcdf roms {
dimensions: ocean_time = 1 ; z = 2 ; eta_rho = 4 ; xi_rho = 5 ;
variables:
  double ocean_time(ocean_time) ; ocean_time:units = "seconds since 2026-01-01 00:00:00" ;
  double z(z) ; z:units = "m" ; z:positive = "up" ;
  double lon_rho(eta_rho, xi_rho) ; lon_rho:standard_name = "longitude" ; lon_rho:units = "degree_east" ;
  double lat_rho(eta_rho, xi_rho) ; lat_rho:standard_name = "latitude" ; lat_rho:units = "degree_north" ;
  double u_eastward(ocean_time, z, eta_rho, xi_rho) ; u_eastward:coordinates = "lon_rho lat_rho" ;
  double v_northward(ocean_time, z, eta_rho, xi_rho) ; v_northward:coordinates = "lon_rho lat_rho" ;
data:
  ocean_time = 0 ; z = -20, 0 ;
  lon_rho = )" + lons + R"( ;
  lat_rho = )" + lats + R"( ;
  u_eastward = )" + us2 + R"( ;
  v_northward = )" + zeros + R"( ;
}
)");
  NetcdfFlowOptions o;
  o.origin = kOrigin;
  const auto flow = LoadNetcdfFlow(path, o);
  // Node (i = 2, j = 1): u_eastward = 0.02, at any depth; and halfway to
  // (i = 3, j = 1), 0.025.
  const auto at = [&](double i, double j) { return Vector3(100.0 * (i * s + j * c), 100.0 * (i * c - j * s), 5.0); };
  EXPECT_NEAR(flow->Velocity(at(2, 1), 0.0)[1], 0.02, 2e-4);
  EXPECT_NEAR(flow->Velocity(at(2.5, 1), 0.0)[1], 0.025, 2e-4);
  EXPECT_EQ(flow->depths_m(), (std::vector<double>{0.0, 20.0}));
}

// FVCOM: a triangular mesh (nv, 1-based), velocities at the elements'
// centroids on sigma layers of the bathymetry h, days since 1858-11-17
// (modified Julian days). Nodes 50 m apart on a 3 x 3 lattice, the
// north-east cell left out (outside the mesh: land); h = 20 m but 2 m at
// the south-west node; u = 0.1 m/s in the south row of cells and 0.3 in
// the north one at the upper layer (sigma -0.25), twice that at the lower
// (-0.75).
TEST_F(NetcdfFlowTest, FvcomMeshOnSigmaLayers) {
  const LocalFrame frame(kOrigin);
  std::string lons, lats, hs, nv[3], us, sig;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const auto [lat, lon] = frame.ToGeodetic(Vector3(50.0 * j, 50.0 * i, 0.0));
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%.10f", lons.empty() ? "" : ", ", lon);
      lons += buf;
      std::snprintf(buf, sizeof buf, "%s%.10f", lats.empty() ? "" : ", ", lat);
      lats += buf;
      hs += std::string(hs.empty() ? "" : ", ") + (i == 0 && j == 0 ? "2" : "20");
    }
  std::vector<double> row;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      if (i == 1 && j == 1) continue;
      const int a = i + 3 * j + 1, b = a + 1, c = a + 4, d = a + 3;  // 1-based
      const int tri[2][3] = {{a, b, c}, {a, c, d}};
      for (const auto& t : tri) {
        for (int k = 0; k < 3; ++k) nv[k] += (nv[k].empty() ? "" : ", ") + std::to_string(t[k]);
        row.push_back(j == 0 ? 0.1 : 0.3);
      }
    }
  for (int t = 0; t < 2; ++t)
    for (int layer = 0; layer < 2; ++layer)
      for (double r : row) us += std::string(us.empty() ? "" : ", ") + std::to_string(r * (layer + 1));
  for (int layer = 0; layer < 2; ++layer)
    for (int n = 0; n < 9; ++n) sig += std::string(sig.empty() ? "" : ", ") + (layer == 0 ? "-0.25" : "-0.75");
  std::string zeros;
  for (int k = 0; k < 24; ++k) zeros += k ? ", 0" : "0";
  const std::string path = Make("fvcom-mesh", R"(netcdf fvcom {
dimensions: time = 2 ; siglay = 2 ; node = 9 ; nele = 6 ; three = 3 ;
variables:
  float time(time) ; time:units = "days since 1858-11-17 00:00:00" ; time:format = "modified julian day, MJD" ;
  double lon(node) ; lon:units = "degrees_east" ; double lat(node) ; lat:units = "degrees_north" ;
  float h(node) ; h:units = "m" ; h:positive = "down" ;
  float siglay(siglay, node) ; siglay:standard_name = "ocean_sigma_coordinate" ; siglay:positive = "up" ;
  int nv(three, nele) ;
  float u(time, siglay, nele) ; u:standard_name = "eastward_sea_water_velocity" ; u:units = "meters s-1" ;
  float v(time, siglay, nele) ; v:standard_name = "northward_sea_water_velocity" ; v:units = "meters s-1" ;
data:
  time = 61381, 61381.5 ;
  lon = )" + lons + R"( ;
  lat = )" + lats + R"( ;
  h = )" + hs + R"( ;
  siglay = )" + sig + R"( ;
  nv = )" + nv[0] + ", " + nv[1] + ", " + nv[2] + R"( ;
  u = )" + us + R"( ;
  v = )" + zeros + R"( ;
}
)");
  NetcdfFlowOptions o;
  o.origin = kOrigin;
  const auto flow = LoadNetcdfFlow(path, o);
  EXPECT_EQ(flow->times_s(), (std::vector<double>{0.0, 43200.0}));
  EXPECT_EQ(flow->depths_m(), (std::vector<double>{5.0, 15.0}));  // the deepest element's layers
  const double step = flow->x_east().step;
  EXPECT_NEAR(step, std::sqrt(7500.0 / 6.0), 1e-6);  // the elements' typical size
  // Nodes of the resampled grid in cells whose elements lie on 20 m: the
  // south row's current, then the north's; between the layers, linear in
  // depth.
  EXPECT_NEAR(flow->Velocity(Vector3(step, 2 * step, 5.0), 0.0)[1], 0.1, 1e-6);
  EXPECT_NEAR(flow->Velocity(Vector3(step, 2 * step, 10.0), 0.0)[1], 0.15, 1e-6);
  EXPECT_NEAR(flow->Velocity(Vector3(2 * step, 0.0, 15.0), 0.0)[1], 0.6, 1e-6);
  EXPECT_NEAR(flow->Velocity(Vector3(2 * step, 0.0, 15.0), 43200.0)[1], 0.6, 1e-6);
  // Outside the mesh (its north-east cell) is land.
  EXPECT_FALSE(flow->IsWater(Vector3(2 * step, 2 * step, 5.0)));
  // At the shallow south-west corner the element's bottom is (2 + 20 + 20)
  // / 3 = 14 m: its layers at 3.5 and 10.5 m, and 15 m is below it.
  EXPECT_TRUE(flow->IsWater(Vector3(0.0, 0.0, 5.0)));
  EXPECT_NEAR(flow->Velocity(Vector3(0.0, 0.0, 5.0), 0.0)[1], 0.1 + 0.1 * (5.0 - 3.5) / 7.0, 1e-6);
  EXPECT_FALSE(flow->IsWater(Vector3(0.0, 0.0, 15.0)));
}

// ROMS's native output: u and v on the staggered grid along the grid's
// axes (turned 30 degrees: angle), on two s-levels (Vtransform 2, hc 5 m,
// h 20 m: levels at 12.6 and 2.6 m), mask_rho 0 at one rho-point.
TEST_F(NetcdfFlowTest, RomsNativeSLevelsOnAStaggeredGrid) {
  const LocalFrame frame(kOrigin);
  const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
  auto place = [&](double i, double j) { return Vector3(100.0 * (i * s + j * c), 100.0 * (i * c - j * s), 0.0); };
  std::string lons, lats, us, vs, hs, angles, masks;
  auto add = [](std::string& list, const std::string& v) { list += (list.empty() ? "" : ", ") + v; };
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i) {
      const auto [lat, lon] = frame.ToGeodetic(place(i, j));
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.10f", lon);
      add(lons, buf);
      std::snprintf(buf, sizeof buf, "%.10f", lat);
      add(lats, buf);
      add(hs, "20");
      add(angles, "0.5235987755982988");
      add(masks, i == 4 && j == 3 ? "0" : "1");
    }
  for (int k = 0; k < 2; ++k) {
    for (int n = 0; n < 5 * 5; ++n) add(us, k == 0 ? "0.2" : "0.4");  // (eta_u 5, xi_u 5)
    for (int n = 0; n < 4 * 6; ++n) add(vs, "0");                      // (eta_v 4, xi_v 6)
  }
  const std::string path = Make("roms-native", R"(netcdf roms {
dimensions: ocean_time = 1 ; s_rho = 2 ; eta_rho = 5 ; xi_rho = 6 ; eta_u = 5 ; xi_u = 5 ; eta_v = 4 ; xi_v = 6 ;
variables:
  double ocean_time(ocean_time) ; ocean_time:units = "seconds since 2026-12-01 00:00:00" ;
  double s_rho(s_rho) ; s_rho:standard_name = "ocean_s_coordinate_g2" ; s_rho:positive = "up" ;
  double Cs_r(s_rho) ; double hc ; int Vtransform ;
  double h(eta_rho, xi_rho) ; h:units = "meter" ;
  double angle(eta_rho, xi_rho) ; double mask_rho(eta_rho, xi_rho) ;
  double lon_rho(eta_rho, xi_rho) ; lon_rho:standard_name = "longitude" ; lon_rho:units = "degree_east" ;
  double lat_rho(eta_rho, xi_rho) ; lat_rho:standard_name = "latitude" ; lat_rho:units = "degree_north" ;
  float u(ocean_time, s_rho, eta_u, xi_u) ; u:units = "meter second-1" ;
  float v(ocean_time, s_rho, eta_v, xi_v) ; v:units = "meter second-1" ;
data:
  ocean_time = 0 ; s_rho = -0.75, -0.25 ; Cs_r = -0.6, -0.1 ; hc = 5 ; Vtransform = 2 ;
  h = )" + hs + R"( ;
  angle = )" + angles + R"( ;
  mask_rho = )" + masks + R"( ;
  lon_rho = )" + lons + R"( ;
  lat_rho = )" + lats + R"( ;
  u = )" + us + R"( ;
  v = )" + vs + R"( ;
}
)");
  NetcdfFlowOptions o;
  o.origin = kOrigin;
  const auto flow = LoadNetcdfFlow(path, o);
  ASSERT_EQ(flow->depths_m().size(), 2u);
  EXPECT_NEAR(flow->depths_m()[0], 2.6, 1e-9);
  EXPECT_NEAR(flow->depths_m()[1], 12.6, 1e-9);
  // Along xi (30 degrees north of east) at 0.4 m/s at the upper level, 0.2
  // at the lower, linear between.
  const Vector3 p = place(2, 2);
  const Vector3 top = flow->Velocity(Vector3(p.x(), p.y(), 2.6), 0.0), mid = flow->Velocity(Vector3(p.x(), p.y(), 7.6), 0.0);
  EXPECT_NEAR(top[1], 0.4 * c, 1e-6);
  EXPECT_NEAR(top[0], 0.4 * s, 1e-6);
  EXPECT_NEAR(mid[1], 0.3 * c, 1e-6);
  EXPECT_TRUE(flow->IsWater(Vector3(p.x(), p.y(), 5.0)));
  // The grid's edge rho-points are land, and so is the masked one.
  const Vector3 edge = place(0, 0), masked = place(4, 3);
  EXPECT_FALSE(flow->IsWater(Vector3(edge.x(), edge.y(), 5.0)));
  EXPECT_FALSE(flow->IsWater(Vector3(masked.x(), masked.y(), 5.0)));
}

TEST_F(NetcdfFlowTest, LayoutsThatCannotBeReadAreNamed) {
  auto message = [](const std::string& path) {
    NetcdfFlowOptions o;
    o.origin = kOrigin;
    try {
      LoadNetcdfFlow(path, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string sigma = R"(netcdf s {
dimensions: s_rho = 2 ; y = 2 ; x = 2 ;
variables:
  double s_rho(s_rho) ; s_rho:standard_name = "ocean_s_coordinate_g2" ; s_rho:positive = "up" ;
  double y(y) ; double x(x) ;
  double u(s_rho, y, x) ; double v(s_rho, y, x) ;
data: s_rho = -0.75, -0.25 ; y = 0, 1 ; x = 0, 1 ; u = 0, 0, 0, 0, 0, 0, 0, 0 ; v = 0, 0, 0, 0, 0, 0, 0, 0 ;
}
)";
  EXPECT_THAT(message(Make("sigma", sigma)), HasSubstr("terrain-following levels are read in ROMS's native layout only"));
  const std::string fvcom = R"(netcdf fvcom {
dimensions: time = 1 ; siglay = 2 ; nele = 3 ;
variables:
  float time(time) ; time:units = "days since 1858-11-17 00:00:00" ;
  float lonc(nele) ; lonc:units = "degrees_east" ; float latc(nele) ; latc:units = "degrees_north" ;
  float u(time, siglay, nele) ; u:units = "meters s-1" ; float v(time, siglay, nele) ;
data: time = 60000 ; lonc = 0, 1, 2 ; latc = 0, 1, 2 ; u = 0, 0, 0, 0, 0, 0 ; v = 0, 0, 0, 0, 0, 0 ;
}
)";
  EXPECT_THAT(message(Make("fvcom", fvcom)), HasSubstr("an unstructured mesh (FVCOM) must be regridded first"));
  const std::string calendar = R"(netcdf cal {
dimensions: time = 2 ; depth = 1 ; y = 2 ; x = 2 ;
variables:
  double time(time) ; time:units = "days since 2000-01-01" ; time:calendar = "360_day" ;
  double depth(depth) ; depth:positive = "down" ; double y(y) ; double x(x) ;
  double uo(time, depth, y, x) ; double vo(time, depth, y, x) ;
data: time = 0, 1 ; depth = 0 ; y = 0, 1 ; x = 0, 1 ; uo = 0, 0, 0, 0, 0, 0, 0, 0 ; vo = 0, 0, 0, 0, 0, 0, 0, 0 ;
}
)";
  EXPECT_THAT(message(Make("calendar", calendar)),
              HasSubstr("coordinate 'time' has calendar '360_day': must be standard, gregorian or proleptic_gregorian"));
  const std::string badunits = R"(netcdf bu {
dimensions: depth = 1 ; y = 2 ; x = 2 ;
variables:
  double depth(depth) ; depth:units = "dbar" ; double y(y) ; double x(x) ;
  double uo(depth, y, x) ; uo:units = "knots" ; double vo(depth, y, x) ;
data: depth = 0 ; y = 0, 1 ; x = 0, 1 ; uo = 0, 0, 0, 0 ; vo = 0, 0, 0, 0 ;
}
)";
  EXPECT_THAT(message(Make("badunits", badunits)), HasSubstr("coordinate 'depth' has units 'dbar': must be metres"));
  const std::string huge = R"(netcdf h {
dimensions: depth = 1 ; y = 2 ; x = 2 ;
variables:
  double depth(depth) ; depth:positive = "down" ; double y(y) ; double x(x) ;
  short uo(depth, y, x) ; uo:scale_factor = 1. ; short vo(depth, y, x) ;
data: depth = 0 ; y = 0, 1 ; x = 0, 1 ; uo = 0, 0, 0, 300 ; vo = 0, 0, 0, 0 ;
}
)";
  EXPECT_THAT(message(Make("huge", huge)), HasSubstr("variable 'uo' = 300 m/s: must be within +-20 m/s"));
}

TEST(UtcSeconds, AgreesWithTheEpochAndNamesTheField) {
  EXPECT_EQ(ParseUtcSeconds("1970-01-01", "f"), 0.0);
  EXPECT_EQ(ParseUtcSeconds("2000-01-01T00:00:00Z", "f"), 946684800.0);
  EXPECT_EQ(ParseUtcSeconds("1950-01-01 00:00:00", "f"), -631152000.0);
  EXPECT_EQ(ParseUtcSeconds("2024-02-29T12:30:15.5 UTC", "f"), 1709209815.5);
  try {
    ParseUtcSeconds("yesterday", "flow.start_utc");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("flow.start_utc = 'yesterday': must be a UTC date"));
  }
}

}  // namespace
}  // namespace auvmap
