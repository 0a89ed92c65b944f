#include "auvmap/common/sensor.hpp"

#include <cmath>

#include "auvmap/common/yaml_reader.hpp"

namespace auvmap {

void SensorConfig::ValidateOrThrow(const std::string& prefix) const {
  yaml::Require(noise_variance > 0.0 && std::isfinite(noise_variance), prefix + ".noise_variance", noise_variance,
                    "must be > 0");
  yaml::Require(rate_hz > 0.0 && rate_hz <= 100.0, prefix + ".rate_hz", rate_hz, "must be in (0, 100]");
}

SensorModel::SensorModel(const SensorConfig& config, double t0_s, std::uint64_t seed)
    : c_(config), rng_(seed), t0_(t0_s) {}

bool SensorModel::Due(double t_s) const {
  // The n-th sample time is computed, not accumulated, so it does not drift;
  // the slack absorbs rounding of the caller's clock.
  return t_s + 1e-9 >= t0_ + static_cast<double>(n_) / c_.rate_hz;
}

double SensorModel::Sample(double truth) {
  ++n_;
  return truth + std::sqrt(c_.noise_variance) * rng_.Normal();
}

}  // namespace auvmap
