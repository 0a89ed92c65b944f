#include "auvmap/common/netcdf_flow.hpp"

#include <netcdf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <optional>
#include <utility>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/local_frame.hpp"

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
  int FindByName(const std::string& name) const {
    int var = -1;
    return nc_inq_varid(id_, name.c_str(), &var) == NC_NOERR ? var : -1;
  }
  /// A numeric attribute's values (empty when absent or text).
  std::vector<double> Numbers(int var, const char* name) const {
    std::size_t len = 0;
    nc_type type;
    if (nc_inq_att(id_, var, name, &type, &len) != NC_NOERR || type == NC_CHAR || type == NC_STRING || len == 0 ||
        len > 64)
      return {};
    std::vector<double> v(len);
    if (nc_get_att_double(id_, var, name, v.data()) != NC_NOERR) return {};
    return v;
  }
  std::vector<int> Dims(int var) const {
    int n = 0;
    Check(nc_inq_varndims(id_, var, &n), "variable '" + VarName(var) + "'");
    std::vector<int> d(static_cast<std::size_t>(n));
    if (n > 0) Check(nc_inq_vardimid(id_, var, d.data()), "variable '" + VarName(var) + "'");
    return d;
  }
  std::string DimName(int dim) const {
    char name[NC_MAX_NAME + 1] = {0};
    nc_inq_dimname(id_, dim, name);
    return name;
  }
  std::size_t DimLen(int dim) const {
    std::size_t len = 0;
    Check(nc_inq_dimlen(id_, dim, &len), "dimension " + std::to_string(dim));
    return len;
  }

 private:
  std::string path_;
  int id_ = -1;
};

// Limits on what a flow file may declare: points per axis, and values per
// velocity component over all axes (8 bytes each).
constexpr std::size_t kMaxAxis = 100000;
constexpr std::size_t kMaxValues = 16u * 1024u * 1024u;
// Nodes per axis of the regular grid a file is resampled onto.
constexpr int kMaxResampled = 2000;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsDegreesEast(const std::string& units) {
  const std::string u = Lower(units);
  return u == "degrees_east" || u == "degree_east" || u == "degrees_e" || u == "degree_e" || u == "degreee" ||
         u == "degreese";
}
bool IsDegreesNorth(const std::string& units) {
  const std::string u = Lower(units);
  return u == "degrees_north" || u == "degree_north" || u == "degrees_n" || u == "degree_n" || u == "degreen" ||
         u == "degreesn";
}
// Metres per unit of a length, or 0 when not a length unit.
double MetresPer(const std::string& units) {
  const std::string u = Lower(units);
  if (u == "m" || u == "meter" || u == "meters" || u == "metre" || u == "metres") return 1.0;
  if (u == "km" || u == "kilometer" || u == "kilometers" || u == "kilometre" || u == "kilometres") return 1000.0;
  return 0.0;
}

// What a dimension of the velocity is.
enum class Role { kTime, kVertical, kX, kY, kIndex };

struct Dim {
  int id = -1;
  std::string name;
  std::size_t len = 0;
  int coord = -1;  // its 1-D coordinate variable, or -1
  Role role = Role::kIndex;
};

// A coordinate variable's role by its axis, standard_name, units,
// positive attribute and, last, its name.
Role RoleOf(const NcFile& f, int var, const std::string& name) {
  const std::string axis = f.TextAttribute(var, "axis"), sn = f.TextAttribute(var, "standard_name"),
                    units = f.TextAttribute(var, "units"), n = Lower(name);
  if (axis == "T" || sn == "time" || units.find(" since ") != std::string::npos) return Role::kTime;
  if (axis == "Z" || !f.TextAttribute(var, "positive").empty() || sn == "depth" || sn == "height" ||
      sn == "altitude" || sn.rfind("ocean_s_coordinate", 0) == 0 || sn.rfind("ocean_sigma", 0) == 0)
    return Role::kVertical;
  if (axis == "X" || sn == "longitude" || sn == "projection_x_coordinate" || IsDegreesEast(units)) return Role::kX;
  if (axis == "Y" || sn == "latitude" || sn == "projection_y_coordinate" || IsDegreesNorth(units)) return Role::kY;
  if (n == "time" || n == "t" || n == "ocean_time") return Role::kTime;
  if (n == "depth" || n == "z" || n == "deptht" || n == "lev" || n == "level" || n == "s_rho") return Role::kVertical;
  if (n == "x" || n == "lon" || n == "longitude") return Role::kX;
  if (n == "y" || n == "lat" || n == "latitude") return Role::kY;
  return Role::kIndex;
}

std::vector<double> ReadAll(const NcFile& f, int var, std::size_t n, const std::string& what) {
  std::vector<double> v(n);
  f.Check(nc_get_var_double(f.id(), var, v.data()), "reading " + what);
  return v;
}

// The dimensions of the velocity, each with its coordinate variable (a
// 1-D variable of the dimension's name over that dimension) and role.
std::vector<Dim> DimsOf(const NcFile& f, int var) {
  std::vector<Dim> dims;
  for (int id : f.Dims(var)) {
    Dim d;
    d.id = id;
    d.name = f.DimName(id);
    d.len = f.DimLen(id);
    if (d.len > kMaxAxis)
      f.Fail("dimension '" + d.name + "' = " + std::to_string(d.len) + ": must be at most " + std::to_string(kMaxAxis) +
             " points");
    if (d.len == 0) f.Fail("dimension '" + d.name + "': must not be empty");
    // A variable of the dimension's name over that dimension alone is its
    // coordinate; one of another shape (FVCOM's siglay(siglay, node)) is
    // none.
    const int c = f.FindByName(d.name);
    if (c >= 0) {
      const std::vector<int> cd = f.Dims(c);
      if (cd.size() == 1 && cd[0] == id) {
        d.coord = c;
        d.role = RoleOf(f, c, d.name);
      }
    }
    dims.push_back(d);
  }
  return dims;
}

// A 1-D coordinate's values, finite and strictly monotonic (either way).
std::vector<double> Coordinate(const NcFile& f, const Dim& d, bool increasing_only) {
  std::vector<double> v = ReadAll(f, d.coord, d.len, "coordinate '" + d.name + "'");
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) f.Fail("coordinate '" + d.name + "'[" + std::to_string(i) + "] is not finite");
  const bool up = v.size() < 2 || v[1] > v[0];
  for (std::size_t i = 1; i < v.size(); ++i)
    if (up ? !(v[i] > v[i - 1]) : !(v[i] < v[i - 1]))
      f.Fail("coordinate '" + d.name + "' must be strictly " + std::string(up ? "increasing" : "monotonic") +
             " (index " + std::to_string(i) + ")");
  if (increasing_only && !up) f.Fail("coordinate '" + d.name + "' must be strictly increasing (index 1)");
  return v;
}

// The fractional index of v on a monotonic axis, clamped to [0, n - 1].
double FractionalIndex(const std::vector<double>& a, double v) {
  const std::size_t n = a.size();
  if (n == 1) return 0.0;
  const bool up = a[1] > a[0];
  if (up ? v <= a.front() : v >= a.front()) return 0.0;
  if (up ? v >= a.back() : v <= a.back()) return static_cast<double>(n - 1);
  std::size_t lo = 0, hi = n - 1;  // a[lo] and a[hi] bracket v
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    ((up ? a[mid] <= v : a[mid] >= v) ? lo : hi) = mid;
  }
  return static_cast<double>(lo) + (v - a[lo]) / (a[hi] - a[lo]);
}

// The velocity's three components, by standard_name first, then by the
// products' names.
struct Components {
  int var[3] = {-1, -1, -1};
};

Components FindComponents(const NcFile& f) {
  static const char* kStandard[3] = {"eastward_sea_water_velocity", "northward_sea_water_velocity",
                                     "upward_sea_water_velocity"};
  static const char* kNames[][3] = {{"uo", "vo", "wo"}, {"water_u", "water_v", "water_w"},
                                    {"u_eastward", "v_northward", ""}, {"u", "v", "w"}};
  Components c;
  for (int k = 0; k < 3; ++k) c.var[k] = f.FindByStandardName(kStandard[k]);
  for (const auto& names : kNames) {
    if (c.var[0] >= 0 && c.var[1] >= 0) break;
    const int e = f.FindByName(names[0]), n = f.FindByName(names[1]);
    if (e >= 0 && n >= 0) {
      c.var[0] = e;
      c.var[1] = n;
      c.var[2] = *names[2] ? f.FindByName(names[2]) : -1;
    }
  }
  if (c.var[0] < 0 || c.var[1] < 0)
    f.Fail("no variable with standard_name 'eastward_sea_water_velocity' and 'northward_sea_water_velocity', "
           "nor a pair named uo/vo, water_u/water_v, u_eastward/v_northward or u/v");
  return c;
}

