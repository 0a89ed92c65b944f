#include "auvmap/common/navigation.hpp"

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/yaml_reader.hpp"

namespace auvmap {
namespace {

using Matrix4 = Eigen::Matrix4d;
using Vector4 = Eigen::Vector4d;

// The error state's transition over a horizontal displacement (dn, de) in
// dt seconds, and the process noise's diagonal.
struct Propagation {
  Matrix4 f = Matrix4::Identity();
  Vector4 q = Vector4::Zero();
};

Propagation Propagate(const NavigationConfig& c, double dn, double de, double dt) {
  Propagation out;
  Eigen::Matrix2d g;
  g << dn, -de, de, dn;
  const double a = std::exp(-std::hypot(dn, de) / c.drift_correlation_m);
  out.f.block<2, 2>(0, 2) = g;
  out.f(2, 2) = out.f(3, 3) = a;
  out.q << c.random_walk_m2_per_s * dt, c.random_walk_m2_per_s * dt,
      (1.0 - a * a) * c.scale_fraction * c.scale_fraction, (1.0 - a * a) * c.drift_fraction * c.drift_fraction;
  return out;
}

void PropagateCovariance(const Propagation& m, Matrix4& p) {
  p = m.f * p * m.f.transpose();
  p.diagonal() += m.q;
  p = 0.5 * (p + p.transpose());
}

// A horizontal fix of variance r: the Kalman gain (H = [I 0]).
Eigen::Matrix<double, 4, 2> FixGain(const Matrix4& p, double r) {
  const Eigen::Matrix2d s = p.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
  return p.leftCols<2>() * s.inverse();
}

// (I - K H), and the covariance after the fix in Joseph form.
Matrix4 FixCovariance(const Eigen::Matrix<double, 4, 2>& k, double r, Matrix4& p) {
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  const Matrix4 a = Matrix4::Identity() - k * h;
  p = a * p * a.transpose() + r * k * k.transpose();
  p = 0.5 * (p + p.transpose());
  return a;
}

Matrix4 InitialCovariance(const NavigationConfig& c) {
  Matrix4 p = Matrix4::Zero();
  const double s0 = c.initial_sigma_m;
  p.diagonal() << s0 * s0, s0 * s0, c.scale_fraction * c.scale_fraction, c.drift_fraction * c.drift_fraction;
  return p;
}

}  // namespace

void NavigationConfig::ValidateOrThrow(const std::string& prefix) const {
  using yaml::Require;
  const auto p = [&](const char* k) { return prefix + "." + k; };
  Require(initial_sigma_m >= 0.0, p("initial_sigma_m"), initial_sigma_m, "must be >= 0");
  Require(drift_fraction >= 0.0 && drift_fraction <= 0.2, p("drift_fraction"), drift_fraction,
          "must be in [0, 0.2] (20% of distance)");
  Require(scale_fraction >= 0.0 && scale_fraction <= 0.2, p("scale_fraction"), scale_fraction,
          "must be in [0, 0.2] (20% of distance)");
  Require(drift_correlation_m > 0.0, p("drift_correlation_m"), drift_correlation_m, "must be > 0");
  Require(random_walk_m2_per_s >= 0.0, p("random_walk_m2_per_s"), random_walk_m2_per_s, "must be >= 0");
  Require(depth_sigma_m > 0.0, p("depth_sigma_m"), depth_sigma_m, "must be > 0");
  Require(gnss_sigma_m > 0.0, p("gnss_sigma_m"), gnss_sigma_m, "must be > 0");
  Require(gnss_max_depth_m >= 0.0 && gnss_max_depth_m <= 5.0, p("gnss_max_depth_m"), gnss_max_depth_m,
          "must be in [0, 5]");
  Require(acoustic_fix_interval_s >= 0.0, p("acoustic_fix_interval_s"), acoustic_fix_interval_s, "must be >= 0");
  Require(acoustic_sigma_m > 0.0, p("acoustic_sigma_m"), acoustic_sigma_m, "must be > 0");
}

NavigationModel::NavigationModel(const NavigationConfig& config, const Vector3& p_true_W, double t0_s,
                                 std::uint64_t seed)
    : c_(config), rng_(seed), p_true_(p_true_W), t_(t0_s), next_gnss_t_(t0_s) {
  AUVMAP_DEMAND(std::isfinite(t0_s));
  p_ = InitialCovariance(c_);
  for (int i = 0; i < 4; ++i) x_[i] = std::sqrt(p_(i, i)) * rng_.Normal();
  next_acoustic_t_ = t0_s + c_.acoustic_fix_interval_s;
}

void NavigationModel::Advance(const Vector3& p_true_W, double t_s) {
  AUVMAP_DEMAND(t_s >= t_ && std::isfinite(t_s));
  const double dt = t_s - t_;
  const Propagation m = Propagate(c_, p_true_W.x() - p_true_.x(), p_true_W.y() - p_true_.y(), dt);
  x_ = m.f * x_;
  for (int i = 0; i < 4; ++i) x_[i] += std::sqrt(m.q[i]) * rng_.Normal();
  PropagateCovariance(m, p_);
  p_true_ = p_true_W;
  t_ = t_s;

  // A small tolerance keeps fixes on their schedule despite rounding in t.
  constexpr double kSlack = 1e-9;
  if (p_true_W.z() <= c_.gnss_max_depth_m && t_s + kSlack >= next_gnss_t_) {
    Fix(c_.gnss_sigma_m);
    ++gnss_fixes_;
    next_gnss_t_ = t_s + 1.0;
  }
  if (c_.acoustic_fix_interval_s > 0.0 && t_s + kSlack >= next_acoustic_t_) {
    Fix(c_.acoustic_sigma_m);
    ++acoustic_fixes_;
    while (next_acoustic_t_ <= t_s + kSlack) next_acoustic_t_ += c_.acoustic_fix_interval_s;
  }
}

void NavigationModel::Fix(double sigma_m) {
  // Fix noise v ~ N(0, sigma^2 I); the filter sees m = e - v = H x - v.
  const double r = sigma_m * sigma_m;
  const Eigen::Vector2d v(sigma_m * rng_.Normal(), sigma_m * rng_.Normal());
  const Eigen::Matrix<double, 4, 2> k = FixGain(p_, r);
  const Matrix4 a = FixCovariance(k, r, p_);
  x_ = a * x_ + k * v;
}

NavFix NavigationModel::Estimate() {
  NavFix out;
  const double dz = c_.depth_sigma_m * rng_.Normal();
  out.p_W = p_true_ + Vector3(x_[0], x_[1], dz);
  out.p_cov.topLeftCorner<2, 2>() = p_.topLeftCorner<2, 2>();
  out.p_cov(2, 2) = c_.depth_sigma_m * c_.depth_sigma_m;
  out.at_surface = p_true_.z() <= c_.gnss_max_depth_m;
  return out;
}

}  // namespace auvmap

