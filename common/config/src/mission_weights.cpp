#include "auvmap/common/mission_weights.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/format.hpp"

namespace auvmap::mission {

bool Zone::Contains(double n, double e, double d) const {
  if (d < depth_min_m || d > depth_max_m || polygon.size() < 3) return false;
  bool inside = false;  // even-odd rule
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > e) != (b.y() > e) && n < (b.x() - a.x()) * (e - a.y()) / (b.y() - a.y()) + a.x()) inside = !inside;
  }
  return inside;
}

double Zone::BoundaryDistance(double n, double e) const {
  double best = 1e300;
  const Eigen::Vector2d p(n, e);
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d a = polygon[j], ab = polygon[i] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

std::optional<std::string> CheckWeights(const MissionWeights& w) {
  using internal::FormatNumber;
  const std::string who = "weights[revision " + std::to_string(w.revision) + "]";
  const std::pair<const char*, double> alphas[] = {
      {"alpha_info", w.alpha_info}, {"alpha_coll", w.alpha_coll}, {"alpha_zone", w.alpha_zone},
      {"alpha_comms", w.alpha_comms}};
  for (const auto& [name, v] : alphas)
    if (!std::isfinite(v) || v < 0.0) return who + "." + name + " = " + FormatNumber(v) + ": must be finite and >= 0";
  if (w.zones.size() > 16) return who + ".zones: " + std::to_string(w.zones.size()) + " entries: must be at most 16";
  for (std::size_t i = 0; i < w.zones.size(); ++i) {
    const Zone& z = w.zones[i];
    const std::string zw = who + ".zones[" + std::to_string(i) + "]";
    if (z.polygon.size() < 3 || z.polygon.size() > 32)
      return zw + ".polygon: " + std::to_string(z.polygon.size()) + " vertices: must be 3 to 32";
    for (std::size_t k = 0; k < z.polygon.size(); ++k)
      if (!z.polygon[k].allFinite()) return zw + ".polygon[" + std::to_string(k) + "]: must be finite";
    if (!std::isfinite(z.weight) || z.weight < 0.0)
      return zw + ".weight = " + FormatNumber(z.weight) + ": must be finite and >= 0";
    if (!std::isfinite(z.depth_min_m) || !std::isfinite(z.depth_max_m) || z.depth_min_m > z.depth_max_m)
      return zw + ".depth_min_m = " + FormatNumber(z.depth_min_m) + ": must be finite and <= depth_max_m (" +
             FormatNumber(z.depth_max_m) + ")";
  }
  return std::nullopt;
}

}  // namespace auvmap::mission
