#pragma once
/// \file
/// The vehicle's own autopilot, as its frontseat runs it: heading, depth and
/// speed setpoints become rudder, stern-plane and propeller commands. The
/// simulator's frontseat flies a vehicle in setpoint mode with it, and the
/// lawnmower's guidance steers through it.
///
///   heading: a PD on the rudder, delta_r = kp (psi_d - psi) - kd r (the
///            heading error wrapped to (-pi, pi]);
///   depth:   a pitch reference theta_d = -sat(kz (z_d - z), max_pitch) and
///            a PD on the stern planes, delta_s = kp (theta - theta_d) + kd q
///            (a positive stern-plane angle pitches the bow down);
///   speed:   the rpm that gives the speed through the water in still water
///            (speed is close to proportional to rpm), found once by
///            simulating the vehicle model.
/// Commands are clamped to the fins' and the propeller's limits; the model's
/// rate limits apply as they are flown. Setpoints are held within the
/// vehicle's limits by ClampSetpoints (the frontseat does so on receipt,
/// the agent before it sends).
///
/// Thread safety: const methods only after construction.

#include <string>
#include <vector>

#include "auvmap/common/vehicle_model.hpp"

namespace auvmap {

/// What the vehicle accepts as setpoints.
struct Setpoints {
  double heading_rad = 0.0;  ///< NED yaw: 0 north, clockwise
  double depth_m = 0.0;
  double speed_m_s = 0.0;    ///< through the water
};

/// Holds sp within the limits (heading wrapped to [0, 2 pi)); each limit
/// that applied is described in `clamped` (when not null), e.g.
/// "depth 140 m deeper than the maximum 100 m".
Setpoints ClampSetpoints(const Setpoints& sp, const AutopilotParams& limits, std::vector<std::string>* clamped);

/// The steady speed of a vehicle at max rpm in still water (simulated).
double SteadySpeedAtMaxRpm(const VehicleModel& model);
/// The rpm for a speed through the water, at most the maximum.
double CruiseRpm(const VehicleModel& model, double speed_m_s);
/// The steady turning circle's diameter at full rudder and the given rpm.
double TurningDiameter(const VehicleModel& model, double rpm);

class Autopilot {
 public:
  /// Gains and limits are the model's (its vehicle file's `autopilot`).
  /// \pre the model outlives the autopilot.
  explicit Autopilot(const VehicleModel& model);

  /// The command toward the setpoints from the attitude (roll, pitch, yaw),
  /// the body rates in nu and the depth. The setpoints are taken as given
  /// (ClampSetpoints first).
  ActuatorState Command(const Vector3& euler, const Vector6& nu, double depth_m, const Setpoints& sp) const;
  /// The rudder and stern-plane parts alone, with a given rpm.
  ActuatorState Steer(const Vector3& euler, const Vector6& nu, double depth_m, double heading_rad, double depth_sp_m,
                      double rpm) const;
  double RpmFor(double speed_m_s) const;
  const AutopilotParams& params() const { return model_.params().autopilot; }

 private:
  const VehicleModel& model_;
  double speed_at_max_rpm_ = 1.0;
};

}  // namespace auvmap
