#pragma once
/// \file
/// A point sensor of the mapped variable (a CTD's temperature, a
/// fluorometer): it reads the true field at the vehicle's true position with
/// additive Gaussian noise of variance R,
///
///     z = Theta(p_true, t) + v,   v ~ N(0, R)   (PAPER.md eq. 2),
///
/// at a fixed rate: the samples fall at t0 + n / rate_hz. Each vehicle has
/// its own sensor, so a fleet can mix instruments.
///
/// Thread safety: none; one model per vehicle.

#include <cstdint>
#include <string>

#include "auvmap/common/random.hpp"

namespace auvmap {

struct SensorConfig {
  double noise_variance = 0.01;  ///< R, field units^2
  double rate_hz = 1.0;          ///< samples per second

  /// \throws InputError naming the field, value and rule.
  void ValidateOrThrow(const std::string& prefix = "sensor") const;
};

class SensorModel {
 public:
  /// The first sample falls at t0_s. \pre config valid.
  SensorModel(const SensorConfig& config, double t0_s, std::uint64_t seed);

  /// True when a sample falls due at or before t_s.
  bool Due(double t_s) const;
  /// Takes the due sample of the true value: advances the schedule by one
  /// period and returns truth + noise.
  double Sample(double truth);

  double noise_variance() const { return c_.noise_variance; }
  std::uint64_t count() const { return n_; }

 private:
  SensorConfig c_;
  Rng rng_;
  double t0_ = 0.0;
  std::uint64_t n_ = 0;  // samples taken
};

}  // namespace auvmap