// Where each horizontal node of the file lies in the mission's frame, and
// how to find a point's fractional indices (i along x, j along y).
class Horizontal {
 public:
  enum class Kind { kMetric, kGeographic, kCurvilinear };

  // `rotated`: the velocity is turned to east and north already (ROMS's
  // native u and v once rotated by `angle`).
  Horizontal(const NcFile& f, const Dim& y, const Dim& x, int velocity, const NetcdfFlowOptions& o, bool rotated = false)
      : nx_(x.len), ny_(y.len) {
    if (x.role == Role::kIndex || y.role == Role::kIndex) {
      Curvilinear(f, y, x, velocity, o, rotated);
      return;
    }
    if (x.role != Role::kX || y.role != Role::kY)
      f.Fail("variable '" + f.VarName(velocity) + "': its last two dimensions ('" + y.name + "', '" + x.name +
             "') must be y (latitude or north) and x (longitude or east), in that order");
    const std::string xu = f.TextAttribute(x.coord, "units"), yu = f.TextAttribute(y.coord, "units");
    const bool geographic = IsDegreesEast(xu) || f.TextAttribute(x.coord, "standard_name") == "longitude";
    xs_ = Coordinate(f, x, false);
    ys_ = Coordinate(f, y, false);
    if (geographic) {
      kind_ = Kind::kGeographic;
      Frame(f, o, "coordinate '" + x.name + "' is a longitude");
      const double hi = *std::max_element(xs_.begin(), xs_.end());
      east360_ = hi > 180.0;
      for (double lat : ys_)
        if (std::abs(lat) > 89.0) f.Fail("coordinate '" + y.name + "' = " + std::to_string(lat) + ": must be within +-89 deg");
      Place(f, [&](std::size_t i, std::size_t j) { return frame_->ToNed(ys_[j], xs_[i], 0.0); });
      return;
    }
    const double sx = xu.empty() ? 1.0 : MetresPer(xu), sy = yu.empty() ? 1.0 : MetresPer(yu);
    if (sx == 0.0) f.Fail("coordinate '" + x.name + "' has units '" + xu + "': must be metres or degrees_east");
    if (sy == 0.0) f.Fail("coordinate '" + y.name + "' has units '" + yu + "': must be metres or degrees_north");
    for (double& v : xs_) v *= sx;
    for (double& v : ys_) v *= sy;
    kind_ = Kind::kMetric;
    Place(f, [&](std::size_t i, std::size_t j) { return Vector3(ys_[j], xs_[i], 0.0); });
  }

  Kind kind() const { return kind_; }
  // Evenly spaced metric axes: the file's own grid needs no resampling.
  bool IsRegularMetric(GriddedFlow::Axis& x, GriddedFlow::Axis& y) const {
    if (kind_ != Kind::kMetric) return false;
    auto even = [](const std::vector<double>& a, GriddedFlow::Axis& out) {
      out.count = static_cast<int>(a.size());
      out.first = a.front();
      out.step = a.size() > 1 ? (a.back() - a.front()) / static_cast<double>(a.size() - 1) : 1.0;
      if (out.step <= 0.0) return false;
      for (std::size_t i = 0; i < a.size(); ++i)
        if (std::abs(a[i] - (out.first + out.step * static_cast<double>(i))) >
            1e-6 * std::max(1.0, out.step * static_cast<double>(a.size())))
          return false;
      return true;
    };
    return even(xs_, x) && even(ys_, y);
  }
  // The regular grid to resample onto: the nodes' extent at their finest
  // spacing (at most kMaxResampled nodes per axis and four per node of the
  // file).
  void Target(GriddedFlow::Axis& x, GriddedFlow::Axis& y) const {
    double n_lo = 1e300, n_hi = -1e300, e_lo = 1e300, e_hi = -1e300, step = 1e300;
    for (std::size_t j = 0; j < ny_; ++j)
      for (std::size_t i = 0; i < nx_; ++i) {
        const Vector3& p = node_[i + nx_ * j];
        n_lo = std::min(n_lo, p[0]);
        n_hi = std::max(n_hi, p[0]);
        e_lo = std::min(e_lo, p[1]);
        e_hi = std::max(e_hi, p[1]);
        if (i + 1 < nx_) step = std::min(step, (node_[i + 1 + nx_ * j] - p).norm());
        if (j + 1 < ny_) step = std::min(step, (node_[i + nx_ * (j + 1)] - p).norm());
      }
    if (!(step < 1e300) || step <= 0.0) step = std::max({n_hi - n_lo, e_hi - e_lo, 1.0});
    step = std::max({step, (n_hi - n_lo) / (kMaxResampled - 1), (e_hi - e_lo) / (kMaxResampled - 1)});
    // At most four nodes per node of the file: two nodes of a damaged or
    // uneven grid nearly on top of each other must not blow the grid up.
    const double nodes = static_cast<double>(nx_) * static_cast<double>(ny_);
    const double area = std::max(n_hi - n_lo, step) * std::max(e_hi - e_lo, step);
    step = std::max(step, std::sqrt(area / (4.0 * nodes)));
    x.first = e_lo;
    y.first = n_lo;
    x.step = y.step = step;
    x.count = 1 + static_cast<int>(std::floor((e_hi - e_lo) / step + 1e-9));
    y.count = 1 + static_cast<int>(std::floor((n_hi - n_lo) / step + 1e-9));
  }
  // The fractional indices (i, j) of a point (north, east) of the frame;
  // `guess` is where to start on a curvilinear grid (a neighbour's answer).
  std::pair<double, double> Locate(double north, double east, std::pair<double, double> guess) const {
    if (kind_ == Kind::kMetric) return {FractionalIndex(xs_, east), FractionalIndex(ys_, north)};
    if (kind_ == Kind::kGeographic) {
      auto [lat, lon] = frame_->ToGeodetic(Vector3(north, east, 0.0));
      if (east360_ && lon < 0.0) lon += 360.0;
      return {FractionalIndex(xs_, lon), FractionalIndex(ys_, lat)};
    }
    return Invert(north, east, guess);
  }
  // The node nearest a point, for the first guess on a curvilinear grid.
  std::pair<double, double> Nearest(double north, double east) const {
    std::size_t best = 0;
    double d = 1e300;
    for (std::size_t k = 0; k < node_.size(); ++k) {
      const double dk = (node_[k] - Vector3(north, east, 0.0)).squaredNorm();
      if (dk < d) {
        d = dk;
        best = k;
      }
    }
    return {static_cast<double>(best % nx_), static_cast<double>(best / nx_)};
  }

