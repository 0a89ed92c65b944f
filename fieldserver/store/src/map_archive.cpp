#include "auvmap/fieldserver/map_archive.hpp"

#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <utility>
#include <stdexcept>

#include "auvmap/common/demand.hpp"

namespace auvmap::fieldserver {
namespace {

void PutText(int nc, int var, const char* name, const std::string& value) {
  nc_put_att_text(nc, var, name, value.size(), value.c_str());
}

}  // namespace

std::string StandardNameFor(const std::string& units) {
  if (units == "degC" || units == "K" || units == "degree_Celsius") return "sea_water_temperature";
  if (units == "PSU" || units == "psu" || units == "1e-3") return "sea_water_salinity";
  return {};
}

MapArchive::MapArchive(const std::string& path, const Grid3& grid, const ArchiveInfo& info)
    : path_(path), grid_(grid), buffer_(grid.size()) {
  int id = -1;
  const int rc = nc_open(path.c_str(), NC_WRITE, &id);
  if (rc == NC_NOERR) {
    nc_ = id;
    Reopen(info);
  } else if (std::filesystem::exists(path)) {
    throw InputError("map archive '" + path + "': exists and cannot be opened as NetCDF: " + nc_strerror(rc) +
                     " (move it away to start a new one)");
  } else {
    Create(info);
  }
}

MapArchive::~MapArchive() {
  if (nc_ >= 0) nc_close(nc_);
}

void MapArchive::Create(const ArchiveInfo& info) {
  auto check = [&](int rc, const std::string& what) {
    if (rc != NC_NOERR) {
      if (nc_ >= 0) nc_close(nc_);
      nc_ = -1;
      throw InputError("map archive '" + path_ + "': " + what + ": " + nc_strerror(rc));
    }
  };
  check(nc_create(path_.c_str(), NC_NETCDF4 | NC_NOCLOBBER, &nc_), "cannot be created");
  int dt, dz, dy, dx;
  check(nc_def_dim(nc_, "time", NC_UNLIMITED, &dt), "time dimension");
  check(nc_def_dim(nc_, "z", static_cast<std::size_t>(grid_.nz()), &dz), "z dimension");
  check(nc_def_dim(nc_, "y", static_cast<std::size_t>(grid_.ny()), &dy), "y dimension");
  check(nc_def_dim(nc_, "x", static_cast<std::size_t>(grid_.nx()), &dx), "x dimension");
  // One coordinate variable per axis: its attributes (name, value pairs).
  auto coordinate = [&](const char* name, int dim, std::initializer_list<std::pair<const char*, std::string>> atts) {
    int var = -1;
    check(nc_def_var(nc_, name, NC_DOUBLE, 1, &dim, &var), std::string(name) + " variable");
    for (const auto& [att, value] : atts) PutText(nc_, var, att, value);
    return var;
  };
  time_var_ = coordinate("time", dt, {{"standard_name", "time"}, {"long_name", "time since the mission start"},
                                      {"units", "seconds since " + info.start_utc}, {"axis", "T"}});
  const int vx = coordinate("x", dx, {{"standard_name", "projection_y_coordinate"},
                                      {"long_name", "north of the mission origin (cell centre)"}, {"units", "m"},
                                      {"axis", "Y"}});
  const int vy = coordinate("y", dy, {{"standard_name", "projection_x_coordinate"},
                                      {"long_name", "east of the mission origin (cell centre)"}, {"units", "m"},
                                      {"axis", "X"}});
  const int vz = coordinate("z", dz, {{"standard_name", "depth"}, {"long_name", "depth below the surface (cell centre)"},
                                      {"units", "m"}, {"positive", "down"}, {"axis", "Z"}});
  const int dims[4] = {dt, dz, dy, dx};
  const std::size_t chunk[4] = {1, static_cast<std::size_t>(grid_.nz()), static_cast<std::size_t>(grid_.ny()),
                                static_cast<std::size_t>(grid_.nx())};
  // Latitude and longitude of the cell centres, on (y, x), when the
  // mission is placed on the Earth.
  int vlat = -1, vlon = -1;
  if (info.geodetic_origin) {
    const int horizontal[2] = {dy, dx};
    check(nc_def_var(nc_, "latitude", NC_DOUBLE, 2, horizontal, &vlat), "latitude variable");
    check(nc_def_var(nc_, "longitude", NC_DOUBLE, 2, horizontal, &vlon), "longitude variable");
    PutText(nc_, vlat, "standard_name", "latitude");
    PutText(nc_, vlat, "long_name", "latitude of the cell centre (WGS84)");
    PutText(nc_, vlat, "units", "degrees_north");
    PutText(nc_, vlon, "standard_name", "longitude");
    PutText(nc_, vlon, "long_name", "longitude of the cell centre (WGS84)");
    PutText(nc_, vlon, "units", "degrees_east");
  }
  auto def = [&](const char* name, const std::string& long_name, const std::string& units,
                 const std::string& standard_name, int* var) {
    check(nc_def_var(nc_, name, NC_FLOAT, 4, dims, var), std::string(name) + " variable");
    check(nc_def_var_chunking(nc_, *var, NC_CHUNKED, chunk), std::string(name) + " chunking");
    check(nc_def_var_deflate(nc_, *var, 1, 1, 1), std::string(name) + " compression");
    PutText(nc_, *var, "long_name", long_name);
    PutText(nc_, *var, "units", units);
    if (!standard_name.empty()) PutText(nc_, *var, "standard_name", standard_name);
    // Land (where the ocean-model file has no water) is no cell of the map.
    const float fill = NC_FILL_FLOAT;
    check(nc_put_att_float(nc_, *var, "_FillValue", NC_FLOAT, 1, &fill), "a fill value");
    if (info.geodetic_origin) PutText(nc_, *var, "coordinates", "latitude longitude");
  };
  def("estimate", "estimate of " + info.variable, info.units, info.standard_name, &estimate_var_);
  const std::string squared = info.units == "1" ? "1" : "(" + info.units + ")2";
  def("variance", "variance of the estimate of " + info.variable, squared, "", &variance_var_);
  def("u_north", "velocity towards north", "m s-1", "northward_sea_water_velocity", &velocity_vars_[0]);
  def("v_east", "velocity towards east", "m s-1", "eastward_sea_water_velocity", &velocity_vars_[1]);
  def("w_up", "velocity upwards", "m s-1", "upward_sea_water_velocity", &velocity_vars_[2]);
  if (info.with_truth) def("truth", "true " + info.variable + " (simulation)", info.units, info.standard_name, &truth_var_);
  PutText(nc_, NC_GLOBAL, "Conventions", "CF-1.8");
  PutText(nc_, NC_GLOBAL, "title", "auvmap map of " + info.title);
  PutText(nc_, NC_GLOBAL, "source", "auvmap-fieldserver: the fleet's global grid Kalman filter");
  PutText(nc_, NC_GLOBAL, "comment",
          std::string("local NED frame: x north, y east, z down from the mission origin; cell-centre coordinates") +
              (info.geodetic_origin ? "; latitude and longitude on the WGS84 ellipsoid (local tangent plane)" : ""));
  check(nc_enddef(nc_), "leaving define mode");
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> c;
    for (int n = 0; n < grid_.cells()[static_cast<std::size_t>(axis)]; ++n) {
      CellIndex at{0, 0, 0};
      (axis == 0 ? at.i : axis == 1 ? at.j : at.k) = n;
      c.push_back(grid_.CellCenter(at)[axis]);
    }
    check(nc_put_var_double(nc_, axis == 0 ? vx : axis == 1 ? vy : vz, c.data()), "writing a coordinate");
  }
  if (info.geodetic_origin) {
    const LocalFrame frame(*info.geodetic_origin);
    std::vector<double> lat, lon;  // (y, x): x varies fastest
    for (int j = 0; j < grid_.ny(); ++j)
      for (int i = 0; i < grid_.nx(); ++i) {
        const auto [la, lo] = frame.ToGeodetic(grid_.CellCenter(CellIndex{i, j, 0}));
        lat.push_back(la);
        lon.push_back(lo);
      }
    check(nc_put_var_double(nc_, vlat, lat.data()), "writing the latitudes");
    check(nc_put_var_double(nc_, vlon, lon.data()), "writing the longitudes");
  }
  check(nc_sync(nc_), "sync");
}

