#pragma once
/// \file
/// A flow read from a NetCDF file as ocean models write it (CF
/// conventions): Copernicus Marine (CMEMS), HYCOM, ROMS (its own output on
/// s-levels and the staggered grid, or on depth levels), FVCOM's
/// triangular mesh, or a file of the mission's own local grid.
///
/// What is read:
/// - The velocity: the eastward and northward components (required) and
///   the upward one (optional; zero if absent), found by `standard_name`
///   first (`eastward_sea_water_velocity`, `northward_sea_water_velocity`,
///   `upward_sea_water_velocity`), else by the products' names: `uo`/`vo`/
///   `wo` (CMEMS), `water_u`/`water_v`/`water_w` (HYCOM), `u_eastward`/
///   `v_northward` (ROMS, rotated to east and north), `u`/`v`/`w`. Any
///   numeric type, in m/s (or cm/s), packed values unpacked with
///   `scale_factor` and `add_offset`.
/// - Its dimensions, in CF order: (time, depth, y, x), (depth, y, x) or
///   (time, y, x) (one level, the same at every depth).
/// - Horizontal coordinates: 1-D longitude and latitude (degrees_east,
///   degrees_north, or by standard_name; either direction; longitudes in
///   [-180, 180] or [0, 360]); 2-D longitude and latitude over the
///   velocity's last two dimensions (a curvilinear grid, named in its
///   `coordinates` attribute or by standard_name); or 1-D metric x (east)
///   and y (north) in metres of the mission's local frame. Longitudes and
///   latitudes are placed on the scenario's geodetic origin (GeographicLib's
///   local tangent plane); they need one.
/// - The vertical: a coordinate in metres, depth positive down or height
///   positive up (the `positive` attribute; without it height and altitude
///   by standard_name are up, anything else down), any spacing.
/// - Time: a CF axis "UNITS since DATE" (seconds, minutes, hours or days;
///   the standard, gregorian or proleptic_gregorian calendar), any spacing,
///   interpolated linearly; mission time 0 is `start_utc` on that axis, or
///   the file's first time. An axis in plain seconds is mission time.
/// - Land: values equal to `_FillValue` or `missing_value`, outside
///   `valid_min`/`valid_max`/`valid_range`, or NaN, mark nodes without water.
///
/// The file is resampled once onto a regular local grid (north, east) of
/// about its own finest spacing (the identity for a file of even metric
/// axes), bilinearly from the water nodes around each node; a node with
/// less than half its weight in water is land, where the velocity is zero.
/// Velocity is interpolated trilinearly (and linearly in time) and held at
/// the nearest edge value outside the grid. Immutable and thread safe.
///
/// FVCOM's mesh (`nv(three, nele)`, velocities over (time, siglay, nele)
/// at the elements' centroids, nodes' `lon`/`lat`, bathymetry `h`, sigma
/// layers `siglay(siglay, node)`): each element's velocity holds over it
/// (the model's control volume), its layers at -siglay h (the mean of its
/// nodes; the free surface left out), linear in depth between them; the
/// depths kept are the deepest element's layers; below an element's
/// bottom and outside the mesh is land.
///
/// ROMS's own output (`u` over (time, s_rho, eta_u, xi_u), `v` over (time,
/// s_rho, eta_v, xi_v), `h`, `s_rho`, `Cs_r`, `hc`, `Vtransform`, `angle`,
/// `mask_rho`, `lon_rho`/`lat_rho`): u and v averaged to the interior
/// rho-points and turned to east and north by `angle`, each column on its
/// own s-levels (Vtransform 1 or 2, the free surface left out), linear in
/// depth; the grid's edge, `mask_rho` 0 and below the bottom are land.
///
/// Refused, with a message naming the file, the variable and the rule:
/// other terrain-following levels, grid-relative `u`/`v` on a curvilinear
/// grid without ROMS's layout, other calendars, and every layout above
/// broken.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/local_frame.hpp"

namespace auvmap {

class GriddedFlow final : public FlowField {
 public:
  /// An evenly spaced horizontal axis.
  struct Axis {
    double first = 0.0;
    double step = 1.0;
    int count = 1;
  };
  /// u_W holds (north, east, down) per node, index x + nx * (y + ny * (z +
  /// nz * t)); wet one per horizontal node and level (index x + nx * (y +
  /// ny * z)), 0 for land. depths_m and times_s strictly increasing.
  GriddedFlow(Axis x_east, Axis y_north, std::vector<double> depths_m, std::vector<double> times_s,
              std::vector<Vector3> u_W, std::vector<std::uint8_t> wet, std::string source);

  Vector3 Velocity(const Vector3& p_W, double t_s) const override;
  bool IsTimeInvariant() const override { return times_.size() == 1; }
  std::string Describe() const override;

  /// Whether the node nearest p_W is water.
  bool IsWater(const Vector3& p_W) const override;
  /// The share of nodes that are water.
  double WaterShare() const;
  const Axis& x_east() const { return x_; }
  const Axis& y_north() const { return y_; }
  const std::vector<double>& depths_m() const { return depths_; }
  const std::vector<double>& times_s() const { return times_; }

 private:
  Axis x_, y_;
  std::vector<double> depths_, times_;
  std::vector<Vector3> u_;
  std::vector<std::uint8_t> wet_;
  std::string source_;
};

struct NetcdfFlowOptions {
  /// Where the mission's local frame lies on the Earth: needed for a file
  /// in longitude and latitude.
  std::optional<GeodeticOrigin> origin;
  /// Mission time 0 as UTC, "YYYY-MM-DDThh:mm:ssZ", on the file's CF time
  /// axis; empty: the file's first time.
  std::string start_utc;
  /// The scenario section that named the file, for messages ("flow" or
  /// "forecast.flow").
  std::string section = "flow";
};

/// Reads a flow file. \throws InputError with the file, the variable and
/// the rule when the file is unreadable or breaks the layout above.
std::unique_ptr<GriddedFlow> LoadNetcdfFlow(const std::string& path, const NetcdfFlowOptions& options = {});

/// Seconds since 1970-01-01 00:00:00 UTC of "YYYY-MM-DD[Thh:mm[:ss[.f]]][Z]"
/// (a space may stand for the T; "UTC" or "+00:00" for the Z), in the
/// proleptic Gregorian calendar. \throws InputError naming `field`.
double ParseUtcSeconds(const std::string& text, const std::string& field);

}  // namespace auvmap