 private:
  void Frame(const NcFile& f, const NetcdfFlowOptions& o, const std::string& why) {
    if (!o.origin)
      f.Fail(why + ": the scenario must give geodetic_origin (where its grid lies on the Earth) to place the file");
    frame_ = std::make_unique<LocalFrame>(*o.origin);
  }
  // Each node in the frame; every one within 20,000 km of the origin.
  template <typename F>
  void Place(const NcFile& f, F&& at) {
    node_.resize(nx_ * ny_);
    for (std::size_t j = 0; j < ny_; ++j)
      for (std::size_t i = 0; i < nx_; ++i) {
        const Vector3 p = at(i, j);
        if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 2e7)
          f.Fail("the horizontal coordinates put node (" + std::to_string(j) + ", " + std::to_string(i) +
                 ") more than 20,000 km from the origin");
        node_[i + nx_ * j] = p;
      }
  }
  // 2-D longitude and latitude over (y, x): named in the velocity's
  // coordinates attribute, or any such pair by standard_name or units.
  void Curvilinear(const NcFile& f, const Dim& y, const Dim& x, int velocity, const NetcdfFlowOptions& o, bool rotated) {
    const std::string vname = f.VarName(velocity);
    int lon = -1, lat = -1;
    auto consider = [&](int var) {
      const std::vector<int> d = f.Dims(var);
      if (d.size() != 2 || d[0] != y.id || d[1] != x.id) return;
      const std::string sn = f.TextAttribute(var, "standard_name"), u = f.TextAttribute(var, "units");
      if (lon < 0 && (sn == "longitude" || IsDegreesEast(u))) lon = var;
      if (lat < 0 && (sn == "latitude" || IsDegreesNorth(u))) lat = var;
    };
    std::istringstream names(f.TextAttribute(velocity, "coordinates"));
    for (std::string n; names >> n;)
      if (const int v = f.FindByName(n); v >= 0) consider(v);
    int nvars = 0;
    nc_inq_nvars(f.id(), &nvars);
    for (int v = 0; v < nvars && (lon < 0 || lat < 0); ++v) consider(v);
    const std::string missing = x.role == Role::kIndex ? x.name : y.name;
    if (lon < 0 || lat < 0)
      f.Fail("variable '" + vname + "': dimension '" + missing +
             "' has no coordinate variable, and no 2-D longitude and latitude over ('" + y.name + "', '" + x.name +
             "') are in the file (a curvilinear grid names them in its coordinates attribute); an unstructured mesh "
             "(FVCOM) must be regridded first");
    if (!rotated && (vname == "u" || vname == "v"))
      f.Fail("variable '" + vname + "' on a curvilinear grid is along the grid's own axes: give eastward and northward "
             "velocities (standard_name eastward_sea_water_velocity, northward_sea_water_velocity)");
    Frame(f, o, "variable '" + f.VarName(lon) + "' is a longitude");
    const std::vector<double> lons = ReadAll(f, lon, nx_ * ny_, "'" + f.VarName(lon) + "'"),
                              lats = ReadAll(f, lat, nx_ * ny_, "'" + f.VarName(lat) + "'");
    for (std::size_t k = 0; k < lons.size(); ++k)
      if (!std::isfinite(lons[k]) || !std::isfinite(lats[k]) || std::abs(lats[k]) > 89.0 || std::abs(lons[k]) > 360.0)
        f.Fail("variable '" + f.VarName(std::isfinite(lons[k]) && std::abs(lons[k]) <= 360.0 ? lat : lon) + "'[" +
               std::to_string(k) + "]: must be a finite longitude (within +-360 deg) and latitude (within +-89 deg)");
    kind_ = Kind::kCurvilinear;
    Place(f, [&](std::size_t i, std::size_t j) { return frame_->ToNed(lats[i + nx_ * j], lons[i + nx_ * j], 0.0); });
  }
  // Newton's method on the bilinear map of the cell the estimate is in,
  // moving from cell to cell, the indices clamped to the grid (a point
  // outside it ends on the edge).
  std::pair<double, double> Invert(double north, double east, std::pair<double, double> at) const {
    if (nx_ == 1 || ny_ == 1) return Nearest(north, east);
    const Vector3 target(north, east, 0.0);
    double fi = at.first, fj = at.second;
    for (int iter = 0; iter < 40; ++iter) {
      const std::size_t i0 = std::min(static_cast<std::size_t>(std::max(0.0, fi)), nx_ - 2),
                        j0 = std::min(static_cast<std::size_t>(std::max(0.0, fj)), ny_ - 2);
      const double a = fi - static_cast<double>(i0), b = fj - static_cast<double>(j0);
      const Vector3 &p00 = node_[i0 + nx_ * j0], &p10 = node_[i0 + 1 + nx_ * j0], &p01 = node_[i0 + nx_ * (j0 + 1)],
                    &p11 = node_[i0 + 1 + nx_ * (j0 + 1)];
      const Vector3 p = (1 - a) * (1 - b) * p00 + a * (1 - b) * p10 + (1 - a) * b * p01 + a * b * p11;
      const Vector3 du = (1 - b) * (p10 - p00) + b * (p11 - p01), dv = (1 - a) * (p01 - p00) + a * (p11 - p10);
      const double det = du[0] * dv[1] - du[1] * dv[0];
      if (std::abs(det) < 1e-12) break;
      const Vector3 r = target - p;
      const double da = (r[0] * dv[1] - r[1] * dv[0]) / det, db = (du[0] * r[1] - du[1] * r[0]) / det;
      fi = std::clamp(fi + da, 0.0, static_cast<double>(nx_ - 1));
      fj = std::clamp(fj + db, 0.0, static_cast<double>(ny_ - 1));
      if (std::abs(da) < 1e-9 && std::abs(db) < 1e-9) break;
    }
    return {fi, fj};
  }

  std::size_t nx_, ny_;
  Kind kind_ = Kind::kMetric;
  std::vector<double> xs_, ys_;  // 1-D axes (metres, or degrees)
  bool east360_ = false;         // longitudes in [0, 360]
  std::vector<Vector3> node_;    // each node in the frame, index i + nx * j
  std::unique_ptr<LocalFrame> frame_;
};

// The levels as depths (m, positive down), and for each level of the
// sorted depths the file's level.
struct Levels {
  std::vector<double> depths_m;
  std::vector<std::size_t> file_level;
};

Levels ReadLevels(const NcFile& f, const Dim* z) {
  Levels l;
  if (!z) {
    l.depths_m = {0.0};
    l.file_level = {0};
    return l;
  }
  const std::string sn = f.TextAttribute(z->coord, "standard_name");
  if (sn.rfind("ocean_s_coordinate", 0) == 0 || sn.rfind("ocean_sigma", 0) == 0)
    f.Fail("coordinate '" + z->name + "' (standard_name " + sn +
           "): terrain-following levels are read in ROMS's native layout only (h, Cs_r, hc, and u and v on the "
           "staggered grid); interpolate the file to depth levels first");
  const std::string units = f.TextAttribute(z->coord, "units");
  const double scale = units.empty() ? 1.0 : MetresPer(units);
  if (scale == 0.0) f.Fail("coordinate '" + z->name + "' has units '" + units + "': must be metres (depth or height)");
  const std::string positive = Lower(f.TextAttribute(z->coord, "positive"));
  if (!positive.empty() && positive != "up" && positive != "down")
    f.Fail("coordinate '" + z->name + "' has positive = '" + positive + "': must be up or down");
  const bool up = positive == "up" || (positive.empty() && (sn == "height" || sn == "altitude"));
  std::vector<double> v = Coordinate(f, *z, false);
  std::vector<std::size_t> order(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) order[k] = k;
  for (double& d : v) d *= up ? -scale : scale;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  for (std::size_t k : order) {
    l.depths_m.push_back(v[k]);
    l.file_level.push_back(k);
  }
  return l;
}

// A CF time unit's length in seconds, or 0.
double SecondsPer(const std::string& unit) {
  const std::string u = Lower(unit);
  if (u == "s" || u == "sec" || u == "secs" || u == "second" || u == "seconds") return 1.0;
  if (u == "min" || u == "mins" || u == "minute" || u == "minutes") return 60.0;
  if (u == "h" || u == "hr" || u == "hrs" || u == "hour" || u == "hours") return 3600.0;
  if (u == "d" || u == "day" || u == "days") return 86400.0;
  return 0.0;
}

std::vector<double> ReadTimes(const NcFile& f, const Dim* t, const NetcdfFlowOptions& o) {
  if (!t) return {0.0};
  const std::string units = f.TextAttribute(t->coord, "units");
  std::vector<double> v = Coordinate(f, *t, true);
  const auto since = units.find(" since ");
  if (since == std::string::npos) {
    if (!units.empty() && SecondsPer(units) != 1.0)
      f.Fail("coordinate '" + t->name + "' has units '" + units + "': must be 'UNITS since DATE' (CF) or seconds");
    return v;  // mission seconds
  }
  const std::string calendar = Lower(f.TextAttribute(t->coord, "calendar"));
  if (!calendar.empty() && calendar != "standard" && calendar != "gregorian" && calendar != "proleptic_gregorian")
    f.Fail("coordinate '" + t->name + "' has calendar '" + calendar +
           "': must be standard, gregorian or proleptic_gregorian");
  const double per = SecondsPer(units.substr(0, since));
  if (per == 0.0)
    f.Fail("coordinate '" + t->name + "' has units '" + units + "': the unit must be seconds, minutes, hours or days");
  double epoch = 0.0;
  try {
    epoch = ParseUtcSeconds(units.substr(since + 7), "the units of coordinate '" + t->name + "'");
  } catch (const InputError& e) {
    f.Fail(e.what());
  }
  for (double& x : v) x = epoch + x * per;
  const double zero = o.start_utc.empty() ? v.front() : ParseUtcSeconds(o.start_utc, o.section + ".start_utc");
  for (double& x : v) x -= zero;
  return v;
}

