#include "auvmap/common/vehicle_model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/yaml_reader.hpp"

namespace auvmap {
namespace {

using yaml::Require;
using yaml::Section;

constexpr double kPi = 3.14159265358979323846;

Matrix3 Skew(const Vector3& a) {
  Matrix3 s;
  s << 0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0;
  return s;
}

// Coriolis-centripetal matrix of a mass matrix (Fossen 2021, eq. 3.46 form).
Matrix6 CoriolisOf(const Matrix6& m_in, const Vector6& nu) {
  const Matrix6 m = 0.5 * (m_in + m_in.transpose());
  const Vector3 a = m.topLeftCorner<3, 3>() * nu.head<3>() + m.topRightCorner<3, 3>() * nu.tail<3>();
  const Vector3 b = m.bottomLeftCorner<3, 3>() * nu.head<3>() + m.bottomRightCorner<3, 3>() * nu.tail<3>();
  Matrix6 c = Matrix6::Zero();
  c.topRightCorner<3, 3>() = -Skew(a);
  c.bottomLeftCorner<3, 3>() = -Skew(a);
  c.bottomRightCorner<3, 3>() = -Skew(b);
  return c;
}

void ReadFin(Section s, FinParams& f) {
  f.lift_coefficient = s.Positive("lift_coefficient", f.lift_coefficient);
  f.area_m2 = s.Positive("area_m2", f.area_m2);
  f.x_m = s.Number("x_m", f.x_m);
  f.max_angle_rad = s.Positive("max_angle_rad", f.max_angle_rad);
  Require(f.max_angle_rad <= kPi / 2, s.P("max_angle_rad"), f.max_angle_rad, "must be <= pi/2");
  f.max_rate_rad_s = s.Positive("max_rate_rad_s", f.max_rate_rad_s);
  f.time_constant_s = s.Positive("time_constant_s", f.time_constant_s);
  s.Done();
}

void ReadAutopilot(Section s, AutopilotParams& a) {
  a.kp_heading = s.Positive("kp_heading", a.kp_heading);
  a.kd_heading = s.NonNegative("kd_heading", a.kd_heading);
  a.kz = s.Positive("kz", a.kz);
  a.max_pitch_rad = s.Positive("max_pitch_rad", a.max_pitch_rad);
  Require(a.max_pitch_rad <= kPi / 2, s.P("max_pitch_rad"), a.max_pitch_rad, "must be <= pi/2");
  a.kp_pitch = s.Positive("kp_pitch", a.kp_pitch);
  a.kd_pitch = s.NonNegative("kd_pitch", a.kd_pitch);
  a.min_depth_m = s.NonNegative("min_depth_m", a.min_depth_m);
  a.max_depth_m = s.Positive("max_depth_m", a.max_depth_m);
  Require(a.max_depth_m > a.min_depth_m, s.P("max_depth_m"), a.max_depth_m, "must be > autopilot.min_depth_m");
  a.min_speed_m_s = s.NonNegative("min_speed_m_s", a.min_speed_m_s);
  a.max_speed_m_s = s.Positive("max_speed_m_s", a.max_speed_m_s);
  Require(a.max_speed_m_s > a.min_speed_m_s, s.P("max_speed_m_s"), a.max_speed_m_s,
          "must be > autopilot.min_speed_m_s");
  s.Done();
}

}  // namespace

VehicleParams ParseVehicle(const std::string& text, const std::string& origin) {
  const YAML::Node root = yaml::LoadYaml(text, origin);
  VehicleParams v;
  Section top(root, "", "vehicle");
  v.name = top.String("name", "");
  if (v.name.empty()) throw InputError("name: must be a non-empty string");
  {
    Section h = top.Sub("hull");
    v.length_m = h.Positive("length_m", v.length_m);
    v.diameter_m = h.Positive("diameter_m", v.diameter_m);
    Require(v.diameter_m < v.length_m, h.P("diameter_m"), v.diameter_m, "must be < hull.length_m (a slender hull)");
    v.water_density_kg_m3 = h.Positive("water_density_kg_m3", v.water_density_kg_m3);
    v.gravity_m_s2 = h.Positive("gravity_m_s2", v.gravity_m_s2);
    v.cg_m = h.Vec3("cg_m", v.cg_m);
    v.cb_m = h.Vec3("cb_m", v.cb_m);
    Require(v.cg_m[2] > v.cb_m[2], h.P("cg_m") + "[2]", v.cg_m[2],
            "must be > hull.cb_m[2] (gravity below buoyancy, or roll and pitch are unstable)");
    v.buoyancy_to_weight = h.Positive("buoyancy_to_weight", v.buoyancy_to_weight);
    v.roll_added_inertia_ratio = h.NonNegative("roll_added_inertia_ratio", v.roll_added_inertia_ratio);
    v.drag_coefficient = h.Positive("drag_coefficient", v.drag_coefficient);
    v.wetted_area_fraction = h.Positive("wetted_area_fraction", v.wetted_area_fraction);
    Require(v.wetted_area_fraction <= 1.0, h.P("wetted_area_fraction"), v.wetted_area_fraction, "must be <= 1");
    v.oswald_efficiency = h.Positive("oswald_efficiency", v.oswald_efficiency);
    Require(v.oswald_efficiency <= 1.0, h.P("oswald_efficiency"), v.oswald_efficiency, "must be <= 1");
    v.crossflow_drag_2d = h.Positive("crossflow_drag_2d", v.crossflow_drag_2d);
    h.Done();
  }
  {
    Section d = top.Sub("damping");
    v.surge_time_constant_s = d.Positive("surge_time_constant_s", v.surge_time_constant_s);
    v.sway_time_constant_s = d.Positive("sway_time_constant_s", v.sway_time_constant_s);
    v.heave_time_constant_s = d.Positive("heave_time_constant_s", v.heave_time_constant_s);
    v.roll_damping_ratio = d.Positive("roll_damping_ratio", v.roll_damping_ratio);
    v.pitch_damping_ratio = d.Positive("pitch_damping_ratio", v.pitch_damping_ratio);
    v.yaw_time_constant_s = d.Positive("yaw_time_constant_s", v.yaw_time_constant_s);
    v.low_speed_decay_s_per_m = d.NonNegative("low_speed_decay_s_per_m", v.low_speed_decay_s_per_m);
    d.Done();
  }
  ReadFin(top.Sub("rudder"), v.rudder);
  ReadFin(top.Sub("stern_plane"), v.stern_plane);
  {
    Section p = top.Sub("propeller");
    PropellerParams& q = v.propeller;
    q.diameter_m = p.Positive("diameter_m", q.diameter_m);
    q.thrust_deduction = p.Number("thrust_deduction", q.thrust_deduction);
    Require(q.thrust_deduction >= 0.0 && q.thrust_deduction < 1.0, p.P("thrust_deduction"), q.thrust_deduction, "must be in [0, 1)");
    q.wake_fraction = p.Number("wake_fraction", q.wake_fraction);
    Require(q.wake_fraction >= 0.0 && q.wake_fraction < 1.0, p.P("wake_fraction"), q.wake_fraction, "must be in [0, 1)");
    q.kt_at_zero_advance = p.Positive("kt_at_zero_advance", q.kt_at_zero_advance);
    q.kq_at_zero_advance = p.Positive("kq_at_zero_advance", q.kq_at_zero_advance);
    q.kt_at_max_advance = p.Positive("kt_at_max_advance", q.kt_at_max_advance);
    q.kq_at_max_advance = p.Positive("kq_at_max_advance", q.kq_at_max_advance);
    Require(q.kt_at_max_advance < q.kt_at_zero_advance, p.P("kt_at_max_advance"), q.kt_at_max_advance,
            "must be < propeller.kt_at_zero_advance (thrust falls with advance)");
    q.max_advance_ratio = p.Positive("max_advance_ratio", q.max_advance_ratio);
    q.roll_moment_scale = p.Number("roll_moment_scale", q.roll_moment_scale);
    Require(q.roll_moment_scale >= 0.0 && q.roll_moment_scale <= 1.0, p.P("roll_moment_scale"), q.roll_moment_scale, "must be in [0, 1]");
    q.max_rpm = p.Positive("max_rpm", q.max_rpm);
    q.max_rate_rpm_s = p.Positive("max_rate_rpm_s", q.max_rate_rpm_s);
    q.time_constant_s = p.Positive("time_constant_s", q.time_constant_s);
    p.Done();
  }
  if (top.Has("autopilot")) ReadAutopilot(top.Sub("autopilot"), v.autopilot);
  top.Done();
  return v;
}

Matrix3 RotationZyx(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  Matrix3 r;
  r << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
      sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
      -st, ct * sf, ct * cf;
  return r;
}

Vector6 Kinematics(const Vector6& eta, const Vector6& nu) {
  const double phi = eta[3], theta = eta[4];
  const double cf = std::cos(phi), sf = std::sin(phi), st = std::sin(theta);
  double ct = std::cos(theta);
  if (std::abs(ct) < 1e-6) ct = std::copysign(1e-6, ct);
  Matrix3 t;
  t << 1, sf * st / ct, cf * st / ct, 0, cf, -sf, 0, sf / ct, cf / ct;
  Vector6 d;
  d.head<3>() = RotationZyx(phi, theta, eta[5]) * nu.head<3>();
  d.tail<3>() = t * nu.tail<3>();
  return d;
}

VehicleModel::VehicleModel(const VehicleParams& p) : p_(p) {
  const double rho = p_.water_density_kg_m3;
  const double a = p_.length_m / 2, b = p_.diameter_m / 2;
  mass_ = 4.0 / 3.0 * kPi * rho * a * b * b;  // the displaced prolate spheroid
  weight_ = mass_ * p_.gravity_m_s2;
  buoyancy_ = weight_ * p_.buoyancy_to_weight;
  area_ = p_.wetted_area_fraction * p_.length_m * p_.diameter_m;
  cd0_ = p_.drag_coefficient * kPi * b * b / area_;  // Cd on the frontal area, referred to S

  const double ix = 0.4 * mass_ * b * b, iy = 0.2 * mass_ * (a * a + b * b), iz = iy;
  Matrix6 m_cg = Matrix6::Zero();
  m_cg.diagonal() << mass_, mass_, mass_, ix, iy, iz;
  Matrix6 h = Matrix6::Identity();
  h.topRightCorner<3, 3>() = Skew(p_.cg_m).transpose();
  m_rb_ = h.transpose() * m_cg * h;

  // Lamb's k-factors of a prolate spheroid.
  const double e = std::sqrt(1 - (b / a) * (b / a));
  const double log_term = std::log((1 + e) / (1 - e));
  const double alpha0 = 2 * (1 - e * e) / (e * e * e) * (0.5 * log_term - e);
  const double beta0 = 1 / (e * e) - (1 - e * e) / (2 * e * e * e) * log_term;
  const double k1 = alpha0 / (2 - alpha0), k2 = beta0 / (2 - beta0);
  const double kp = std::pow(e, 4) * (beta0 - alpha0) / ((2 - e * e) * (2 * e * e - (2 - e * e) * (beta0 - alpha0)));
  m_a_ = Matrix6::Zero();
  m_a_.diagonal() << mass_ * k1, mass_ * k2, mass_ * k2, p_.roll_added_inertia_ratio * ix, kp * iy, kp * iy;
  m_ = m_rb_ + m_a_;
  m_inv_ = m_.inverse();

  const double gm = p_.cg_m[2] - p_.cb_m[2];
  const double w_roll = std::sqrt(weight_ * gm / m_(3, 3)), w_pitch = std::sqrt(weight_ * gm / m_(4, 4));
  d_lin_ << m_(0, 0) / p_.surge_time_constant_s, m_(1, 1) / p_.sway_time_constant_s, m_(2, 2) / p_.heave_time_constant_s,
      m_(3, 3) * 2 * p_.roll_damping_ratio * w_roll, m_(4, 4) * 2 * p_.pitch_damping_ratio * w_pitch,
      m_(5, 5) / p_.yaw_time_constant_s;
}

Vector6 VehicleModel::Acceleration(const Vector6& eta, const Vector6& nu, const ActuatorState& act,
                                   const Vector3& current_W) const {
  const double rho = p_.water_density_kg_m3;
  const Matrix3 r = RotationZyx(eta[3], eta[4], eta[5]);
  const Vector3 vc_b = r.transpose() * current_W;
  const Vector3 omega = nu.tail<3>();
  Vector6 nu_c = Vector6::Zero();
  nu_c.head<3>() = vc_b;
  Vector6 nu_c_dot = Vector6::Zero();
  nu_c_dot.head<3>() = -omega.cross(vc_b);
  const Vector6 nu_r = nu - nu_c;
  const double u_r = nu_r[0], v_r = nu_r[1], w_r = nu_r[2];
  const double speed_r = nu_r.head<3>().norm();
  const double alpha = std::atan2(w_r, u_r);

  // Propeller: K_T and K_Q linear in the advance ratio J = Va / (n D).
  const PropellerParams& pr = p_.propeller;
  const double n = std::clamp(act.rpm, -pr.max_rpm, pr.max_rpm) / 60.0;
  const double va = (1 - pr.wake_fraction) * speed_r;
  const double d = pr.diameter_m;
  double x_prop = 0.0, k_prop = 0.0;
  if (n > 0) {
    x_prop = rho * std::pow(d, 4) *
             (pr.kt_at_zero_advance * n * n +
              (pr.kt_at_max_advance - pr.kt_at_zero_advance) / pr.max_advance_ratio * (va / d) * n);
    k_prop = rho * std::pow(d, 5) *
             (pr.kq_at_zero_advance * n * n +
              (pr.kq_at_max_advance - pr.kq_at_zero_advance) / pr.max_advance_ratio * (va / d) * n);
  } else {  // astern: the bollard coefficients
    x_prop = rho * std::pow(d, 4) * pr.kt_at_zero_advance * std::abs(n) * n;
    k_prop = rho * std::pow(d, 5) * pr.kq_at_zero_advance * std::abs(n) * n;
  }
  k_prop *= pr.roll_moment_scale;

  Matrix6 c_a = CoriolisOf(m_a_, nu_r);
  // As in the reference model: the added-mass Coriolis terms that couple
  // pitch with surge and heave and the Munk moment in yaw are left out (they
  // destabilise a model without quadratic rotational damping).
  c_a(4, 0) = c_a(0, 4) = c_a(4, 2) = c_a(2, 4) = 0.0;
  c_a(5, 0) = c_a(0, 5) = c_a(5, 1) = c_a(1, 5) = 0.0;
  const Matrix6 c = CoriolisOf(m_rb_, nu_r) + c_a;
  Vector6 dl = d_lin_;
  const double fade = std::exp(-p_.low_speed_decay_s_per_m * speed_r);
  dl[0] *= fade;
  dl[1] *= fade;

  // Hull lift and drag (a low-aspect-ratio wing of span D and area S).
  const double ar = p_.diameter_m * p_.diameter_m / area_;
  const double cl_alpha = kPi * ar / (1 + std::sqrt(1 + (ar / 2) * (ar / 2)));
  const double cl = cl_alpha * alpha;
  const double cd = cd0_ + cl * cl / (kPi * p_.oswald_efficiency * ar);
  const double q_dyn = 0.5 * rho * speed_r * speed_r * area_;
  Vector6 tau_hull = Vector6::Zero();
  tau_hull[0] = -std::cos(alpha) * q_dyn * cd + std::sin(alpha) * q_dyn * cl;
  tau_hull[2] = -std::sin(alpha) * q_dyn * cd - std::cos(alpha) * q_dyn * cl;

  // Cross-flow drag in sway and yaw by strip theory: as in the reference
  // model, 21 stations from stern to bow, each standing for L / 20.
  constexpr int kStrips = 20;
  const double dx = p_.length_m / kStrips, k_cf = 0.5 * rho * p_.diameter_m * p_.crossflow_drag_2d * dx;
  for (int i = 0; i <= kStrips; ++i) {
    const double x = -p_.length_m / 2 + i * dx;
    const double vl = v_r + x * nu_r[5];
    tau_hull[1] -= k_cf * std::abs(vl) * vl;
    tau_hull[5] -= k_cf * x * std::abs(vl) * vl;
  }

  // Restoring forces about CO.
  const double st = std::sin(eta[4]), ct = std::cos(eta[4]), sf = std::sin(eta[3]), cf = std::cos(eta[3]);
  const double wb = weight_ - buoyancy_;
  const Vector3 mom = weight_ * p_.cg_m - buoyancy_ * p_.cb_m;
  Vector6 g;
  g << wb * st, -wb * ct * sf, -wb * ct * cf, -mom[1] * ct * cf + mom[2] * ct * sf, mom[2] * st + mom[0] * ct * cf,
      -mom[0] * ct * sf - mom[1] * st;

  // Fins: force on the fin, its induced drag, the moment r x F about CO.
  const FinParams& fr = p_.rudder;
  const FinParams& fs = p_.stern_plane;
  const double dr = std::clamp(act.rudder_rad, -fr.max_angle_rad, fr.max_angle_rad);
  const double ds = std::clamp(act.stern_rad, -fs.max_angle_rad, fs.max_angle_rad);
  const double uh2 = u_r * u_r + v_r * v_r, uv2 = u_r * u_r + w_r * w_r;
  const double kr = 0.5 * rho * uh2 * fr.area_m2 * fr.lift_coefficient;
  const double ks = 0.5 * rho * uv2 * fs.area_m2 * fs.lift_coefficient;
  const double y_r = -kr * dr, z_s = -ks * ds;
  Vector6 tau;
  tau << (1 - pr.thrust_deduction) * x_prop - kr * dr * dr - ks * ds * ds, y_r, z_s, k_prop, -fs.x_m * z_s, fr.x_m * y_r;

  const Vector6 sum = tau + tau_hull - c * nu_r - dl.cwiseProduct(nu_r) - g;
  return nu_c_dot + m_inv_ * sum;
}

ActuatorState VehicleModel::Clamp(const ActuatorState& c) const {
  return ActuatorState{std::clamp(c.rudder_rad, -p_.rudder.max_angle_rad, p_.rudder.max_angle_rad),
                       std::clamp(c.stern_rad, -p_.stern_plane.max_angle_rad, p_.stern_plane.max_angle_rad),
                       std::clamp(c.rpm, -p_.propeller.max_rpm, p_.propeller.max_rpm)};
}

ActuatorState VehicleModel::ActuatorRate(const ActuatorState& actual, const ActuatorState& command) const {
  const ActuatorState c = Clamp(command);
  auto rate = [](double target, double now, double tau, double max_rate) {
    return std::clamp((target - now) / tau, -max_rate, max_rate);
  };
  return ActuatorState{
      rate(c.rudder_rad, actual.rudder_rad, p_.rudder.time_constant_s, p_.rudder.max_rate_rad_s),
      rate(c.stern_rad, actual.stern_rad, p_.stern_plane.time_constant_s, p_.stern_plane.max_rate_rad_s),
      rate(c.rpm, actual.rpm, p_.propeller.time_constant_s, p_.propeller.max_rate_rpm_s)};
}

void VehicleModel::Step(VehicleState& s, const ActuatorState& command, const Vector3& current_W, double dt,
                        Integrator integrator) const {
  AUVMAP_DEMAND(std::isfinite(dt) && dt > 0.0);
  auto add = [](const ActuatorState& a, const ActuatorState& r, double h) {
    return ActuatorState{a.rudder_rad + h * r.rudder_rad, a.stern_rad + h * r.stern_rad, a.rpm + h * r.rpm};
  };
  if (integrator == Integrator::kSemiImplicitEuler) {
    const Vector6 nu_dot = Acceleration(s.eta, s.nu, s.actuators, current_W);
    const ActuatorState rate = ActuatorRate(s.actuators, command);
    s.nu += dt * nu_dot;
    s.eta += dt * Kinematics(s.eta, s.nu);
    s.actuators = Clamp(add(s.actuators, rate, dt));
    return;
  }
  struct Deriv {
    Vector6 eta, nu;
    ActuatorState act;
  };
  auto f = [&](const Vector6& eta, const Vector6& nu, const ActuatorState& act) {
    return Deriv{Kinematics(eta, nu), Acceleration(eta, nu, act, current_W), ActuatorRate(act, command)};
  };
  const Deriv k1 = f(s.eta, s.nu, s.actuators);
  const Deriv k2 = f(s.eta + 0.5 * dt * k1.eta, s.nu + 0.5 * dt * k1.nu, add(s.actuators, k1.act, 0.5 * dt));
  const Deriv k3 = f(s.eta + 0.5 * dt * k2.eta, s.nu + 0.5 * dt * k2.nu, add(s.actuators, k2.act, 0.5 * dt));
  const Deriv k4 = f(s.eta + dt * k3.eta, s.nu + dt * k3.nu, add(s.actuators, k3.act, dt));
  s.eta += dt / 6 * (k1.eta + 2 * k2.eta + 2 * k3.eta + k4.eta);
  s.nu += dt / 6 * (k1.nu + 2 * k2.nu + 2 * k3.nu + k4.nu);
  const ActuatorState r = add(add(add(k1.act, k2.act, 2.0), k3.act, 2.0), k4.act, 1.0);
  s.actuators = Clamp(add(s.actuators, r, dt / 6));
}

}  // namespace auvmap
