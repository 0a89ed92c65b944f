#pragma once
/// \file
/// The planners' run-time weights (PAPER.md eq. 15, "runtime-alterable")
/// and the operator's zones: areas of high interest and forbidden zones,
/// each a polygon in the horizontal plane (north, east in m) over a depth
/// band. They come from the scenario at start and from the MissionWeights
/// topic while running; a newer revision replaces the whole set.
///
/// Checks (each failure names the field, the value and the rule): weights
/// finite and >= 0, at most 16 zones, each with 3 to 32 finite vertices,
/// a finite weight >= 0 and depth_min <= depth_max.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace auvmap::mission {

struct Zone {
  enum class Kind { kHighInterest, kForbidden };
  Kind kind = Kind::kHighInterest;
  double weight = 1.0;
  double depth_min_m = 0.0, depth_max_m = 1e4;
  std::vector<Eigen::Vector2d> polygon;  ///< (north, east), m

  /// Whether a point (north, east, down) lies in the zone.
  bool Contains(double north, double east, double down) const;
  /// Distance from a horizontal point to the polygon's boundary, m.
  double BoundaryDistance(double north, double east) const;
};

struct MissionWeights {
  std::uint64_t revision = 0;
  double alpha_info = 1.0;
  double alpha_coll = 10.0;
  double alpha_zone = 1.0;
  double alpha_comms = 0.0;  ///< the communication-range layer (PlannerConfig::alpha_comms)
  std::vector<Zone> zones;
};

/// nullopt when the weights are acceptable, else why not.
std::optional<std::string> CheckWeights(const MissionWeights& w);

}  // namespace auvmap::mission