// A component's values on the file's grid, unpacked, with NaN where the
// file has no water.
std::vector<double> ReadComponent(const NcFile& f, int var, std::size_t n) {
  const std::string name = f.VarName(var);
  std::vector<double> raw = ReadAll(f, var, n, "'" + name + "'");
  std::vector<double> fill = f.Numbers(var, "_FillValue");
  if (fill.empty()) {  // the library's default fill of floating-point data: never written
    nc_type type = NC_NAT;
    nc_inq_vartype(f.id(), var, &type);
    if (type == NC_FLOAT) fill.push_back(static_cast<double>(NC_FILL_FLOAT));
    if (type == NC_DOUBLE) fill.push_back(NC_FILL_DOUBLE);
  }
  const std::vector<double> missing = f.Numbers(var, "missing_value"),
                            range = f.Numbers(var, "valid_range"), vmin = f.Numbers(var, "valid_min"),
                            vmax = f.Numbers(var, "valid_max"), scale = f.Numbers(var, "scale_factor"),
                            offset = f.Numbers(var, "add_offset");
  const double lo = range.size() == 2 ? range[0] : vmin.empty() ? -std::numeric_limits<double>::infinity() : vmin[0];
  const double hi = range.size() == 2 ? range[1] : vmax.empty() ? std::numeric_limits<double>::infinity() : vmax[0];
  const double k = scale.empty() ? 1.0 : scale[0], b = offset.empty() ? 0.0 : offset[0];
  if (!std::isfinite(k) || k == 0.0 || !std::isfinite(b))
    f.Fail("variable '" + name + "': scale_factor and add_offset must be finite and scale_factor not 0");
  const std::string units = Lower(f.TextAttribute(var, "units"));
  double to_m_s = 1.0;
  if (units == "cm/s" || units == "cm s-1" || units == "cm s**-1") to_m_s = 0.01;
  else if (!units.empty() && units != "m/s" && units != "m s-1" && units != "m s**-1" && units != "meter/sec" &&
           units != "m.s-1" && units != "meters/second" && units != "metres/second" && units != "m sec-1" &&
           units != "meters s-1" && units != "metres s-1" && units != "m/sec" && units != "meter second-1")
    f.Fail("variable '" + name + "' has units '" + f.TextAttribute(var, "units") + "': must be m/s (or cm/s)");
  for (double& v : raw) {
    bool land = !std::isfinite(v) || v < lo || v > hi;
    for (double x : fill) land = land || v == x;
    for (double x : missing) land = land || v == x;
    v = land ? std::numeric_limits<double>::quiet_NaN() : (v * k + b) * to_m_s;
    if (std::isfinite(v) && std::abs(v) > 20.0) {
      std::ostringstream os;
      os << "variable '" << name << "' = " << v << " m/s: must be within +-20 m/s";
      f.Fail(os.str());
    }
  }
  return raw;
}

// The file's layout: its horizontal grid, levels, times and components.
struct Layout {
  Components c;
  std::vector<Dim> dims;
  const Dim* t = nullptr;
  const Dim* z = nullptr;
  const Dim* y = nullptr;
  const Dim* x = nullptr;
};

Layout ReadLayout(const NcFile& f) {
  Layout l;
  l.c = FindComponents(f);
  l.dims = DimsOf(f, l.c.var[0]);
  const std::string u = f.VarName(l.c.var[0]);
  const std::size_t nd = l.dims.size();
  if (nd != 3 && nd != 4)
    f.Fail("variable '" + u + "' has " + std::to_string(nd) +
           " dimensions: must be (time, depth, y, x), (depth, y, x) or (time, y, x)");
  for (int k = 1; k < 3; ++k) {
    if (l.c.var[k] < 0) continue;
    const std::vector<int> a = f.Dims(l.c.var[0]), b = f.Dims(l.c.var[k]);
    if (a != b) f.Fail("variable '" + f.VarName(l.c.var[k]) + "' must have the same dimensions as '" + u + "'");
  }
  l.y = &l.dims[nd - 2];
  l.x = &l.dims[nd - 1];
  const Dim& first = l.dims[0];
  if (nd == 4) {
    if (first.role != Role::kTime || l.dims[1].role != Role::kVertical)
      f.Fail("variable '" + u + "': dimensions ('" + first.name + "', '" + l.dims[1].name +
             "', ...) must start with time and then depth (CF order)");
    l.t = &l.dims[0];
    l.z = &l.dims[1];
  } else if (first.role == Role::kTime) {
    l.t = &first;
  } else if (first.role == Role::kVertical) {
    l.z = &first;
  } else {
    f.Fail("variable '" + u + "': its first dimension '" + first.name +
           "' must be time or depth (a coordinate variable with a CF time unit, a positive attribute or axis T or Z)");
  }
  return l;
}

// Bilinear weights of a target node on the file's horizontal grid.
struct Stencil {
  std::size_t node[4];
  double weight[4];
};

Stencil StencilAt(std::pair<double, double> at, std::size_t nx, std::size_t ny) {
  Stencil s{};
  if (!std::isfinite(at.first)) at.first = 0.0;
  if (!std::isfinite(at.second)) at.second = 0.0;
  const std::size_t i0 = nx > 1 ? std::min(static_cast<std::size_t>(at.first), nx - 2) : 0;
  const std::size_t j0 = ny > 1 ? std::min(static_cast<std::size_t>(at.second), ny - 2) : 0;
  const double a = nx > 1 ? at.first - static_cast<double>(i0) : 0.0, b = ny > 1 ? at.second - static_cast<double>(j0) : 0.0;
  const std::size_t i1 = nx > 1 ? i0 + 1 : i0, j1 = ny > 1 ? j0 + 1 : j0;
  s.node[0] = i0 + nx * j0;
  s.node[1] = i1 + nx * j0;
  s.node[2] = i0 + nx * j1;
  s.node[3] = i1 + nx * j1;
  s.weight[0] = (1 - a) * (1 - b);
  s.weight[1] = a * (1 - b);
  s.weight[2] = (1 - a) * b;
  s.weight[3] = a * b;
  return s;
}

// The depths a resampled flow keeps: a column's levels, sorted, each once.
std::vector<double> KeptDepths(std::vector<double> levels) {
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  return levels;
}

// The resampled flow's size: within kMaxValues values per component.
void CheckResampled(const NcFile& f, std::size_t tx, std::size_t ty, std::size_t fz, std::size_t nt) {
  if (tx * ty * fz * nt > kMaxValues)
    f.Fail("resampled onto " + std::to_string(tx) + " x " + std::to_string(ty) + " nodes, the flow would hold more than " +
           std::to_string(kMaxValues) + " values per component");
}

// Some node of the resampled flow must be water.
void RequireWater(const NcFile& f, const std::vector<std::uint8_t>& wet, const std::string& what) {
  if (std::none_of(wet.begin(), wet.end(), [](std::uint8_t w) { return w != 0; }))
    f.Fail(what + " water at no node of the grid it is resampled onto (every value a fill or missing value, out of "
           "the valid range, or land)");
}

// Each node's stencil on the file's grid, for the regular grid (x, y); on
// a curvilinear grid each node starts from its neighbour's answer (the
// row's first from the row before's first).
std::vector<Stencil> Stencils(const Horizontal& h, const GriddedFlow::Axis& x, const GriddedFlow::Axis& y,
                              std::size_t fx, std::size_t fy, bool identity) {
  const auto tx = static_cast<std::size_t>(x.count), ty = static_cast<std::size_t>(y.count);
  std::vector<Stencil> stencil(tx * ty);
  std::pair<double, double> guess{0.0, 0.0}, row_start{0.0, 0.0};
  for (std::size_t j = 0; j < ty; ++j) {
    const double north = y.first + y.step * static_cast<double>(j);
    for (std::size_t i = 0; i < tx; ++i) {
      const double east = x.first + x.step * static_cast<double>(i);
      if (identity) {
        guess = {static_cast<double>(i), static_cast<double>(j)};
      } else {
        if (i == 0) guess = j == 0 && h.kind() == Horizontal::Kind::kCurvilinear ? h.Nearest(north, east) : row_start;
        guess = h.Locate(north, east, guess);
        if (i == 0) row_start = guess;
      }
      stencil[i + tx * j] = StencilAt(guess, fx, fy);
    }
  }
  return stencil;
}

// ---- ROMS's native output: s-levels on a staggered grid --------------------
//
// ROMS writes u at the u-points (eta_u, xi_u) and v at the v-points (eta_v,
// xi_v) of its Arakawa C grid, along the grid's own axes, on terrain-
// following s-levels: depth -z with z = h S (Vtransform 2, S = (hc s + h
// Cs_r) / (hc + h)) or z = S (Vtransform 1, S = hc s + (h - hc) Cs_r),
// the free surface left out. Read here: u and v averaged to the interior
// rho-points, turned to east and north by `angle`, each column on its own
// levels (linear in depth between them), placed by lon_rho and lat_rho;
// `mask_rho` 0, the grid's edge rho-points and below the bottom are land.