void MapArchive::Reopen(const ArchiveInfo& info) {
  auto fail = [&](const std::string& why) {
    nc_close(nc_);
    nc_ = -1;
    throw InputError("map archive '" + path_ + "': " + why + " (move it away to start a new one)");
  };
  int dt = -1;
  if (nc_inq_dimid(nc_, "time", &dt) != NC_NOERR || nc_inq_varid(nc_, "time", &time_var_) != NC_NOERR ||
      nc_inq_varid(nc_, "estimate", &estimate_var_) != NC_NOERR ||
      nc_inq_varid(nc_, "variance", &variance_var_) != NC_NOERR)
    fail("not an auvmap map archive");
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    int d = -1;
    std::size_t len = 0;
    if (nc_inq_dimid(nc_, names[a], &d) != NC_NOERR || nc_inq_dimlen(nc_, d, &len) != NC_NOERR ||
        len != static_cast<std::size_t>(grid_.cells()[static_cast<std::size_t>(a)]))
      fail(std::string("dimension ") + names[a] + " does not match the scenario's grid");
  }
  if (info.with_truth && nc_inq_varid(nc_, "truth", &truth_var_) != NC_NOERR) truth_var_ = -1;
  const char* vnames[3] = {"u_north", "v_east", "w_up"};
  for (int a = 0; a < 3; ++a)
    if (nc_inq_varid(nc_, vnames[a], &velocity_vars_[static_cast<std::size_t>(a)]) != NC_NOERR)
      velocity_vars_[static_cast<std::size_t>(a)] = -1;
  nc_inq_dimlen(nc_, dt, &records_);
  if (records_ > 0) {
    const std::size_t at = records_ - 1;
    nc_get_var1_double(nc_, time_var_, &at, &last_t_);
  }
}

