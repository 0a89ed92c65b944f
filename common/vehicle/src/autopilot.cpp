#include "auvmap/common/autopilot.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/format.hpp"

namespace auvmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2.0 * kPi); }

}  // namespace

Setpoints ClampSetpoints(const Setpoints& sp, const AutopilotParams& p, std::vector<std::string>* clamped) {
  Setpoints out = sp;
  out.heading_rad = std::fmod(sp.heading_rad, 2.0 * kPi);
  if (out.heading_rad < 0.0) out.heading_rad += 2.0 * kPi;
  auto note = [&](const std::string& what) {
    if (clamped) clamped->push_back(what);
  };
  using internal::FormatNumber;
  if (sp.depth_m > p.max_depth_m) {
    note("depth " + FormatNumber(sp.depth_m) + " m deeper than the maximum " + FormatNumber(p.max_depth_m) + " m");
    out.depth_m = p.max_depth_m;
  } else if (sp.depth_m < p.min_depth_m) {
    note("depth " + FormatNumber(sp.depth_m) + " m shallower than the minimum " + FormatNumber(p.min_depth_m) + " m");
    out.depth_m = p.min_depth_m;
  }
  if (sp.speed_m_s > p.max_speed_m_s) {
    note("speed " + FormatNumber(sp.speed_m_s) + " m/s above the maximum " + FormatNumber(p.max_speed_m_s) + " m/s");
    out.speed_m_s = p.max_speed_m_s;
  } else if (sp.speed_m_s < p.min_speed_m_s) {
    note("speed " + FormatNumber(sp.speed_m_s) + " m/s below the minimum " + FormatNumber(p.min_speed_m_s) + " m/s");
    out.speed_m_s = p.min_speed_m_s;
  }
  return out;
}

double TurningDiameter(const VehicleModel& model, double rpm) {
  VehicleState s;
  s.eta[2] = 50.0;
  const ActuatorState turn{model.params().rudder.max_angle_rad, 0.0, rpm};
  for (int k = 0; k < 6000; ++k) model.Step(s, turn, Vector3::Zero(), 0.02, Integrator::kRk4);
  const double r = std::abs(s.nu[5]);
  return r > 1e-6 ? 2.0 * s.nu.head<2>().norm() / r : 1e9;
}

double SteadySpeedAtMaxRpm(const VehicleModel& model) {
  VehicleState s;
  s.eta[2] = 50.0;
  const ActuatorState full{0.0, 0.0, model.params().propeller.max_rpm};
  for (int k = 0; k < 4000; ++k) model.Step(s, full, Vector3::Zero(), 0.02, Integrator::kRk4);
  return s.nu.head<3>().norm();
}

double CruiseRpm(const VehicleModel& model, double speed) {
  const double max_rpm = model.params().propeller.max_rpm;
  return std::min(max_rpm, max_rpm * speed / SteadySpeedAtMaxRpm(model));
}

Autopilot::Autopilot(const VehicleModel& model) : model_(model), speed_at_max_rpm_(SteadySpeedAtMaxRpm(model)) {}

double Autopilot::RpmFor(double speed) const {
  const double max_rpm = model_.params().propeller.max_rpm;
  return std::min(max_rpm, max_rpm * speed / speed_at_max_rpm_);
}

ActuatorState Autopilot::Steer(const Vector3& euler, const Vector6& nu, double depth_m, double heading_rad,
                               double depth_sp_m, double rpm) const {
  const AutopilotParams& g = params();
  const double psi = euler[2], theta = euler[1];
  ActuatorState c;
  c.rudder_rad = g.kp_heading * Wrap(heading_rad - psi) - g.kd_heading * nu[5];
  const double theta_d = -std::clamp(g.kz * (depth_sp_m - depth_m), -g.max_pitch_rad, g.max_pitch_rad);
  c.stern_rad = g.kp_pitch * (theta - theta_d) + g.kd_pitch * nu[4];
  c.rpm = rpm;
  return model_.Clamp(c);
}

ActuatorState Autopilot::Command(const Vector3& euler, const Vector6& nu, double depth_m, const Setpoints& sp) const {
  return Steer(euler, nu, depth_m, sp.heading_rad, sp.depth_m, RpmFor(sp.speed_m_s));
}

}  // namespace auvmap