struct RomsLayout {
  int u = -1, v = -1, h = -1, s = -1, cs = -1, hc = -1, angle = -1, mask = -1, vt = -1;
  std::vector<Dim> u_dims;
};

// ROMS's native layout: u over (time, s_rho, eta_u, xi_u), v over (time,
// s_rho, eta_v, xi_v), with h, s_rho, Cs_r and hc. Empty otherwise.
std::optional<RomsLayout> RomsNative(const NcFile& f) {
  RomsLayout r;
  r.u = f.FindByName("u");
  r.v = f.FindByName("v");
  r.h = f.FindByName("h");
  r.s = f.FindByName("s_rho");
  r.cs = f.FindByName("Cs_r");
  r.hc = f.FindByName("hc");
  if (r.u < 0 || r.v < 0 || r.h < 0 || r.s < 0 || r.cs < 0 || r.hc < 0) return std::nullopt;
  r.u_dims = DimsOf(f, r.u);
  const std::vector<Dim> vd = DimsOf(f, r.v);
  if (r.u_dims.size() != 4 || vd.size() != 4 || r.u_dims[3].name != "xi_u" || vd[2].name != "eta_v") return std::nullopt;
  r.angle = f.FindByName("angle");
  r.mask = f.FindByName("mask_rho");
  r.vt = f.FindByName("Vtransform");
  return r;
}

