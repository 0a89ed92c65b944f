#pragma once
/// \file
/// A flow loaded from a NetCDF file on a regular grid, as ocean models
/// export it.
///
/// Expected layout (CF conventions):
/// - velocity variables found by their `standard_name`:
///   `eastward_sea_water_velocity` and `northward_sea_water_velocity`
///   (required) and `upward_sea_water_velocity` (optional; zero if absent),
///   in m/s, all with the same dimensions (z, y, x) or (time, z, y, x);
/// - a coordinate variable per dimension (same name as the dimension), in
///   metres for x (east), y (north) and z, seconds of mission time for time;
///   z is depth (positive down) unless its `positive` attribute is "up";
///   every coordinate strictly increasing and evenly spaced (1e-6 relative);
/// - no NaN and no `_FillValue` inside the data (a mission area has water
///   everywhere).
/// Velocity is interpolated trilinearly (and linearly in time) and held at
/// the nearest edge value outside the grid. Immutable and thread safe.

#include <memory>
#include <string>
#include <vector>

#include "auvmap/common/flow_field.hpp"

namespace auvmap {

class GriddedFlow final : public FlowField {
 public:
  struct Axis {
    double first = 0.0;
    double step = 1.0;
    int count = 1;
  };
  /// u_W holds (north, east, down) per node, index x + nx * (y + ny * (z + nz * t)).
  GriddedFlow(Axis x_east, Axis y_north, Axis z_down, Axis time, std::vector<Vector3> u_W, std::string source);

  Vector3 Velocity(const Vector3& p_W, double t_s) const override;
  bool IsTimeInvariant() const override { return t_.count == 1; }
  std::string Describe() const override;

 private:
  Axis x_, y_, z_, t_;
  std::vector<Vector3> u_;
  std::string source_;
};

/// Reads a flow file. \throws InputError with the file, the variable and the
/// rule when the file is unreadable or breaks the layout above.
std::unique_ptr<GriddedFlow> LoadNetcdfFlow(const std::string& path);

}  // namespace auvmap
