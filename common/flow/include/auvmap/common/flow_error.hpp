#pragma once
/// \file
/// A forecast that is not the truth: a flow plus a documented error model,
/// so the agents can carry their maps with a current that differs from the
/// one the simulator moves the water and the vehicles with.
///
///     u_forecast(p, t) = u_base(p, t) + bias + curl_z psi(north, east),
///     psi(q) = A sum_m sqrt(2 / M) cos(k_m . q + phi_m),
///
/// with M seeded random wave vectors k_m drawn from a normal distribution of
/// standard deviation 1 / length_scale_m per horizontal axis and uniform
/// phases: a random stream function whose covariance tends to A^2
/// exp(-r^2 / (2 L^2)) as M grows, so the error is horizontal, divergence
/// free (its face fluxes are differences of psi at the face corners, so the
/// map's transport sees no spurious sources) and correlated over about
/// length_scale_m. A is set so that the error's RMS speed over the map
/// grid's cell centres is exactly rms_m_s, or `fraction` of the base flow's
/// RMS speed there at t = 0. The same seed gives the same error on every
/// machine (a 64-bit Mersenne Twister and its own normal deviates).
/// Immutable and thread safe.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvmap/common/flow_field.hpp"

namespace auvmap {

struct FlowErrorConfig {
  Vector3 bias_m_s = Vector3::Zero();  ///< a constant error, NED, m/s
  double fraction = 0.0;               ///< the random error's RMS speed over the base flow's
  double rms_m_s = 0.0;                ///< or its RMS speed in m/s (only one of the two)
  double length_scale_m = 10.0;        ///< its correlation length
  int modes = 64;
  std::uint64_t seed = 1;
  /// Whether there is any error to add.
  bool Any() const { return bias_m_s.squaredNorm() > 0.0 || fraction > 0.0 || rms_m_s > 0.0; }
  /// \throws InputError naming the field, the value and the rule.
  void ValidateOrThrow(const std::string& prefix = "forecast.error") const;
};

class ErroneousFlow final : public FlowField {
 public:
  /// `grid`: the map's grid, over which the error's RMS is set.
  /// \throws InputError when the config breaks a rule.
  ErroneousFlow(std::unique_ptr<FlowField> base, const FlowErrorConfig& config, const Grid3& grid);

  Vector3 Velocity(const Vector3& p_W, double t_s) const override;
  bool IsTimeInvariant() const override { return base_->IsTimeInvariant(); }
  bool IsWater(const Vector3& p_W) const override { return base_->IsWater(p_W); }
  FaceVelocities OnFaces(const Grid3& grid, double t_s) const override;
  std::string Describe() const override;

  /// The random error's RMS speed over the grid's cell centres, m/s.
  double random_rms_m_s() const { return random_rms_m_s_; }

 private:
  struct Mode {
    double k_north, k_east, phase;
  };
  double StreamFunction(double north, double east) const;
  Vector3 RandomVelocity(double north, double east) const;  // at amplitude_

  std::unique_ptr<FlowField> base_;
  FlowErrorConfig config_;
  std::vector<Mode> modes_;
  double amplitude_ = 0.0;  // A, m^2/s
  double random_rms_m_s_ = 0.0;
};

}  // namespace auvmap