void MapArchive::Write(double t_s, const FieldMap& map, const std::vector<float>* truth,
                       const std::array<std::vector<float>, 3>* velocity) {
  std::size_t record = records_;
  if (records_ > 0 && std::abs(t_s - last_t_) < 1e-9) record = records_ - 1;
  const std::size_t start[4] = {record, 0, 0, 0};
  const std::size_t count[4] = {1, static_cast<std::size_t>(grid_.nz()), static_cast<std::size_t>(grid_.ny()),
                                static_cast<std::size_t>(grid_.nx())};
  auto check = [&](int rc, const char* what) {
    if (rc != NC_NOERR) throw std::runtime_error("map archive '" + path_ + "': writing " + what + ": " + nc_strerror(rc));
  };
  check(nc_put_var1_double(nc_, time_var_, start, &t_s), "time");
  const std::size_t n = grid_.size();
  for (std::size_t i = 0; i < n; ++i) buffer_[i] = map.IsLand(i) ? NC_FILL_FLOAT : static_cast<float>(map.Estimate(i));
  check(nc_put_vara_float(nc_, estimate_var_, start, count, buffer_.data()), "estimate");
  for (std::size_t i = 0; i < n; ++i) buffer_[i] = map.IsLand(i) ? NC_FILL_FLOAT : static_cast<float>(map.Variance(i));
  check(nc_put_vara_float(nc_, variance_var_, start, count, buffer_.data()), "variance");
  if (truth_var_ >= 0 && truth && truth->size() == n)
    check(nc_put_vara_float(nc_, truth_var_, start, count, truth->data()), "truth");
  if (velocity)
    for (std::size_t a = 0; a < 3; ++a) {
      if (velocity_vars_[a] < 0 || (*velocity)[a].size() != n) continue;
      if (a < 2) {
        check(nc_put_vara_float(nc_, velocity_vars_[a], start, count, (*velocity)[a].data()), "velocity");
      } else {  // stored upwards, held downwards
        for (std::size_t i = 0; i < n; ++i) buffer_[i] = -(*velocity)[a][i];
        check(nc_put_vara_float(nc_, velocity_vars_[a], start, count, buffer_.data()), "velocity");
      }
    }
  check(nc_sync(nc_), "sync");
  if (record == records_) ++records_;
  last_t_ = t_s;
}

}  // namespace auvmap::fieldserver
