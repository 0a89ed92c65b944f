#include "auvmap/agent/vehicle_link.hpp"

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::agent {

using internal::FormatNumber;

CommandMode ParseCommandMode(const std::string& field, const std::string& value) {
  if (value == "actuators") return CommandMode::kActuators;
  if (value == "setpoints") return CommandMode::kSetpoints;
  throw InputError(field + " = " + value + ": must be actuators or setpoints");
}

const char* ToString(CommandMode m) { return m == CommandMode::kActuators ? "actuators" : "setpoints"; }

void GuardConfig::ValidateOrThrow() const {
  if (!(std::isfinite(link_timeout_s) && link_timeout_s > 0.0))
    throw InputError("--link-timeout-s = " + FormatNumber(link_timeout_s) + ": must be > 0");
  if (!(std::isfinite(nav_timeout_s) && nav_timeout_s > 0.0))
    throw InputError("--nav-timeout-s = " + FormatNumber(nav_timeout_s) + ": must be > 0");
}

std::optional<std::string> HoldReason(const GuardConfig& g, double now_s, const std::optional<FrontseatStatus>& fs,
                                      std::optional<double> nav_seen_s) {
  if (fs) {
    if (!fs->fault.empty()) return "frontseat fault: " + fs->fault;
    if (!fs->connected) return "frontseat link down";
    if (now_s - fs->heard_s > g.link_timeout_s)
      return "frontseat silent for " + FormatNumber(std::round((now_s - fs->heard_s) * 10) / 10) + " s (limit " +
             FormatNumber(g.link_timeout_s) + " s)";
    if (!fs->backseat_control) return "control held by the frontseat";
  }
  if (!nav_seen_s) return "no navigation yet";
  if (now_s - *nav_seen_s > g.nav_timeout_s)
    return "no navigation for " + FormatNumber(std::round((now_s - *nav_seen_s) * 10) / 10) + " s (limit " +
           FormatNumber(g.nav_timeout_s) + " s)";
  return std::nullopt;
}

Setpoints SetpointsAlongPath(const Vector3& p_W, double psi, const std::vector<Vector3>& path, double lookahead_m,
                             double speed_m_s, const AutopilotParams& limits, std::vector<std::string>* clamped) {
  Setpoints sp{psi, p_W.z(), speed_m_s};
  if (!path.empty()) {
    const Vector3* target = &path.back();
    for (const Vector3& q : path)
      if ((q - p_W).head<2>().norm() >= lookahead_m) {
        target = &q;
        break;
      }
    const Vector3 d = *target - p_W;
    if (d.head<2>().norm() > 1e-6) sp.heading_rad = std::atan2(d.y(), d.x());
    sp.depth_m = target->z();
  }
  return ClampSetpoints(sp, limits, clamped);
}

}  // namespace auvmap::agent
