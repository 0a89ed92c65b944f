#include "auvmap/common/netcdf_flow.hpp"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

// The header of a classic NetCDF file (CDF-1, CDF-2 and CDF-5), walked
// before the library opens it: every count must fit in the bytes left, so
// a damaged or hostile header cannot make the library allocate gigabytes
// for elements the file cannot hold (it would, for a count of 2^30
// dimension ids). The empty string: plausible (or not classic: HDF5-based
// files are left to the library); else what is wrong.
std::string ClassicHeaderProblem(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";  // nc_open says why
  std::vector<unsigned char> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (b.size() < 4 || b[0] != 'C' || b[1] != 'D' || b[2] != 'F' || (b[3] != 1 && b[3] != 2 && b[3] != 5)) return "";
  const bool cdf5 = b[3] == 5;
  std::size_t pos = 4;
  bool bad = false;
  auto get = [&](int bytes) -> std::uint64_t {
    if (bad || pos + static_cast<std::size_t>(bytes) > b.size()) {
      bad = true;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | b[pos++];
    return v;
  };
  const int count_bytes = cdf5 ? 8 : 4;
  auto count = [&](std::uint64_t min_bytes_each) -> std::uint64_t {
    const std::uint64_t n = get(count_bytes);
    if (!bad && min_bytes_each > 0 && n > (b.size() - pos) / min_bytes_each) bad = true;
    return bad ? 0 : n;
  };
  auto skip = [&](std::uint64_t bytes) {
    const std::uint64_t padded = (bytes + 3) / 4 * 4;
    if (bad || padded > b.size() - pos) bad = true;
    else pos += static_cast<std::size_t>(padded);
  };
  auto name = [&] { skip(count(1)); };
  auto type_size = [](std::uint64_t t) -> std::uint64_t {
    switch (t) {
      case 1: case 2: case 7: return 1;
      case 3: case 8: return 2;
      case 4: case 5: case 9: return 4;
      case 6: case 10: case 11: return 8;
      default: return 0;
    }
  };
  auto attributes = [&] {
    const std::uint64_t tag = get(4);
    const std::uint64_t n = count(12);  // a name, a type and a count at least
    if (tag != 0 && tag != 0x0C) bad = true;
    for (std::uint64_t i = 0; i < n && !bad; ++i) {
      name();
      const std::uint64_t size = type_size(get(4));
      if (size == 0) bad = true;
      skip(count(size) * size);
    }
  };
  get(count_bytes);  // numrecs
  const std::uint64_t dim_tag = get(4);
  if (dim_tag != 0 && dim_tag != 0x0A) bad = true;
  const std::uint64_t dims = count(8);
  for (std::uint64_t i = 0; i < dims && !bad; ++i) {
    name();
    get(count_bytes);
  }
  attributes();
  const std::uint64_t var_tag = get(4);
  if (var_tag != 0 && var_tag != 0x0B) bad = true;
  const std::uint64_t vars = count(16);
  for (std::uint64_t i = 0; i < vars && !bad; ++i) {
    name();
    const std::uint64_t ndims = count(static_cast<std::uint64_t>(count_bytes));
    for (std::uint64_t d = 0; d < ndims && !bad; ++d)
      if (get(count_bytes) >= dims) bad = true;
    attributes();
    if (type_size(get(4)) == 0) bad = true;
    get(count_bytes);              // vsize
    get(b[3] == 1 ? 4 : 8);        // begin
  }
  return bad ? "its NetCDF header is damaged (a count or a name runs past the end of the file)" : "";
}

class NcFile {
 public:
  explicit NcFile(const std::string& path) : path_(path) {
    if (const std::string why = ClassicHeaderProblem(path); !why.empty())
      throw InputError("flow file '" + path + "': " + why);
    const int rc = nc_open(path.c_str(), NC_NOWRITE, &id_);
    if (rc != NC_NOERR) throw InputError("flow file '" + path + "': cannot open: " + nc_strerror(rc));
  }
  ~NcFile() { nc_close(id_); }
  NcFile(const NcFile&) = delete;
  NcFile& operator=(const NcFile&) = delete;
  int id() const { return id_; }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError("flow file '" + path_ + "': " + what); }
  void Check(int rc, const std::string& what) const {
    if (rc != NC_NOERR) Fail(what + ": " + nc_strerror(rc));
  }
  std::string TextAttribute(int var, const char* name) const {
    std::size_t len = 0;
    if (nc_inq_attlen(id_, var, name, &len) != NC_NOERR) return {};
    nc_type type;
    nc_inq_atttype(id_, var, name, &type);
    if (type != NC_CHAR) return {};
    std::string s(len, '\0');
    nc_get_att_text(id_, var, name, s.data());
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  std::string VarName(int var) const {
    char name[NC_MAX_NAME + 1] = {0};
    nc_inq_varname(id_, var, name);
    return name;
  }
  int FindByStandardName(const std::string& standard_name) const {
    int nvars = 0;
    nc_inq_nvars(id_, &nvars);
    for (int v = 0; v < nvars; ++v)
      if (TextAttribute(v, "standard_name") == standard_name) return v;
    return -1;
  }

 private:
  std::string path_;
  int id_ = -1;
};

// Limits on what a flow file may declare: points per axis, and values per
// velocity component over all axes (8 bytes each).
constexpr std::size_t kMaxAxis = 100000;
constexpr std::size_t kMaxValues = 16u * 1024u * 1024u;

// Reads the coordinate variable of a dimension; `var_out` receives its id.
GriddedFlow::Axis ReadAxis(const NcFile& f, int dim, const std::string& role, int* var_out = nullptr) {
  char name[NC_MAX_NAME + 1] = {0};
  std::size_t len = 0;
  f.Check(nc_inq_dim(f.id(), dim, name, &len), "dimension of " + role);
  // A flow grid's axis has at most kMaxAxis points; a damaged header can
  // declare billions, which the library would read as fill values for
  // minutes.
  if (len > kMaxAxis)
    f.Fail("dimension '" + std::string(name) + "' (" + role + ") = " + std::to_string(len) + ": must be at most " +
           std::to_string(kMaxAxis) + " points");
  int var = -1;
  if (nc_inq_varid(f.id(), name, &var) != NC_NOERR)
    f.Fail("dimension '" + std::string(name) + "' (" + role + "): no coordinate variable of that name");
  if (var_out) *var_out = var;
  // The coordinate variable must be 1-D over this very dimension: the read
  // below fills exactly len values (a variable of another shape under the
  // dimension's name would overrun them).
  int var_ndims = 0;
  int var_dims[NC_MAX_VAR_DIMS];
  f.Check(nc_inq_var(f.id(), var, nullptr, nullptr, &var_ndims, var_dims, nullptr), "coordinate of " + role);
  if (var_ndims != 1 || var_dims[0] != dim)
    f.Fail("coordinate variable '" + std::string(name) + "' (" + role + "): must be one-dimensional over dimension '" +
           std::string(name) + "'");
  std::vector<double> v(len);
  f.Check(nc_get_var_double(f.id(), var, v.data()), "reading coordinate '" + std::string(name) + "'");
  GriddedFlow::Axis a;
  a.count = static_cast<int>(len);
  a.first = len ? v[0] : 0.0;
  a.step = len > 1 ? (v[len - 1] - v[0]) / static_cast<double>(len - 1) : 1.0;
  if (len == 0) f.Fail("dimension '" + std::string(name) + "' (" + role + "): must not be empty");
  for (std::size_t i = 0; i < len; ++i) {
    if (!std::isfinite(v[i])) f.Fail("coordinate '" + std::string(name) + "'[" + std::to_string(i) + "] is not finite");
    if (i > 0 && !(v[i] > v[i - 1]))
      f.Fail("coordinate '" + std::string(name) + "' must be strictly increasing (index " + std::to_string(i) + ")");
    const double expect = a.first + a.step * static_cast<double>(i);
    if (std::abs(v[i] - expect) > 1e-6 * std::max(1.0, std::abs(a.step) * static_cast<double>(len)))
      f.Fail("coordinate '" + std::string(name) + "' must be evenly spaced (index " + std::to_string(i) + " is " +
             std::to_string(v[i]) + ", expected " + std::to_string(expect) + ")");
  }
  return a;
}

}  // namespace