std::unique_ptr<GriddedFlow> LoadRoms(const NcFile& f, const std::string& path, const RomsLayout& r,
                                      const NetcdfFlowOptions& o) {
  const std::vector<int> hd = f.Dims(r.h);
  if (hd.size() != 2) f.Fail("variable 'h' must be over (eta_rho, xi_rho)");
  const std::size_t ny = f.DimLen(hd[0]), nx = f.DimLen(hd[1]);
  const Dim& t = r.u_dims[0];
  const Dim& sd = r.u_dims[1];
  const std::vector<Dim> vd = DimsOf(f, r.v);
  if (t.role != Role::kTime || vd[0].id != t.id || vd[1].id != sd.id || r.u_dims[2].len != ny ||
      r.u_dims[3].len + 1 != nx || vd[2].len + 1 != ny || vd[3].len != nx || nx < 3 || ny < 3)
    f.Fail("variables 'u' and 'v' must be over (time, s_rho, eta_u, xi_u) and (time, s_rho, eta_v, xi_v) of the "
           "rho-grid of 'h' (" + std::to_string(ny) + " x " + std::to_string(nx) + ", at least 3 x 3)");
  const std::size_t ns = sd.len, cells = nx * ny;
  const std::vector<double> times = ReadTimes(f, &t, o);
  const std::size_t nt = times.size();
  if (cells > kMaxValues / ns || cells * ns > kMaxValues / nt)
    f.Fail("the grid of " + std::to_string(ny) + " x " + std::to_string(nx) + " x " + std::to_string(ns) + " x " +
           std::to_string(nt) + " points: must hold at most " + std::to_string(kMaxValues) + " values per component");
  if (f.Dims(r.s).size() != 1 || f.Dims(r.cs) != f.Dims(r.s) || f.DimLen(f.Dims(r.s)[0]) != ns)
    f.Fail("variables 's_rho' and 'Cs_r' must be over s_rho (" + std::to_string(ns) + " levels)");
  const std::vector<double> depth = ReadAll(f, r.h, cells, "'h'"), s = ReadAll(f, r.s, ns, "'s_rho'"),
                            cs = ReadAll(f, r.cs, ns, "'Cs_r'"), hc = ReadAll(f, r.hc, 1, "'hc'");
  const double vt = r.vt >= 0 ? ReadAll(f, r.vt, 1, "'Vtransform'")[0] : 1.0;
  if (vt != 1.0 && vt != 2.0) f.Fail("'Vtransform' = " + std::to_string(vt) + ": must be 1 or 2");
  if (!(hc[0] >= 0.0 && std::isfinite(hc[0]))) f.Fail("'hc' = " + std::to_string(hc[0]) + ": must be finite and >= 0");
  for (std::size_t k = 0; k < ns; ++k)
    if (!(s[k] >= -1.0 && s[k] <= 0.0 && cs[k] >= -1.0 && cs[k] <= 0.0))
      f.Fail("'s_rho' and 'Cs_r' at level " + std::to_string(k) + ": must be in [-1, 0]");
  std::vector<double> angle(cells, 0.0), mask(cells, 1.0);
  if (r.angle >= 0) angle = ReadAll(f, r.angle, cells, "'angle'");
  if (r.mask >= 0) mask = ReadAll(f, r.mask, cells, "'mask_rho'");
  const std::vector<double> u = ReadComponent(f, r.u, nt * ns * ny * (nx - 1)),
                            v = ReadComponent(f, r.v, nt * ns * (ny - 1) * nx);
  // Each column's levels (depth, m) and the velocity at the rho-points
  // (NaN: land), turned to east and north.
  std::vector<double> col_depth(cells * ns, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t c = 0; c < cells; ++c) {
    const double h = depth[c];
    if (!(h > 0.0 && h < 12000.0)) continue;
    for (std::size_t k = 0; k < ns; ++k) {
      const double z = vt == 2.0 ? h * (hc[0] * s[k] + h * cs[k]) / (hc[0] + h) : hc[0] * s[k] + (h - hc[0]) * cs[k];
      col_depth[c * ns + k] = -z;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Vector3> rho(nt * ns * cells, Vector3(nan, nan, nan));
  for (std::size_t tt = 0; tt < nt; ++tt)
    for (std::size_t k = 0; k < ns; ++k)
      for (std::size_t j = 1; j + 1 < ny; ++j)
        for (std::size_t i = 1; i + 1 < nx; ++i) {
          const std::size_t c = i + nx * j;
          if (mask[c] == 0.0 || !std::isfinite(col_depth[c * ns])) continue;
          const std::size_t base_u = (tt * ns + k) * ny * (nx - 1), base_v = (tt * ns + k) * (ny - 1) * nx;
          const double ur = 0.5 * (u[base_u + j * (nx - 1) + i - 1] + u[base_u + j * (nx - 1) + i]);
          const double vr = 0.5 * (v[base_v + (j - 1) * nx + i] + v[base_v + j * nx + i]);
          const double a = angle[c];
          // (north, east, down); NaN stays NaN (land beside a u- or v-point).
          rho[(tt * ns + k) * cells + c] = Vector3(ur * std::sin(a) + vr * std::cos(a), ur * std::cos(a) - vr * std::sin(a), 0.0);
        }
  // The regular grid over the rho-points, and the deepest column's levels.
  Dim ydim, xdim;
  ydim.id = hd[0];
  ydim.name = f.DimName(hd[0]);
  ydim.len = ny;
  xdim.id = hd[1];
  xdim.name = f.DimName(hd[1]);
  xdim.len = nx;
  const Horizontal hz(f, ydim, xdim, r.h, o, true);
  GriddedFlow::Axis x, y;
  hz.Target(x, y);
  const auto tx = static_cast<std::size_t>(x.count), ty = static_cast<std::size_t>(y.count);
  std::size_t deepest = 0;
  for (std::size_t c = 1; c < cells; ++c)
    if (std::isfinite(col_depth[c * ns]) && (!std::isfinite(col_depth[deepest * ns]) || depth[c] > depth[deepest]))
      deepest = c;
  if (!std::isfinite(col_depth[deepest * ns])) f.Fail("variable 'h' has no column of water (every depth <= 0)");
  const std::vector<double> depths = KeptDepths({col_depth.begin() + static_cast<std::ptrdiff_t>(deepest * ns),
                                                 col_depth.begin() + static_cast<std::ptrdiff_t>((deepest + 1) * ns)});
  const std::size_t fz = depths.size();
  CheckResampled(f, tx, ty, fz, nt);
  const std::vector<Stencil> stencil = Stencils(hz, x, y, nx, ny, false);
  // A column's velocity at a depth: linear between its own levels, held
  // above the top one and below the bottom one down to the seabed; NaN
  // below the seabed or on land.
  auto at_depth = [&](std::size_t c, std::size_t tt, double d) -> Vector3 {
    if (!std::isfinite(col_depth[c * ns]) || d > depth[c]) return Vector3(nan, nan, nan);
    std::size_t lo = 0, hi = 0;  // levels bracketing d (levels run bottom to top: depth falls with k)
    double dlo = -1e300, dhi = 1e300;
    for (std::size_t k = 0; k < ns; ++k) {
      const double dk = col_depth[c * ns + k];
      if (dk <= d && dk > dlo) dlo = dk, lo = k;
      if (dk >= d && dk < dhi) dhi = dk, hi = k;
    }
    if (dlo == -1e300) lo = hi, dlo = dhi;
    if (dhi == 1e300) hi = lo, dhi = dlo;
    const double a = dhi > dlo ? (d - dlo) / (dhi - dlo) : 0.0;
    return (1 - a) * rho[(tt * ns + lo) * cells + c] + a * rho[(tt * ns + hi) * cells + c];
  };
  std::vector<Vector3> out(tx * ty * fz * nt, Vector3::Zero());
  std::vector<std::uint8_t> wet(tx * ty * fz, 1);
  for (std::size_t tt = 0; tt < nt; ++tt)
    for (std::size_t k = 0; k < fz; ++k)
      for (std::size_t node = 0; node < tx * ty; ++node) {
        const Stencil& st = stencil[node];
        double water = 0.0;
        Vector3 sum = Vector3::Zero();
        for (int q = 0; q < 4; ++q) {
          if (st.weight[q] == 0.0) continue;
          const Vector3 val = at_depth(st.node[q], tt, depths[k]);
          if (!val.allFinite()) continue;
          water += st.weight[q];
          sum += st.weight[q] * val;
        }
        const bool is_water = water >= 0.5 - 1e-12;
        if (tt == 0) wet[node + tx * ty * k] = is_water ? 1 : 0;
        out[node + tx * ty * (k + fz * tt)] = is_water && wet[node + tx * ty * k] ? Vector3(sum / water) : Vector3::Zero();
      }
  RequireWater(f, wet, "variables 'u' and 'v' have");
  return std::make_unique<GriddedFlow>(x, y, depths, times, std::move(out), std::move(wet), path);
}

// ---- Unstructured triangular meshes (FVCOM) --------------------------------
//
// FVCOM writes its currents at the centroids of a triangular mesh (`nele`
// elements of `node` nodes, connectivity `nv(three, nele)`, 1-based), on
// sigma layers (`siglay(siglay, node)`, in [-1, 0]) of the bathymetry
// `h(node)`, each element's velocity constant over it (the model's own
// control volume). Read here: nodes by lon/lat (placed on the origin),
// layer depths -siglay * h at each element (the mean of its nodes; the
// free surface zeta is left out), interpolated linearly in depth; below an
// element's bottom and outside the mesh is land.

struct Mesh {
  std::size_t nodes = 0, elements = 0, layers = 0;
  std::vector<Vector3> node;                 // each node in the frame
  std::vector<std::array<std::size_t, 3>> tri;
  std::vector<double> bottom;                // per element, m
  std::vector<double> layer_depth;           // per element and layer (layers fastest), m
};

// The mesh's dimensions: the velocity over (time?, siglay, nele) and a
// connectivity `nv` over (three, nele). Empty when the file is no mesh.
std::optional<std::vector<Dim>> MeshDims(const NcFile& f, int velocity) {
  const std::vector<Dim> dims = DimsOf(f, velocity);
  if (dims.size() < 2 || dims.back().coord >= 0) return std::nullopt;
  const int nv = f.FindByName("nv");
  if (nv < 0) return std::nullopt;
  const std::vector<int> d = f.Dims(nv);
  if (d.size() != 2 || d[1] != dims.back().id || f.DimLen(d[0]) != 3) return std::nullopt;
  return dims;
}

Mesh ReadMesh(const NcFile& f, const Dim& nele, const Dim& siglay, const NetcdfFlowOptions& o) {
  Mesh m;
  m.elements = nele.len;
  const int nv = f.FindByName("nv"), lon = f.FindByName("lon"), lat = f.FindByName("lat"), h = f.FindByName("h"),
            sig = f.FindByName(siglay.name);
  if (lon < 0 || lat < 0 || h < 0 || sig < 0)
    f.Fail("a triangular mesh (variable 'nv') needs the nodes' 'lon' and 'lat', the bathymetry 'h' and the sigma "
           "layers '" + siglay.name + "' (FVCOM's names)");
  const std::vector<int> ld = f.Dims(lon);
  if (ld.size() != 1 || f.Dims(lat) != ld || f.Dims(h) != ld)
    f.Fail("variables 'lon', 'lat' and 'h' must be one-dimensional over the mesh's nodes");
  m.nodes = f.DimLen(ld[0]);
  const std::vector<int> sd = f.Dims(sig);
  if (sd.size() != 2 || sd[0] != siglay.id || sd[1] != ld[0])
    f.Fail("variable '" + siglay.name + "' must be over ('" + siglay.name + "', '" + f.DimName(ld[0]) + "')");
  m.layers = siglay.len;
  if (m.nodes > kMaxValues / std::max<std::size_t>(m.layers, 1) || m.elements * 3 > kMaxValues)
    f.Fail("the mesh of " + std::to_string(m.nodes) + " nodes and " + std::to_string(m.elements) +
           " elements is larger than " + std::to_string(kMaxValues) + " values");
  if (!o.origin)
    f.Fail("variable 'lon' is a longitude: the scenario must give geodetic_origin (where its grid lies on the Earth) "
           "to place the file");
  const LocalFrame frame(*o.origin);
  const std::vector<double> lons = ReadAll(f, lon, m.nodes, "'lon'"), lats = ReadAll(f, lat, m.nodes, "'lat'"),
                            depth = ReadAll(f, h, m.nodes, "'h'"),
                            sigma = ReadAll(f, sig, m.layers * m.nodes, "'" + siglay.name + "'");
  for (std::size_t n = 0; n < m.nodes; ++n) {
    if (!std::isfinite(lons[n]) || !std::isfinite(lats[n]) || std::abs(lats[n]) > 89.0 || std::abs(lons[n]) > 360.0)
      f.Fail("node " + std::to_string(n) + ": 'lon' and 'lat' must be a finite longitude and latitude (within +-89 deg)");
    if (!(depth[n] >= 0.0 && depth[n] < 12000.0))
      f.Fail("'h'[" + std::to_string(n) + "] = " + std::to_string(depth[n]) + ": must be a depth in [0, 12000) m");
    const Vector3 p = frame.ToNed(lats[n], lons[n] > 180.0 ? lons[n] - 360.0 : lons[n], 0.0);
    if (p.cwiseAbs().maxCoeff() > 2e7) f.Fail("node " + std::to_string(n) + " lies more than 20,000 km from the origin");
    m.node.push_back(p);
  }
  for (double s : sigma)
    if (!(s >= -1.0 && s <= 0.0)) f.Fail("'" + siglay.name + "' = " + std::to_string(s) + ": must be in [-1, 0]");
  const std::vector<double> conn = ReadAll(f, nv, 3 * m.elements, "'nv'");
  m.tri.resize(m.elements);
  m.bottom.resize(m.elements);
  m.layer_depth.resize(m.elements * m.layers);
  for (std::size_t e = 0; e < m.elements; ++e) {
    double hb = 0.0;
    for (std::size_t c = 0; c < 3; ++c) {
      const double v = conn[c * m.elements + e];
      if (!(v >= 1.0 && v <= static_cast<double>(m.nodes)) || v != std::floor(v))
        f.Fail("'nv'[" + std::to_string(c) + ", " + std::to_string(e) + "] = " + std::to_string(v) +
               ": must be a node number in [1, " + std::to_string(m.nodes) + "]");
      m.tri[e][c] = static_cast<std::size_t>(v) - 1;
      hb += depth[m.tri[e][c]] / 3.0;
    }
    m.bottom[e] = hb;
    for (std::size_t k = 0; k < m.layers; ++k) {
      double s = 0.0;
      for (std::size_t c = 0; c < 3; ++c) s += sigma[k * m.nodes + m.tri[e][c]] / 3.0;
      m.layer_depth[e * m.layers + k] = -s * hb;
    }
  }
  return m;
}

// The element containing each node of a regular grid (SIZE_MAX: none),
// found through buckets of the elements' bounding boxes.
std::vector<std::size_t> LocateOnMesh(const Mesh& m, const GriddedFlow::Axis& x, const GriddedFlow::Axis& y) {
  const std::size_t tx = static_cast<std::size_t>(x.count), ty = static_cast<std::size_t>(y.count);
  const std::size_t bx = std::max<std::size_t>(1, std::min<std::size_t>(tx, 256)),
                    by = std::max<std::size_t>(1, std::min<std::size_t>(ty, 256));
  const double w = x.step * static_cast<double>(tx), hgt = y.step * static_cast<double>(ty);
  auto bucket_x = [&](double east) {
    return std::min(bx - 1, static_cast<std::size_t>(std::max(0.0, (east - x.first) / w * static_cast<double>(bx))));
  };
  auto bucket_y = [&](double north) {
    return std::min(by - 1, static_cast<std::size_t>(std::max(0.0, (north - y.first) / hgt * static_cast<double>(by))));
  };
  std::vector<std::vector<std::size_t>> buckets(bx * by);
  for (std::size_t e = 0; e < m.elements; ++e) {
    double n0 = 1e300, n1 = -1e300, e0 = 1e300, e1 = -1e300;
    for (std::size_t c : m.tri[e]) {
      n0 = std::min(n0, m.node[c][0]);
      n1 = std::max(n1, m.node[c][0]);
      e0 = std::min(e0, m.node[c][1]);
      e1 = std::max(e1, m.node[c][1]);
    }
    for (std::size_t j = bucket_y(n0); j <= bucket_y(n1); ++j)
      for (std::size_t i = bucket_x(e0); i <= bucket_x(e1); ++i) buckets[i + bx * j].push_back(e);
  }
  std::vector<std::size_t> at(tx * ty, SIZE_MAX);
  for (std::size_t j = 0; j < ty; ++j)
    for (std::size_t i = 0; i < tx; ++i) {
      const double north = y.first + y.step * static_cast<double>(j), east = x.first + x.step * static_cast<double>(i);
      for (std::size_t e : buckets[bucket_x(east) + bx * bucket_y(north)]) {
        const Vector3 &a = m.node[m.tri[e][0]], &b = m.node[m.tri[e][1]], &c = m.node[m.tri[e][2]];
        const double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
        if (std::abs(det) < 1e-12) continue;
        const double l1 = ((north - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (east - a[1])) / det;
        const double l2 = ((b[0] - a[0]) * (east - a[1]) - (north - a[0]) * (b[1] - a[1])) / det;
        // Within a millionth of the element's size of it: nodes on the
        // mesh's edge stay in (the file's coordinates carry rounding).
        if (l1 >= -1e-6 && l2 >= -1e-6 && l1 + l2 <= 1.0 + 1e-6) {
          at[i + tx * j] = e;
          break;
        }
      }
    }
  return at;
}

std::unique_ptr<GriddedFlow> LoadMesh(const NcFile& f, const std::string& path, const Components& c,
                                      const std::vector<Dim>& dims, const NetcdfFlowOptions& o) {
  const std::string u = f.VarName(c.var[0]);
  if (dims.size() != 3 || dims[0].role != Role::kTime)
    f.Fail("variable '" + u + "' on a triangular mesh: must be over (time, siglay, nele)");
  for (int k = 1; k < 3; ++k)
    if (c.var[k] >= 0 && f.Dims(c.var[k]) != f.Dims(c.var[0]))
      f.Fail("variable '" + f.VarName(c.var[k]) + "' must have the same dimensions as '" + u + "'");
  const Mesh m = ReadMesh(f, dims[2], dims[1], o);
  const std::vector<double> times = ReadTimes(f, &dims[0], o);
  const std::size_t ft = times.size(), per_time = m.layers * m.elements;
  if (ft > kMaxValues / std::max<std::size_t>(per_time, 1))
    f.Fail("the mesh's values over " + std::to_string(ft) + " times: more than " + std::to_string(kMaxValues));
  std::vector<double> comp[3];
  for (int k = 0; k < 3; ++k)
    if (c.var[k] >= 0) comp[k] = ReadComponent(f, c.var[k], ft * per_time);
  // The regular grid: the nodes' extent at the elements' typical size.
  double n0 = 1e300, n1 = -1e300, e0 = 1e300, e1 = -1e300, area = 0.0;
  for (const Vector3& p : m.node) {
    n0 = std::min(n0, p[0]);
    n1 = std::max(n1, p[0]);
    e0 = std::min(e0, p[1]);
    e1 = std::max(e1, p[1]);
  }
  for (const auto& t : m.tri) {
    const Vector3 &a = m.node[t[0]], &b = m.node[t[1]], &cc = m.node[t[2]];
    area += 0.5 * std::abs((b[0] - a[0]) * (cc[1] - a[1]) - (cc[0] - a[0]) * (b[1] - a[1]));
  }
  double step = std::sqrt(std::max(area, 1e-6) / static_cast<double>(m.elements));
  step = std::max({step, (n1 - n0) / (kMaxResampled - 1), (e1 - e0) / (kMaxResampled - 1), 1e-3});
  GriddedFlow::Axis x{e0, step, 1 + static_cast<int>(std::floor((e1 - e0) / step + 1e-9))};
  GriddedFlow::Axis y{n0, step, 1 + static_cast<int>(std::floor((n1 - n0) / step + 1e-9))};
  const std::size_t tx = static_cast<std::size_t>(x.count), ty = static_cast<std::size_t>(y.count);
  // The depths: the sigma layers at the deepest element.
  std::size_t deepest = 0;
  for (std::size_t e = 1; e < m.elements; ++e)
    if (m.bottom[e] > m.bottom[deepest]) deepest = e;
  const std::vector<double> depths =
      KeptDepths({m.layer_depth.begin() + static_cast<std::ptrdiff_t>(deepest * m.layers),
                  m.layer_depth.begin() + static_cast<std::ptrdiff_t>((deepest + 1) * m.layers)});
  const std::size_t fz = depths.size();
  CheckResampled(f, tx, ty, fz, ft);
  const std::vector<std::size_t> element = LocateOnMesh(m, x, y);
  std::vector<Vector3> out(tx * ty * fz * ft, Vector3::Zero());
  std::vector<std::uint8_t> wet(tx * ty * fz, 0);
  for (std::size_t node = 0; node < tx * ty; ++node) {
    const std::size_t e = element[node];
    if (e == SIZE_MAX) continue;  // outside the mesh: land
    // The element's layers by depth.
    std::vector<std::pair<double, std::size_t>> prof;
    for (std::size_t k = 0; k < m.layers; ++k) prof.push_back({m.layer_depth[e * m.layers + k], k});
    std::sort(prof.begin(), prof.end());
    for (std::size_t z = 0; z < fz; ++z) {
      if (depths[z] > m.bottom[e]) continue;  // below its seabed
      std::size_t lo = 0;
      while (lo + 1 < prof.size() && prof[lo + 1].first <= depths[z]) ++lo;
      const std::size_t hi = std::min(lo + 1, prof.size() - 1);
      const double span = prof[hi].first - prof[lo].first;
      const double a = span > 0.0 ? std::clamp((depths[z] - prof[lo].first) / span, 0.0, 1.0) : 0.0;
      bool water = true;
      for (std::size_t t = 0; t < ft && water; ++t) {
        Vector3 v = Vector3::Zero();
        for (int k = 0; k < 3 && water; ++k) {
          if (comp[k].empty()) continue;
          const double v0 = comp[k][t * per_time + prof[lo].second * m.elements + e],
                       v1 = comp[k][t * per_time + prof[hi].second * m.elements + e];
          if (!std::isfinite(v0) || !std::isfinite(v1)) water = false;
          const double value = (1 - a) * v0 + a * v1;
          // NED: north = northward, east = eastward, down = -upward.
          if (k == 0) v[1] = value;
          if (k == 1) v[0] = value;
          if (k == 2) v[2] = -value;
        }
        out[node + tx * ty * (z + fz * t)] = water ? v : Vector3::Zero();
      }
      wet[node + tx * ty * z] = water ? 1 : 0;
    }
  }
  RequireWater(f, wet, "the mesh has");
  return std::make_unique<GriddedFlow>(x, y, depths, times, std::move(out), std::move(wet), path);
}

}  // namespace

double ParseUtcSeconds(const std::string& text, const std::string& field) {
  auto fail = [&]() -> double {
    throw InputError(field + " = '" + text + "': must be a UTC date YYYY-MM-DD[Thh:mm[:ss]][Z]");
  };
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, consumed = 0;
  double sec = 0.0;
  std::string rest = text;
  while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
  if (std::sscanf(rest.c_str(), "%d-%d-%d%n", &y, &mo, &d, &consumed) != 3) return fail();
  rest = rest.substr(static_cast<std::size_t>(consumed));
  if (!rest.empty() && (rest[0] == 'T' || rest[0] == ' ')) {
    std::string clock = rest.substr(1);
    while (!clock.empty() && clock.front() == ' ') clock.erase(0, 1);
    int n = 0;
    if (std::sscanf(clock.c_str(), "%d:%d%n", &h, &mi, &n) == 2) {
      rest = clock.substr(static_cast<std::size_t>(n));
      if (!rest.empty() && rest[0] == ':') {
        char* end = nullptr;
        sec = std::strtod(rest.c_str() + 1, &end);
        if (end == rest.c_str() + 1) return fail();
        rest = end;
      }
    } else if (!clock.empty() && clock != "Z" && clock != "UTC") {
      return fail();
    } else {
      rest = clock;
    }
  }
  while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
  if (!rest.empty() && rest != "Z" && rest != "UTC" && rest != "+00:00" && rest != "+0000" && rest != "00:00") return fail();
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 || !(sec >= 0.0 && sec < 61.0) ||
      y < 1 || y > 9999)
    return fail();
  // Days from 1970-01-01 in the proleptic Gregorian calendar (the civil
  // calendar's day count by eras of 400 years).
  const int yy = y - (mo <= 2 ? 1 : 0);
  const int era = (yy >= 0 ? yy : yy - 399) / 400;
  const int yoe = yy - era * 400;
  const int doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const double days = static_cast<double>(era) * 146097.0 + static_cast<double>(doe) - 719468.0;
  return days * 86400.0 + h * 3600.0 + mi * 60.0 + sec;
}

GriddedFlow::GriddedFlow(Axis x_east, Axis y_north, std::vector<double> depths_m, std::vector<double> times_s,
                         std::vector<Vector3> u_W, std::vector<std::uint8_t> wet, std::string source)
    : x_(x_east), y_(y_north), depths_(std::move(depths_m)), times_(std::move(times_s)), u_(std::move(u_W)),
      wet_(std::move(wet)), source_(std::move(source)) {
  const std::size_t plane = static_cast<std::size_t>(x_.count) * static_cast<std::size_t>(y_.count);
  AUVMAP_DEMAND(!depths_.empty() && !times_.empty());
  AUVMAP_DEMAND(u_.size() == plane * depths_.size() * times_.size());
  AUVMAP_DEMAND(wet_.size() == plane * depths_.size());
}

namespace {

void LocateEven(const GriddedFlow::Axis& a, double v, int& i0, double& f) {
  if (a.count == 1) {
    i0 = 0;
    f = 0.0;
    return;
  }
  const double s = std::clamp((v - a.first) / a.step, 0.0, static_cast<double>(a.count - 1));
  i0 = std::min(static_cast<int>(s), a.count - 2);
  f = s - i0;
}

void LocateList(const std::vector<double>& a, double v, int& i0, double& f) {
  if (a.size() == 1) {
    i0 = 0;
    f = 0.0;
    return;
  }
  const double s = FractionalIndex(a, v);
  i0 = std::min(static_cast<int>(s), static_cast<int>(a.size()) - 2);
  f = s - i0;
}

}  // namespace

Vector3 GriddedFlow::Velocity(const Vector3& p_W, double t_s) const {
  int ix, iy, iz, it;
  double fx, fy, fz, ft;
  LocateEven(x_, p_W[1], ix, fx);  // x is east
  LocateEven(y_, p_W[0], iy, fy);  // y is north
  LocateList(depths_, p_W[2], iz, fz);
  LocateList(times_, t_s, it, ft);
  const auto nx = static_cast<std::size_t>(x_.count), ny = static_cast<std::size_t>(y_.count), nz = depths_.size();
  Vector3 out = Vector3::Zero();
  for (int dt = 0; dt <= (times_.size() > 1 ? 1 : 0); ++dt)
    for (int dz = 0; dz <= (nz > 1 ? 1 : 0); ++dz)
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

bool GriddedFlow::IsWater(const Vector3& p_W) const {
  int ix, iy, iz;
  double fx, fy, fz;
  LocateEven(x_, p_W[1], ix, fx);
  LocateEven(y_, p_W[0], iy, fy);
  LocateList(depths_, p_W[2], iz, fz);
  const auto nx = static_cast<std::size_t>(x_.count), ny = static_cast<std::size_t>(y_.count);
  const std::size_t i = static_cast<std::size_t>(ix + (fx > 0.5 ? 1 : 0)), j = static_cast<std::size_t>(iy + (fy > 0.5 ? 1 : 0)),
                    k = static_cast<std::size_t>(iz + (fz > 0.5 ? 1 : 0));
  return wet_[i + nx * (j + ny * k)] != 0;
}

double GriddedFlow::WaterShare() const {
  std::size_t n = 0;
  for (std::uint8_t w : wet_) n += w;
  return static_cast<double>(n) / static_cast<double>(wet_.size());
}

std::string GriddedFlow::Describe() const {
  std::ostringstream os;
  os << "gridded flow from '" << source_ << "', " << x_.count << " x " << y_.count << " x " << depths_.size()
     << " nodes of " << x_.step << " m" << (times_.size() > 1 ? ", " + std::to_string(times_.size()) + " times" : std::string());
  const double water = WaterShare();
  if (water < 1.0) os << ", " << std::lround(100.0 * (1.0 - water)) << "% land";
  return os.str();
}

std::unique_ptr<GriddedFlow> LoadNetcdfFlow(const std::string& path, const NetcdfFlowOptions& options) {
  NcFile f(path);
  if (const auto roms = RomsNative(f)) return LoadRoms(f, path, *roms, options);
  {
    const Components c = FindComponents(f);
    if (const auto mesh = MeshDims(f, c.var[0])) return LoadMesh(f, path, c, *mesh, options);
  }
  const Layout l = ReadLayout(f);
  const Horizontal h(f, *l.y, *l.x, l.c.var[0], options);
  const Levels levels = ReadLevels(f, l.z);
  const std::vector<double> times = ReadTimes(f, l.t, options);

  const std::size_t fx = l.x->len, fy = l.y->len, fz = levels.depths_m.size(), ft = times.size();
  // Each axis is at most kMaxAxis, so checking the products in turn keeps
  // every one below 2^64.
  if (fx * fy > kMaxValues || fx * fy * fz > kMaxValues || fx * fy * fz * ft > kMaxValues)
    f.Fail("the grid of " + std::to_string(fx) + " x " + std::to_string(fy) + " x " + std::to_string(fz) + " x " +
           std::to_string(ft) + " points: must hold at most " + std::to_string(kMaxValues) + " values per component");
  const std::size_t n = fx * fy * fz * ft;
  std::vector<double> comp[3];
  for (int c = 0; c < 3; ++c)
    if (l.c.var[c] >= 0) comp[c] = ReadComponent(f, l.c.var[c], n);

  // The regular grid the flow is kept on, and each of its nodes' stencil
  // on the file's grid.
  GriddedFlow::Axis x, y;
  const bool identity = h.IsRegularMetric(x, y);
  if (!identity) h.Target(x, y);
  const auto tx = static_cast<std::size_t>(x.count), ty = static_cast<std::size_t>(y.count);
  CheckResampled(f, tx, ty, fz, ft);
  const std::vector<Stencil> stencil = Stencils(h, x, y, fx, fy, identity);

  // Resampled values: the weighted mean of the water nodes around each
  // node; land where less than half the weight is water.
  std::vector<Vector3> u(tx * ty * fz * ft, Vector3::Zero());
  std::vector<std::uint8_t> wet(tx * ty * fz, 1);
  for (std::size_t tt = 0; tt < ft; ++tt)
    for (std::size_t k = 0; k < fz; ++k) {
      const std::size_t src_plane = fx * fy * (levels.file_level[k] + fz * tt);
      for (std::size_t node = 0; node < tx * ty; ++node) {
        const Stencil& s = stencil[node];
        double water = 0.0;
        Vector3 sum = Vector3::Zero();
        for (int q = 0; q < 4; ++q) {
          if (s.weight[q] == 0.0) continue;
          const std::size_t at = src_plane + s.node[q];
          if (!std::isfinite(comp[0][at]) || !std::isfinite(comp[1][at]) || (!comp[2].empty() && !std::isfinite(comp[2][at])))
            continue;
          water += s.weight[q];
          // NED: north = northward, east = eastward, down = -upward.
          sum += s.weight[q] * Vector3(comp[1][at], comp[0][at], comp[2].empty() ? 0.0 : -comp[2][at]);
        }
        const bool is_water = water >= 0.5 - 1e-12;
        if (tt == 0) wet[node + tx * ty * k] = is_water ? 1 : 0;
        u[node + tx * ty * (k + fz * tt)] = is_water ? Vector3(sum / water) : Vector3::Zero();
      }
    }
  RequireWater(f, wet, "variables '" + f.VarName(l.c.var[0]) + "' and '" + f.VarName(l.c.var[1]) + "' have");
  return std::make_unique<GriddedFlow>(x, y, levels.depths_m, times, std::move(u), std::move(wet), path);
}

}  // namespace auvmap
