#include "auvmap/common/navigation.hpp"

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/yaml_reader.hpp"

namespace auvmap {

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
  const double s0 = c_.initial_sigma_m;
  p_.diagonal() << s0 * s0, s0 * s0, c_.scale_fraction * c_.scale_fraction, c_.drift_fraction * c_.drift_fraction;
  for (int i = 0; i < 4; ++i) x_[i] = std::sqrt(p_(i, i)) * rng_.Normal();
  next_acoustic_t_ = t0_s + c_.acoustic_fix_interval_s;
}

void NavigationModel::Advance(const Vector3& p_true_W, double t_s) {
  AUVMAP_DEMAND(t_s >= t_ && std::isfinite(t_s));
  const double dt = t_s - t_;
  const double dn = p_true_W.x() - p_true_.x(), de = p_true_W.y() - p_true_.y();
  Eigen::Matrix2d g;
  g << dn, -de, de, dn;
  const double a = std::exp(-std::hypot(dn, de) / c_.drift_correlation_m);
  Matrix4 f = Matrix4::Identity();
  f.block<2, 2>(0, 2) = g;
  f(2, 2) = f(3, 3) = a;
  Vector4 q;
  q << c_.random_walk_m2_per_s * dt, c_.random_walk_m2_per_s * dt,
      (1.0 - a * a) * c_.scale_fraction * c_.scale_fraction, (1.0 - a * a) * c_.drift_fraction * c_.drift_fraction;
  x_ = f * x_;
  for (int i = 0; i < 4; ++i) x_[i] += std::sqrt(q[i]) * rng_.Normal();
  p_ = f * p_ * f.transpose();
  p_.diagonal() += q;
  p_ = 0.5 * (p_ + p_.transpose());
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
  const Eigen::Matrix2d s = p_.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 4, 2> k = p_.leftCols<2>() * s.inverse();
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  const Matrix4 a = Matrix4::Identity() - k * h;
  x_ = a * x_ + k * v;
  p_ = a * p_ * a.transpose() + r * k * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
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
