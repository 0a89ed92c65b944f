#pragma once
/// \file
/// The agent's two sides toward its vehicle, as data. From the vehicle:
/// the clock, navigation with its covariance, sensor samples and, where the
/// vehicle has a frontseat, the frontseat's state (VehicleArrivals). To the
/// vehicle: a command, fin angles and rpm (actuator mode, the simulator's)
/// or heading, depth and speed (setpoint mode, a frontseat's autopilot).
/// A driver (agent/vehicle: sim, huxley) fills the one and carries out the
/// other; the core does not know which driver it runs.
///
/// The command guard holds commands back while the vehicle cannot take
/// them: the frontseat's link is down or silent, the frontseat holds
/// control, it reported a fault, or the navigation is stale. It says so
/// once when commands stop and once when they resume, with the reason.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::agent {

enum class CommandMode { kActuators, kSetpoints };
/// "actuators" or "setpoints". \throws InputError naming `field` otherwise.
CommandMode ParseCommandMode(const std::string& field, const std::string& value);
const char* ToString(CommandMode m);

/// What a frontseat said of itself (drivers that talk to one).
struct FrontseatStatus {
  bool connected = false;
  bool backseat_control = false;  ///< the frontseat takes the backseat's setpoints
  bool mission_running = false;
  double heard_s = -1e9;          ///< wall time of its latest sentence
  std::string fault;              ///< not empty: it shut the payload down, or the like
};

/// A fix from the payload computer's own GNSS receiver (through gpsd).
struct GnssReading {
  double time_of_day_s = 0.0;  ///< UTC
  double lat_deg = 0.0, lon_deg = 0.0;
  int mode = 0;                ///< 2: 2D fix, 3: 3D fix; below: no fix
  double sigma_m = std::nan("");  ///< the receiver's 1-sigma per axis; NaN: not reported
};

struct GuardConfig {
  double link_timeout_s = 3.0;  ///< a frontseat silent this long (wall s): no commands
  double nav_timeout_s = 3.0;   ///< no navigation for this long (wall s): no commands
  /// \throws InputError naming the option, the value and the rule.
  void ValidateOrThrow() const;
};

/// Why commands are held, or nullopt when they may go.
std::optional<std::string> HoldReason(const GuardConfig& g, double now_s, const std::optional<FrontseatStatus>& fs,
                                      std::optional<double> nav_seen_s);

/// Setpoints that fly a planned path: the heading toward the first point of
/// the path at least lookahead_m away horizontally (the last point when
/// none is), that point's depth, and the cruise speed; then held within the
/// vehicle's limits (`clamped` says which applied).
Setpoints SetpointsAlongPath(const Vector3& p_W, double psi, const std::vector<Vector3>& path, double lookahead_m,
                             double speed_m_s, const AutopilotParams& limits, std::vector<std::string>* clamped);

}  // namespace auvmap::agent
