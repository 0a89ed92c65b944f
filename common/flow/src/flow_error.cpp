#include "auvmap/common/flow_error.hpp"

#include <cmath>
#include <random>
#include <sstream>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A uniform deviate in (0, 1) from the generator's raw 64 bits (53 of them),
// the same on every standard library.
double Uniform(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0; }

// A standard normal deviate (Box-Muller, one of the pair).
double Normal(std::mt19937_64& rng) {
  const double u1 = Uniform(rng), u2 = Uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// RMS speed of f over the grid's cell centres at time t.
template <typename F>
double RmsOverCells(const Grid3& g, F&& velocity) {
  double sum = 0.0;
  for (std::size_t c = 0; c < g.size(); ++c) sum += velocity(g.CellCenter(c)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(g.size()));
}

}  // namespace

void FlowErrorConfig::ValidateOrThrow(const std::string& prefix) const {
  auto require = [&](bool ok, const std::string& field, double v, const std::string& rule) {
    if (!ok) {
      std::ostringstream os;
      os << prefix << "." << field << " = " << v << ": " << rule;
      throw InputError(os.str());
    }
  };
  for (int a = 0; a < 3; ++a)
    require(std::isfinite(bias_m_s[a]) && std::abs(bias_m_s[a]) <= 5.0, "bias_m_s[" + std::to_string(a) + "]",
            bias_m_s[a], "must be within +-5 m/s");
  require(fraction >= 0.0 && fraction <= 10.0, "fraction", fraction, "must be in [0, 10]");
  require(rms_m_s >= 0.0 && rms_m_s <= 5.0, "rms_m_s", rms_m_s, "must be in [0, 5] m/s");
  require(!(fraction > 0.0 && rms_m_s > 0.0), "rms_m_s", rms_m_s, "must not be given with fraction (one sets the other)");
  require(length_scale_m > 0.0 && length_scale_m <= 1e6, "length_scale_m", length_scale_m, "must be in (0, 1e6] m");
  require(modes >= 1 && modes <= 4096, "modes", modes, "must be in [1, 4096]");
}

ErroneousFlow::ErroneousFlow(std::unique_ptr<FlowField> base, const FlowErrorConfig& config, const Grid3& grid)
    : base_(std::move(base)), config_(config) {
  AUVMAP_DEMAND(base_ != nullptr);
  config_.ValidateOrThrow();
  std::mt19937_64 rng(config_.seed);
  modes_.resize(static_cast<std::size_t>(config_.modes));
  for (Mode& m : modes_) {
    m.k_north = Normal(rng) / config_.length_scale_m;
    m.k_east = Normal(rng) / config_.length_scale_m;
    m.phase = 2.0 * kPi * Uniform(rng);
  }
  const double target =
      config_.rms_m_s > 0.0
          ? config_.rms_m_s
          : config_.fraction * RmsOverCells(grid, [&](const Vector3& p) { return base_->Velocity(p, 0.0); });
  amplitude_ = 1.0;
  const double unit = RmsOverCells(grid, [&](const Vector3& p) { return RandomVelocity(p[0], p[1]); });
  amplitude_ = unit > 0.0 ? target / unit : 0.0;
  random_rms_m_s_ = unit > 0.0 ? target : 0.0;
}

double ErroneousFlow::StreamFunction(double north, double east) const {
  const double a = std::sqrt(2.0 / static_cast<double>(modes_.size()));
  double psi = 0.0;
  for (const Mode& m : modes_) psi += a * std::cos(m.k_north * north + m.k_east * east + m.phase);
  return amplitude_ * psi;
}

// u_north = d psi / d east, u_east = -d psi / d north (the convention of
// StreamFunctionFlow2D).
Vector3 ErroneousFlow::RandomVelocity(double north, double east) const {
  const double a = std::sqrt(2.0 / static_cast<double>(modes_.size()));
  double un = 0.0, ue = 0.0;
  for (const Mode& m : modes_) {
    const double s = a * std::sin(m.k_north * north + m.k_east * east + m.phase);
    un -= m.k_east * s;
    ue += m.k_north * s;
  }
  return amplitude_ * Vector3(un, ue, 0.0);
}

Vector3 ErroneousFlow::Velocity(const Vector3& p_W, double t_s) const {
  return base_->Velocity(p_W, t_s) + config_.bias_m_s + RandomVelocity(p_W[0], p_W[1]);
}

FaceVelocities ErroneousFlow::OnFaces(const Grid3& g, double t_s) const {
  FaceVelocities f = base_->OnFaces(g, t_s);
  const Vector3& o = g.origin();
  const Vector3& h = g.spacing();
  const int cx = g.nx() + 1, cy = g.ny() + 1;
  std::vector<double> psi(static_cast<std::size_t>(cx) * static_cast<std::size_t>(cy));
  for (int j = 0; j < cy; ++j)
    for (int i = 0; i < cx; ++i) psi[static_cast<std::size_t>(i + cx * j)] = StreamFunction(o[0] + i * h[0], o[1] + j * h[1]);
  auto at = [&](int i, int j) { return psi[static_cast<std::size_t>(i + cx * j)]; };
  for (int k = 0; k < g.nz(); ++k) {
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i <= g.nx(); ++i) f.ux[f.IndexX(i, j, k)] += config_.bias_m_s[0] + (at(i, j + 1) - at(i, j)) / h[1];
    for (int j = 0; j <= g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) f.uy[f.IndexY(i, j, k)] += config_.bias_m_s[1] - (at(i + 1, j) - at(i, j)) / h[0];
  }
  if (config_.bias_m_s[2] != 0.0)
    for (double& w : f.uz) w += config_.bias_m_s[2];
  return f;
}

std::string ErroneousFlow::Describe() const {
  std::ostringstream os;
  os << base_->Describe() << " with an error: bias [" << config_.bias_m_s[0] << ", " << config_.bias_m_s[1] << ", "
     << config_.bias_m_s[2] << "] m/s, random " << random_rms_m_s_ << " m/s RMS over " << config_.length_scale_m
     << " m (seed " << config_.seed << ")";
  return os.str();
}

}  // namespace auvmap