GriddedFlow::GriddedFlow(Axis x_east, Axis y_north, Axis z_down, Axis time, std::vector<Vector3> u_W,
                         std::string source)
    : x_(x_east), y_(y_north), z_(z_down), t_(time), u_(std::move(u_W)), source_(std::move(source)) {
  AUVMAP_DEMAND(u_.size() == static_cast<std::size_t>(x_.count) * static_cast<std::size_t>(y_.count) *
                                 static_cast<std::size_t>(z_.count) * static_cast<std::size_t>(t_.count));
}

Vector3 GriddedFlow::Velocity(const Vector3& p_W, double t_s) const {
  auto locate = [](const Axis& a, double v, int& i0, double& f) {
    if (a.count == 1) {
      i0 = 0;
      f = 0.0;
      return;
    }
    const double s = std::clamp((v - a.first) / a.step, 0.0, static_cast<double>(a.count - 1));
    i0 = std::min(static_cast<int>(s), a.count - 2);
    f = s - i0;
  };
  int ix, iy, iz, it;
  double fx, fy, fz, ft;
  locate(x_, p_W[1], ix, fx);  // x is east
  locate(y_, p_W[0], iy, fy);  // y is north
  locate(z_, p_W[2], iz, fz);
  locate(t_, t_s, it, ft);
  const auto nx = static_cast<std::size_t>(x_.count), ny = static_cast<std::size_t>(y_.count),
             nz = static_cast<std::size_t>(z_.count);
  Vector3 out = Vector3::Zero();
  for (int dt = 0; dt <= (t_.count > 1 ? 1 : 0); ++dt)
    for (int dz = 0; dz <= (z_.count > 1 ? 1 : 0); ++dz)
      for (int dy = 0; dy <= (y_.count > 1 ? 1 : 0); ++dy)
        for (int dx = 0; dx <= (x_.count > 1 ? 1 : 0); ++dx) {
          const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz) * (dt ? ft : 1 - ft);
          const std::size_t idx = static_cast<std::size_t>(ix + dx) +
                                  nx * (static_cast<std::size_t>(iy + dy) +
                                        ny * (static_cast<std::size_t>(iz + dz) + nz * static_cast<std::size_t>(it + dt)));
          out += w * u_[idx];
        }
  return out;
}

