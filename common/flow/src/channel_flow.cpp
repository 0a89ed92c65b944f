#include "auvmap/common/channel_flow.hpp"

#include <cmath>
#include <random>
#include <sstream>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap {
namespace {
constexpr double kPi = 3.14159265358979323846;
using internal::FormatNumber;
}  // namespace

void ChannelFlowConfig::ValidateOrThrow(const std::string& prefix) const {
  auto bad = [&](const std::string& field, double v, const char* rule) {
    throw InputError(prefix + "." + field + " = " + FormatNumber(v) + ": " + rule);
  };
  if (!(std::isfinite(mean_speed_m_s) && mean_speed_m_s >= 0.0 && mean_speed_m_s <= 5.0))
    bad("mean_speed_m_s", mean_speed_m_s, "must be in [0, 5]");
  if (!(std::isfinite(turbulence_intensity) && turbulence_intensity >= 0.0 && turbulence_intensity <= 1.0))
    bad("turbulence_intensity", turbulence_intensity, "must be in [0, 1]");
  if (!(std::isfinite(length_scale_m) && length_scale_m > 0.0)) bad("length_scale_m", length_scale_m, "must be finite and > 0");
  if (modes < 1 || modes > 1024) bad("modes", modes, "must be in [1, 1024]");
  for (int a = 0; a < 3; ++a) {
    if (!(std::isfinite(box_size_m[a]) && box_size_m[a] > 0.0))
      bad("box_size_m[" + std::to_string(a) + "]", box_size_m[a], "must be finite and > 0");
    if (!std::isfinite(box_min_W[a])) bad("box_min_m[" + std::to_string(a) + "]", box_min_W[a], "must be finite");
  }
}

ChannelFlow::ChannelFlow(const ChannelFlowConfig& config) : config_(config) {
  config_.ValidateOrThrow();
  std::mt19937_64 rng(config_.seed);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double k0 = 2.0 * kPi / config_.length_scale_m;
  // Amplitude per mode so that each component's rms is about I * U: the sum
  // of N modes of |k x a| = amp has per-component variance N amp^2 / 6.
  const double amp = config_.turbulence_intensity * config_.mean_speed_m_s * std::sqrt(6.0 / config_.modes);
  for (int n = 0; n < config_.modes; ++n) {
    Vector3 dir(n01(rng), n01(rng), n01(rng));
    dir.normalize();
    const double kmag = k0 * std::pow(2.0, 2.0 * u01(rng) - 1.0);  // a factor of 2 around k0
    const Vector3 k = kmag * dir;
    Vector3 a(n01(rng), n01(rng), n01(rng));
    a -= a.dot(dir) * dir;  // a perpendicular to k: |k x a| = |k| |a|
    a *= amp / (kmag * a.norm());
    modes_.push_back(Mode{k, a, 2.0 * kPi * u01(rng)});
  }
}

Vector3 ChannelFlow::Velocity(const Vector3& p_W, double t_s) const {
  const Vector3& lo = config_.box_min_W;
  const Vector3& size = config_.box_size_m;
  const double U = config_.mean_speed_m_s;
  Vector3 p = p_W;
  for (int a = 0; a < 3; ++a) p[a] = std::min(std::max(p[a], lo[a]), lo[a] + size[a]);
  Vector3 q = p;
  if (config_.time_varying) q[0] -= U * t_s;
  // D and its gradient (D depends on y and z only).
  const double sy = kPi / size[1], sz = kPi / size[2];
  const double dy = std::sin(sy * (p[1] - lo[1])), dz = std::sin(sz * (p[2] - lo[2]));
  const double d = dy * dz;
  const Vector3 grad_d(0.0, sy * std::cos(sy * (p[1] - lo[1])) * dz, sz * dy * std::cos(sz * (p[2] - lo[2])));
  // curl(D A) = grad D x A + D curl A, curl(a sin(k.q + phi)) = cos(.) k x a.
  Vector3 a_sum = Vector3::Zero(), curl_sum = Vector3::Zero();
  for (const Mode& m : modes_) {
    const double arg = m.k.dot(q) + m.phase;
    a_sum += std::sin(arg) * m.a;
    curl_sum += std::cos(arg) * m.k.cross(m.a);
  }
  return Vector3(U, 0.0, 0.0) + grad_d.cross(a_sum) + d * curl_sum;
}

std::string ChannelFlow::Describe() const {
  std::ostringstream os;
  os << "open channel, mean " << config_.mean_speed_m_s << " m/s north, turbulence " << config_.turbulence_intensity * 100
     << "% at " << config_.length_scale_m << " m, " << config_.modes << " modes, seed " << config_.seed
     << (config_.time_varying ? ", time-varying" : ", steady");
  return os.str();
}

}  // namespace auvmap
