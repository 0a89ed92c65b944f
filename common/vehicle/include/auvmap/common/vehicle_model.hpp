#pragma once
/// \file
/// The 6-DOF vehicle model (PAPER.md eq. 6) after Fossen (2021):
///
///     eta_dot = J(eta) nu
///     M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau + tau_lift/drag + tau_crossflow
///
/// eta = [x y z phi theta psi] in the world NED frame (z down, zyx Euler
/// angles), nu = [u v w p q r] in body axes (x forward, y starboard, z down)
/// about the body origin CO. nu_r = nu - nu_c is the velocity relative to
/// the water; the ocean current (given in the world frame at the vehicle's
/// position, steady over a step) enters only through nu_r, and
/// nu_c_dot = -omega x v_c (a current fixed in the world turns in the body).
///
/// M = M_RB + M_A: rigid body of the displaced prolate spheroid moved to CO
/// by H(r_bg), added mass from Lamb's k-factors. C = C_RB + C_A from M
/// (Fossen's m2c), with the entries of C_A that couple pitch to surge and
/// heave and the Munk moment in yaw zeroed as in the reference model (only
/// linear rotational damping is modelled). D: linear damping from time
/// constants and damping ratios, the surge and sway terms fading as
/// exp(-k U_r) where quadratic drag takes over. Hull lift
/// and drag against the angle of attack, cross-flow drag by strip theory
/// (sway and yaw), restoring forces g(eta) from weight and buoyancy.
/// Control forces: rudder (sway force, yaw moment) and stern planes (heave
/// force, pitch moment), each with its induced drag; propeller thrust and
/// roll torque from a linear K_T(J), K_Q(J) in the advance ratio. The fin
/// moments are r x F: N = x_r Y_r, M = -x_s Z_s; a positive stern-plane angle
/// lifts the tail and pitches the bow down.
///
/// Actuators: commands are clamped to their hard limits (eq. 9); the actual
/// value follows a first-order lag whose rate is clamped to the rate limit
/// (eq. 10).
///
/// Integration: semi-implicit Euler as in Fossen's reference code (actuators
/// and nu by forward Euler, then eta with the new nu), or classical RK4 over
/// eta, nu and the actuators together (the default: fourth order, and the
/// one to use at steps above about 0.05 s).

#include <string>

#include <Eigen/Core>

#include "auvmap/common/frames.hpp"

namespace auvmap {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct FinParams {
  double lift_coefficient = 0.0;
  double area_m2 = 0.0;
  double x_m = 0.0;            ///< position along the body x axis
  double max_angle_rad = 0.0;  ///< hard limit (eq. 9)
  double max_rate_rad_s = 0.0; ///< rate limit (eq. 10)
  double time_constant_s = 1.0;
};

struct PropellerParams {
  double diameter_m = 0.14;
  double thrust_deduction = 0.1;
  double wake_fraction = 0.056;
  double kt_at_zero_advance = 0.0, kq_at_zero_advance = 0.0;
  double kt_at_max_advance = 0.0, kq_at_max_advance = 0.0;
  double max_advance_ratio = 1.0;
  double roll_moment_scale = 1.0;
  double max_rpm = 0.0;
  double max_rate_rpm_s = 0.0;
  double time_constant_s = 1.0;
};

/// Every parameter of a vehicle, as read from its YAML file.
/// The vehicle's autopilot (see autopilot.hpp): its gains, and the limits
/// within which it takes setpoints.
struct AutopilotParams {
  double kp_heading = 1.0;     ///< rudder per rad of heading error
  double kd_heading = 2.0;     ///< rudder per rad/s of yaw rate
  double kz = 0.2;             ///< pitch reference per m of depth error, rad/m
  double max_pitch_rad = 0.3;  ///< the pitch reference's limit
  double kp_pitch = 2.0;       ///< stern plane per rad of pitch error
  double kd_pitch = 1.0;       ///< stern plane per rad/s of pitch rate
  double min_depth_m = 0.5, max_depth_m = 100.0;    ///< depth setpoints
  double min_speed_m_s = 0.5, max_speed_m_s = 2.5;  ///< speed setpoints, through the water
};

struct VehicleParams {
  std::string name;
  double length_m = 0.0, diameter_m = 0.0;
  double water_density_kg_m3 = 1026.0, gravity_m_s2 = 9.81;
  Vector3 cg_m = Vector3::Zero(), cb_m = Vector3::Zero();
  double buoyancy_to_weight = 1.0;
  double roll_added_inertia_ratio = 0.3;
  double drag_coefficient = 0.42;
  double wetted_area_fraction = 0.7;
  double oswald_efficiency = 0.7;
  double crossflow_drag_2d = 1.2;
  double surge_time_constant_s = 20, sway_time_constant_s = 20, heave_time_constant_s = 20;
  double roll_damping_ratio = 0.3, pitch_damping_ratio = 0.8, yaw_time_constant_s = 5;
  double low_speed_decay_s_per_m = 3;
  FinParams rudder, stern_plane;
  PropellerParams propeller;
  AutopilotParams autopilot;
};

/// Parses a vehicle file. \throws InputError naming the field, the value and
/// the rule (unknown keys included); `origin` names the text in messages.
VehicleParams ParseVehicle(const std::string& yaml_text, const std::string& origin);
// Reading a vehicle file is the I/O library's (config_files.hpp).

struct ActuatorState {
  double rudder_rad = 0.0;
  double stern_rad = 0.0;
  double rpm = 0.0;
};

struct VehicleState {
  Vector6 eta = Vector6::Zero();  ///< x y z (NED, m), phi theta psi (rad)
  Vector6 nu = Vector6::Zero();   ///< u v w (m/s), p q r (rad/s), body axes
  ActuatorState actuators;        ///< actual (lagged) actuator values
};

enum class Integrator { kSemiImplicitEuler, kRk4 };

/// Rotation body -> world for zyx Euler angles.
Matrix3 RotationZyx(double phi, double theta, double psi);
/// eta_dot = J(eta) nu. Singular at theta = +-90 deg (not reached by a
/// stable hull; the attitude rate is then limited, not infinite).
Vector6 Kinematics(const Vector6& eta, const Vector6& nu);

class VehicleModel {
 public:
  /// \throws InputError when the parameters are not physical.
  explicit VehicleModel(const VehicleParams& params);

  const VehicleParams& params() const { return p_; }
  double mass_kg() const { return mass_; }
  const Matrix6& mass_matrix() const { return m_; }
  const Matrix6& rigid_body_mass() const { return m_rb_; }
  const Matrix6& added_mass() const { return m_a_; }

  /// nu_dot for the state and the actual actuators in a current given in
  /// the world frame (m/s).
  Vector6 Acceleration(const Vector6& eta, const Vector6& nu, const ActuatorState& actual,
                       const Vector3& current_W) const;
  /// A command clamped to the hard limits.
  ActuatorState Clamp(const ActuatorState& command) const;
  /// Lag rates toward a command, clamped to the rate limits.
  ActuatorState ActuatorRate(const ActuatorState& actual, const ActuatorState& command) const;
  /// Advances the state by dt with the command held.
  void Step(VehicleState& s, const ActuatorState& command, const Vector3& current_W, double dt_s,
            Integrator integrator) const;

 private:
  VehicleParams p_;
  double mass_ = 0.0, weight_ = 0.0, buoyancy_ = 0.0, area_ = 0.0, cd0_ = 0.0;
  Matrix6 m_rb_, m_a_, m_, m_inv_;
  Vector6 d_lin_;  // linear damping diagonal before the speed fade
};

}  // namespace auvmap
