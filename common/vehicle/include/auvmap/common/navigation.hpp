#pragma once
/// \file
/// Navigation error of one vehicle: dead reckoning of the DVL-aided INS
/// class, with GNSS fixes at the surface and optional acoustic (USBL/LBL)
/// fixes. The simulator owns the true position; this model gives the
/// vehicle's estimate of it and the covariance the vehicle's own filter
/// would report, and it keeps the two consistent.
///
/// Error state (horizontal, world NED frame):
///
///     x = [e_N, e_E, s, h]      e = p_estimated - p_true  (m)
///                               s: velocity scale-factor error (fraction)
///                               h: heading error (rad)
///
/// Dead reckoning integrates the DVL velocity over ground, so over a step in
/// which the vehicle moves d = [d_N, d_E] the error grows by the scale error
/// along the track and the heading error across it, plus a random walk
/// (velocity noise, unmodelled motion of the water near the bottom):
///
///     e' = e + G(d) [s, h]^T + w,   G(d) = [[d_N, -d_E], [d_E, d_N]],
///     w ~ N(0, random_walk_m2_per_s * dt * I).
///
/// The scale and heading errors are Gauss-Markov in distance travelled,
/// stationary with sigmas scale_fraction and drift_fraction and correlation
/// length drift_correlation_m (a = exp(-|d| / L)):
///
///     [s, h]' = a [s, h] + w_b,   w_b ~ N(0, (1 - a^2) diag(scale^2, drift^2)).
///
/// The covariance follows exactly: P' = F P F^T + Q with
/// F = [[I, G(d)], [0, a I]]. On a straight track shorter than L the error
/// grows as drift_fraction * distance across the track and scale_fraction *
/// distance along it (the usual "0.5% of distance travelled"); over many L
/// it grows like a random walk in distance. The horizontal covariance is a
/// full 2x2, elongated across the track and turning with it.
///
/// Fixes. A GNSS fix (horizontal, sigma gnss_sigma_m, once per second) is
/// possible while the true depth is at most gnss_max_depth_m; an acoustic fix
/// (horizontal, sigma acoustic_sigma_m) comes every acoustic_fix_interval_s
/// when that is > 0. A fix is a Kalman update of the error state with
/// H = [I 0] (Joseph form), so it also estimates part of s and h; the true
/// error becomes (I - K H) x + K v with the same fix noise v.
///
/// Depth comes from a pressure sensor: an independent error of sigma
/// depth_sigma_m on every estimate, not correlated with the horizontal
/// error. The estimate's covariance is therefore
/// [[P_ee, 0], [0, depth_sigma_m^2]]; the normalised estimation error
/// squared of an estimate is chi-square with 3 degrees of freedom.
///
/// Attitude and velocities are not part of this model (an INS's attitude
/// error is small next to the position error); they are reported as true.
///
/// Thread safety: none; one model per vehicle.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "auvmap/common/frames.hpp"
#include "auvmap/common/random.hpp"

namespace auvmap {

/// Dead-reckoning (DVL/INS class) error and fixes.
struct NavigationConfig {
  double initial_sigma_m = 0.5;          ///< horizontal, per axis, at launch
  double drift_fraction = 0.005;         ///< heading error sigma (rad): cross-track error per metre travelled
  double scale_fraction = 0.002;         ///< DVL scale-factor sigma: along-track error per metre travelled
  double drift_correlation_m = 1000.0;   ///< distance over which the scale and heading errors decorrelate
  double random_walk_m2_per_s = 0.001;   ///< horizontal variance growth per second, per axis
  double depth_sigma_m = 0.1;            ///< pressure-sensor depth error
  double gnss_sigma_m = 3.0;             ///< fix accuracy at the surface, per axis
  double gnss_max_depth_m = 0.5;         ///< the antenna clears the water above this depth
  double acoustic_fix_interval_s = 0.0;  ///< 0: no USBL/LBL fixes
  double acoustic_sigma_m = 2.0;         ///< per axis