std::string GriddedFlow::Describe() const {
  std::ostringstream os;
  os << "gridded flow from '" << source_ << "', " << x_.count << " x " << y_.count << " x " << z_.count << " nodes"
     << (t_.count > 1 ? ", " + std::to_string(t_.count) + " times" : std::string());
  return os.str();
}

std::unique_ptr<GriddedFlow> LoadNetcdfFlow(const std::string& path) {
  NcFile f(path);
  const char* names[3] = {"eastward_sea_water_velocity", "northward_sea_water_velocity", "upward_sea_water_velocity"};
  int vars[3];
  for (int c = 0; c < 3; ++c) {
    vars[c] = f.FindByStandardName(names[c]);
    if (vars[c] < 0 && c < 2) f.Fail(std::string("no variable with standard_name '") + names[c] + "'");
  }
  int ndims = 0;
  int dims[NC_MAX_VAR_DIMS];
  f.Check(nc_inq_var(f.id(), vars[0], nullptr, nullptr, &ndims, dims, nullptr), "eastward velocity");
  if (ndims != 3 && ndims != 4)
    f.Fail("variable '" + f.VarName(vars[0]) + "' has " + std::to_string(ndims) +
           " dimensions: must be (z, y, x) or (time, z, y, x)");
  for (int c = 1; c < 3; ++c) {
    if (vars[c] < 0) continue;
    int nd = 0;
    int d2[NC_MAX_VAR_DIMS];
    nc_inq_var(f.id(), vars[c], nullptr, nullptr, &nd, d2, nullptr);
    if (nd != ndims || !std::equal(dims, dims + ndims, d2))
      f.Fail("variable '" + f.VarName(vars[c]) + "' must have the same dimensions as '" + f.VarName(vars[0]) + "'");
  }
  const int o = ndims - 3;
  GriddedFlow::Axis t;
  if (ndims == 4) t = ReadAxis(f, dims[0], "time");
  int zvar = -1;
  GriddedFlow::Axis z = ReadAxis(f, dims[o + 0], "z", &zvar);
  const GriddedFlow::Axis y = ReadAxis(f, dims[o + 1], "y");
  const GriddedFlow::Axis x = ReadAxis(f, dims[o + 2], "x");
  // A height axis becomes a depth axis: depths are the negated heights in
  // reverse order, and the data's levels are flipped below.
  const bool z_up = f.TextAttribute(zvar, "positive") == "up";
  if (z_up) z.first = -(z.first + z.step * (z.count - 1));

  const std::size_t nx = static_cast<std::size_t>(x.count), ny = static_cast<std::size_t>(y.count),
                    nz = static_cast<std::size_t>(z.count), nt = static_cast<std::size_t>(t.count);
  // Each axis is at most kMaxAxis, so checking the products in turn keeps
  // every one below 2^64.
  if (nx * ny > kMaxValues || nx * ny * nz > kMaxValues || nx * ny * nz * nt > kMaxValues)
    f.Fail("the grid of " + std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(nz) + " x " +
           std::to_string(nt) + " points: must hold at most " + std::to_string(kMaxValues) + " values per component");
  const std::size_t n = nx * ny * nz * nt;
  std::vector<Vector3> u(n, Vector3::Zero());
  for (int c = 0; c < 3; ++c) {
    if (vars[c] < 0) continue;
    std::vector<double> data(n);
    const std::string vname = f.VarName(vars[c]);
    f.Check(nc_get_var_double(f.id(), vars[c], data.data()), "reading '" + vname + "'");
    double fill = 0.0;
    const bool has_fill = nc_get_att_double(f.id(), vars[c], "_FillValue", &fill) == NC_NOERR;
    for (std::size_t idx = 0; idx < n; ++idx) {
      const double v = data[idx];
      if (!std::isfinite(v) || (has_fill && v == fill)) {
        const std::size_t i = idx % nx, j = (idx / nx) % ny, k = (idx / (nx * ny)) % nz, tt = idx / (nx * ny * nz);
        std::ostringstream os;
        os << "variable '" << vname << "' has " << (std::isfinite(v) ? "a fill value" : "a non-finite value")
           << " at [" << (ndims == 4 ? std::to_string(tt) + ", " : std::string()) << k << ", " << j << ", " << i
           << "]: must be finite water velocity everywhere";
        f.Fail(os.str());
      }
      if (std::abs(v) > 20.0) {
        std::ostringstream os;
        os << "variable '" << vname << "' = " << v << " m/s at flat index " << idx << ": must be within +-20 m/s";
        f.Fail(os.str());
      }
      const std::size_t k = (idx / (nx * ny)) % nz;
      const std::size_t dst = z_up ? idx + ((nz - 1 - k) - k) * nx * ny : idx;
      // NED: north = northward, east = eastward, down = -upward.
      if (c == 0) u[dst][1] = v;
      if (c == 1) u[dst][0] = v;
      if (c == 2) u[dst][2] = -v;
    }
  }
  return std::make_unique<GriddedFlow>(x, y, z, t, std::move(u), path);
}

}  // namespace auvmap
