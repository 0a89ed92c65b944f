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
  EXPECT_THAT(message(Make("missing", Cdl("u:long_name = \"east\" ;", "0,0,0,0,0,0,0,0,0,0,0,0"))),
              HasSubstr("no variable with standard_name 'eastward_sea_water_velocity'"));
  EXPECT_THAT(message(Make("nan", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;", "0,0,0,0,NaN,0,0,0,0,0,0,0"))),
              HasSubstr("variable 'u' has a non-finite value at [0, 1, 1]"));
  EXPECT_THAT(message(Make("uneven", Cdl("u:standard_name = \"eastward_sea_water_velocity\" ;", "0,0,0,0,0,0,0,0,0,0,0,0", "",
                                         "depth:positive = \"down\" ;", "0, 10, 25"))),
              HasSubstr("coordinate 'x' must be evenly spaced"));
  const std::string wrong_dims =
      "netcdf flow {\n dimensions: x = 3 ; y = 2 ;\n variables:\n double x(x) ; double y(y) ;\n"
      "  double u(y, x) ; u:standard_name = \"eastward_sea_water_velocity\" ;\n"
      "  double v(y, x) ; v:standard_name = \"northward_sea_water_velocity\" ;\n"
      " data:\n x = 0, 1, 2 ; y = 0, 1 ; u = 0,0,0,0,0,0 ; v = 0,0,0,0,0,0 ;\n}\n";
  EXPECT_THAT(message(Make("dims", wrong_dims)), HasSubstr("has 2 dimensions: must be (z, y, x) or (time, z, y, x)"));
  EXPECT_THAT(message(::testing::TempDir() + "/does-not-exist.nc"), HasSubstr("cannot open"));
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

}  // namespace
}  // namespace auvmap