  /// \throws InputError naming the field, value and rule.
  void ValidateOrThrow(const std::string& prefix = "navigation") const;
};

/// One navigation estimate.
struct NavFix {
  Vector3 p_W = Vector3::Zero();     ///< estimated position, NED, m
  Matrix3 p_cov = Matrix3::Zero();   ///< its covariance, m^2
  bool at_surface = false;           ///< a GNSS fix was possible at this time
};

/// The covariance of a dead-reckoned estimate as NavigationModel's filter
/// reports it, without a true error to draw: what a backseat keeps for a
/// frontseat's navigation, which carries no covariance on the wire. It
/// follows the same F and Q over each displacement and takes the same fix
/// updates: a GNSS fix where the frontseat reports one, and the acoustic
/// (LBL/USBL) fixes on the configured schedule, as the vehicle's own
/// navigation takes them (the wire does not report them).
///
/// It also estimates the frontseat's own error (the same four states:
/// position error north and east, heading and scale error) from the
/// backseat's own GNSS fixes (Observe): the corrected position is the
/// frontseat's less Correction(). A fix the frontseat took itself (Fix)
/// removes that share of the estimated error, as it removed the error.
class DeadReckoningCovariance {
 public:
  using Matrix4 = Eigen::Matrix4d;
  DeadReckoningCovariance(const NavigationConfig& config, const Vector3& p_W, double t0_s);
  /// The estimate moved to p_W at t_s (>= the previous time); then an
  /// acoustic fix when one falls due.
  void Advance(const Vector3& p_W, double t_s);
  /// A horizontal fix of sigma_m the frontseat took: the covariance after
  /// its update; the error estimate shrinks by the same gain.
  void Fix(double sigma_m);
  /// A fix of the backseat's own: z is the frontseat's position less the
  /// fix's (north, east), of sigma_m per axis; the error estimate is
  /// updated with it (Kalman, H = [I 0]).
  void Observe(const Eigen::Vector2d& z, double sigma_m);
  /// The estimated error of the frontseat's position (north, east).
  Eigen::Vector2d Correction() const { return x_.head<2>(); }
  /// [[P_ee, 0], [0, depth_sigma^2]].
  Matrix3 Covariance() const;
  const Matrix4& state_covariance() const { return p_; }

 private:
  NavigationConfig c_;
  Vector3 pos_ = Vector3::Zero();
  double t_ = 0.0;
  double next_acoustic_t_ = 0.0;
  Matrix4 p_ = Matrix4::Zero();
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();  // the frontseat's error, estimated
};

class NavigationModel {
 public:
  using Vector4 = Eigen::Vector4d;
  using Matrix4 = Eigen::Matrix4d;

  /// Draws the launch error. \pre config valid; t0_s finite.
  NavigationModel(const NavigationConfig& config, const Vector3& p_true_W, double t0_s, std::uint64_t seed);

  /// The vehicle is now at p_true_W at time t_s (after the previous call or
  /// the launch, dt = t_s - previous time >= 0). Propagates the error over
  /// the displacement, then applies any fix that falls due.
  void Advance(const Vector3& p_true_W, double t_s);

  /// The estimate of the current position (draws the depth error).
  NavFix Estimate();

  const Vector4& error() const { return x_; }       ///< true error state
  const Matrix4& covariance() const { return p_; }  ///< its covariance
  std::uint64_t gnss_fixes() const { return gnss_fixes_; }
  std::uint64_t acoustic_fixes() const { return acoustic_fixes_; }

 private:
  void Fix(double sigma_m);

  NavigationConfig c_;
  Rng rng_;
  Vector3 p_true_ = Vector3::Zero();
  double t_ = 0.0;
  double next_gnss_t_ = 0.0;
  double next_acoustic_t_ = 0.0;
  Vector4 x_ = Vector4::Zero();
  Matrix4 p_ = Matrix4::Zero();
  std::uint64_t gnss_fixes_ = 0;
  std::uint64_t acoustic_fixes_ = 0;
};

}  // namespace auvmap