namespace auvmap {

DeadReckoningCovariance::DeadReckoningCovariance(const NavigationConfig& config, const Vector3& p_W, double t0_s)
    : c_(config), pos_(p_W), t_(t0_s), next_acoustic_t_(t0_s + config.acoustic_fix_interval_s),
      p_(InitialCovariance(config)) {}

void DeadReckoningCovariance::Advance(const Vector3& p_W, double t_s) {
  const double dt = std::max(0.0, t_s - t_);
  const Propagation m = Propagate(c_, p_W.x() - pos_.x(), p_W.y() - pos_.y(), dt);
  x_ = m.f * x_;
  PropagateCovariance(m, p_);
  pos_ = p_W;
  t_ = std::max(t_, t_s);
  constexpr double kSlack = 1e-9;  // the model's schedule
  if (c_.acoustic_fix_interval_s > 0.0 && t_ + kSlack >= next_acoustic_t_) {
    Fix(c_.acoustic_sigma_m);
    while (next_acoustic_t_ <= t_ + kSlack) next_acoustic_t_ += c_.acoustic_fix_interval_s;
  }
}

// The frontseat measured its error and removed it: to us an observation
// that the error is now zero.
void DeadReckoningCovariance::Fix(double sigma_m) { Observe(Eigen::Vector2d::Zero(), sigma_m); }

void DeadReckoningCovariance::Observe(const Eigen::Vector2d& z, double sigma_m) {
  const double r = sigma_m * sigma_m;
  const Eigen::Matrix<double, 4, 2> k = FixGain(p_, r);
  x_ += k * (z - x_.head<2>());
  FixCovariance(k, r, p_);
}

Matrix3 DeadReckoningCovariance::Covariance() const {
  Matrix3 out = Matrix3::Zero();
  out.topLeftCorner<2, 2>() = p_.topLeftCorner<2, 2>();
  out(2, 2) = c_.depth_sigma_m * c_.depth_sigma_m;
  return out;
}

}  // namespace auvmap
