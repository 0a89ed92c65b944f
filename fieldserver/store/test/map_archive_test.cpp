// The NetCDF map archive, read back with the netCDF library itself: CF
// attributes, coordinates, records, replacing the last record, continuing
// after a restart, refusing a file that is not an archive.
#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "auvmap/common/demand.hpp"
#include "auvmap/fieldserver/map_archive.hpp"

namespace auvmap::fieldserver {
namespace {

std::string TempPath(const char* name) {
  const auto p = std::filesystem::temp_directory_path() /
                 (std::string("auvmap-") + name + "-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove(p);
  return p.string();
}

std::string Att(int nc, int var, const char* name) {
  std::size_t len = 0;
  if (nc_inq_attlen(nc, var, name, &len) != NC_NOERR) return "<none>";
  std::string s(len, '\0');
  nc_get_att_text(nc, var, name, s.data());
  return s;
}

const Grid3 kGrid({4, 3, 2}, Vector3(2.0, 1.0, 0.5), Vector3(10.0, 20.0, 1.0));

FieldMap Map(double estimate) {
  FieldMapConfig c;
  c.prior_mean = estimate;
  c.prior_variance = 1.0;
  FieldMap m(kGrid, c);
  m.SetCell(kGrid.Linear(CellIndex{1, 2, 1}), estimate + 1.0, 0.25);
  return m;
}

ArchiveInfo Info() {
  ArchiveInfo i;
  i.title = "test";
  i.variable = "sea water temperature";
  i.units = "degC";
  i.standard_name = StandardNameFor("degC");
  i.start_utc = "2026-01-02 03:04:05";
  i.with_truth = true;
  return i;
}

TEST(MapArchive, WritesCfVariablesCoordinatesAndRecords) {
  const std::string path = TempPath("archive.nc");
  std::vector<float> truth(kGrid.size(), 7.5f);
  {
    MapArchive a(path, kGrid, Info());
    a.Write(0.0, Map(10.0), &truth);
    a.Write(10.0, Map(11.0), &truth);
    a.Write(10.0, Map(12.0), &truth);  // the same time replaces the record
    EXPECT_EQ(a.records(), 2u);
  }
  int nc = -1;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  EXPECT_EQ(Att(nc, NC_GLOBAL, "Conventions"), "CF-1.8");
  int var = -1;
  ASSERT_EQ(nc_inq_varid(nc, "time", &var), NC_NOERR);
  EXPECT_EQ(Att(nc, var, "units"), "seconds since 2026-01-02 03:04:05");
  double t[2];
  nc_get_var_double(nc, var, t);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_EQ(t[1], 10.0);
  ASSERT_EQ(nc_inq_varid(nc, "z", &var), NC_NOERR);
  EXPECT_EQ(Att(nc, var, "positive"), "down");
  EXPECT_EQ(Att(nc, var, "standard_name"), "depth");
  double z[2];
  nc_get_var_double(nc, var, z);
  EXPECT_DOUBLE_EQ(z[0], 1.25);  // cell centres
  EXPECT_DOUBLE_EQ(z[1], 1.75);
  ASSERT_EQ(nc_inq_varid(nc, "x", &var), NC_NOERR);
  double x[4];
  nc_get_var_double(nc, var, x);
  EXPECT_DOUBLE_EQ(x[3], 17.0);
  ASSERT_EQ(nc_inq_varid(nc, "estimate", &var), NC_NOERR);
  EXPECT_EQ(Att(nc, var, "units"), "degC");
  EXPECT_EQ(Att(nc, var, "standard_name"), "sea_water_temperature");
  int ndims = 0, dims[4];
  nc_inq_var(nc, var, nullptr, nullptr, &ndims, dims, nullptr);
  ASSERT_EQ(ndims, 4);
  char name[NC_MAX_NAME + 1];
  const char* expected[4] = {"time", "z", "y", "x"};
  for (int d = 0; d < 4; ++d) {
    nc_inq_dimname(nc, dims[d], name);
    EXPECT_STREQ(name, expected[d]);
  }
  // (time 1, z 1, y 2, x 1): the cell set above, in the replaced record.
  const std::size_t at[4] = {1, 1, 2, 1};
  float v = 0;
  nc_get_var1_float(nc, var, at, &v);
  EXPECT_FLOAT_EQ(v, 13.0f);
  ASSERT_EQ(nc_inq_varid(nc, "variance", &var), NC_NOERR);
  EXPECT_EQ(Att(nc, var, "units"), "(degC)2");
  nc_get_var1_float(nc, var, at, &v);
  EXPECT_FLOAT_EQ(v, 0.25f);
  ASSERT_EQ(nc_inq_varid(nc, "truth", &var), NC_NOERR);
  nc_get_var1_float(nc, var, at, &v);
  EXPECT_FLOAT_EQ(v, 7.5f);
  nc_close(nc);
}

// With a geodetic origin: latitude and longitude on (y, x), CF auxiliary
// coordinates of the fields, against the closed form on the ellipsoid for
// small offsets (lat = lat0 + north / M, lon = lon0 + east / (N cos lat0),
// M and N WGS84's meridional and prime-vertical radii at lat0).
TEST(MapArchive, APlacedMissionHasLatitudeAndLongitude) {
  const std::string path = TempPath("geo.nc");
  ArchiveInfo info;
  info.geodetic_origin = GeodeticOrigin{41.5, -70.7};
  {
    MapArchive a(path, kGrid, info);
    a.Write(0.0, Map(10.0), nullptr);
  }
  int nc = -1, lat = -1, lon = -1, est = -1;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(nc, "latitude", &lat), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(nc, "longitude", &lon), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(nc, "estimate", &est), NC_NOERR);
  EXPECT_EQ(Att(nc, lat, "standard_name"), "latitude");
  EXPECT_EQ(Att(nc, lat, "units"), "degrees_north");
  EXPECT_EQ(Att(nc, lon, "units"), "degrees_east");
  EXPECT_EQ(Att(nc, est, "coordinates"), "latitude longitude");
  int ndims = 0, dims[2];
  nc_inq_varndims(nc, lat, &ndims);
  ASSERT_EQ(ndims, 2);
  nc_inq_vardimid(nc, lat, dims);
  char d0[NC_MAX_NAME + 1], d1[NC_MAX_NAME + 1];
  nc_inq_dimname(nc, dims[0], d0);
  nc_inq_dimname(nc, dims[1], d1);
  EXPECT_EQ(std::string(d0) + "," + d1, "y,x");
  std::vector<double> la(static_cast<std::size_t>(kGrid.nx() * kGrid.ny())), lo(la.size());
  nc_get_var_double(nc, lat, la.data());
  nc_get_var_double(nc, lon, lo.data());
  nc_close(nc);
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double phi = 41.5 * M_PI / 180.0, w = 1.0 - e2 * std::sin(phi) * std::sin(phi);
  const double m = a * (1.0 - e2) / std::pow(w, 1.5), n = a / std::sqrt(w);
  for (int j = 0; j < kGrid.ny(); ++j)
    for (int i = 0; i < kGrid.nx(); ++i) {
      const Vector3 c = kGrid.CellCenter(CellIndex{i, j, 0});
      const std::size_t at = static_cast<std::size_t>(j * kGrid.nx() + i);
      EXPECT_NEAR(la[at], 41.5 + c.x() / m * 180.0 / M_PI, 1e-8) << i << "," << j;
      EXPECT_NEAR(lo[at], -70.7 + c.y() / (n * std::cos(phi)) * 180.0 / M_PI, 1e-8) << i << "," << j;
    }
  std::filesystem::remove(path);
}

TEST(MapArchive, ReopeningContinuesAfterTheLastRecord) {
  const std::string path = TempPath("archive-reopen.nc");
  {
    MapArchive a(path, kGrid, Info());
    a.Write(0.0, Map(10.0), nullptr);
    a.Write(10.0, Map(10.0), nullptr);
  }
  MapArchive a(path, kGrid, Info());
  EXPECT_EQ(a.records(), 2u);
  a.Write(20.0, Map(10.0), nullptr);
  EXPECT_EQ(a.records(), 3u);
}

TEST(MapArchive, AFileOfAnotherGridOrKindIsRefusedAndKept) {
  const std::string path = TempPath("archive-other.nc");
  { MapArchive a(path, kGrid, Info()); }
  const Grid3 other({5, 3, 2}, Vector3(1, 1, 1), Vector3::Zero());
  EXPECT_THROW(MapArchive(path, other, Info()), InputError);
  const std::string text = TempPath("archive-text.nc");
  std::ofstream(text) << "not netcdf\n";
  EXPECT_THROW(MapArchive(text, kGrid, Info()), InputError);
  std::ifstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "not netcdf");  // never overwritten
}

}  // namespace
}  // namespace auvmap::fieldserver
