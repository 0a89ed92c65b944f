#include "auvmap/common/lid_driven_cavity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap {
namespace {
using internal::FormatNumber;
}  // namespace

void LidDrivenCavityConfig::ValidateOrThrow(const std::string& prefix) const {
  auto bad = [&](const char* field, double v, const std::string& rule) {
    throw InputError(prefix + "." + field + " = " + FormatNumber(v) + ": " + rule);
  };
  if (!(std::isfinite(lid_speed_m_s) && lid_speed_m_s > 0.0 && lid_speed_m_s <= 5.0))
    bad("lid_speed_m_s", lid_speed_m_s, "must be in (0, 5]");
  if (!(std::isfinite(side_m) && side_m > 0.0)) bad("side_m", side_m, "must be finite and > 0");
  if (!(std::isfinite(reynolds) && reynolds > 0.0 && reynolds <= 1000.0)) bad("reynolds", reynolds, "must be in (0, 1000]");
  if (solver_nodes < 17 || solver_nodes > 513) bad("solver_nodes", solver_nodes, "must be in [17, 513]");
  // Central differences need a cell Reynolds number Re * h <= 2.
  if (reynolds / (solver_nodes - 1) > 2.0)
    bad("solver_nodes", solver_nodes,
        "must be >= reynolds / 2 + 1 = " + FormatNumber(std::ceil(reynolds / 2.0) + 1) + " (cell Reynolds number <= 2)");
  if (!std::isfinite(origin_north_m) || !std::isfinite(origin_east_m))
    bad("origin_m", std::isfinite(origin_north_m) ? origin_east_m : origin_north_m, "must be finite");
}

namespace internal {

namespace {

std::mutex g_mutex;

}  // namespace

std::vector<double> SolveCavityPsi(double reynolds, int n) {
  const double h = 1.0 / (n - 1);
  const double h2 = h * h;
  const auto N = static_cast<std::size_t>(n);
  std::vector<double> psi(N * N, 0.0), w(N * N, 0.0), w_new(N * N, 0.0);
  auto at = [n](int a, int b) { return static_cast<std::size_t>(a + n * b); };
  // Pseudo-time step: diffusive and convective limits with margin.
  const double dt = 0.8 * std::min(h2 * reynolds / 4.0, std::min(h, 2.0 / reynolds));
  const double sor = 2.0 / (1.0 + std::sin(3.14159265358979 * h));
  // One SOR sweep of lap psi = -omega over the interior; returns the largest change.
  auto sor_sweep = [&] {
    double delta = 0.0;
    for (int b = 1; b < n - 1; ++b)
      for (int a = 1; a < n - 1; ++a) {
        const double gs =
            0.25 * (psi[at(a + 1, b)] + psi[at(a - 1, b)] + psi[at(a, b + 1)] + psi[at(a, b - 1)] + h2 * w[at(a, b)]);
        const double d = sor * (gs - psi[at(a, b)]);
        psi[at(a, b)] += d;
        delta = std::max(delta, std::abs(d));
      }
    return delta;
  };
  for (int it = 0; it < 200000; ++it) {
    // Wall vorticity (Thom): stationary walls and the moving lid at b = n-1.
    for (int a = 0; a < n; ++a) {
      w[at(a, 0)] = -2.0 * psi[at(a, 1)] / h2;
      w[at(a, n - 1)] = -2.0 * psi[at(a, n - 2)] / h2 - 2.0 / h;
    }
    for (int b = 1; b < n - 1; ++b) {
      w[at(0, b)] = -2.0 * psi[at(1, b)] / h2;
      w[at(n - 1, b)] = -2.0 * psi[at(n - 2, b)] / h2;
    }
    // Only the interior of w_new is written: its wall values are stale after
    // the swap but are set again above before anything reads them.
    double change = 0.0;
    for (int b = 1; b < n - 1; ++b)
      for (int a = 1; a < n - 1; ++a) {
        const double u = (psi[at(a, b + 1)] - psi[at(a, b - 1)]) / (2 * h);
        const double v = -(psi[at(a + 1, b)] - psi[at(a - 1, b)]) / (2 * h);
        const double wx = (w[at(a + 1, b)] - w[at(a - 1, b)]) / (2 * h);
        const double wy = (w[at(a, b + 1)] - w[at(a, b - 1)]) / (2 * h);
        const double lap = (w[at(a + 1, b)] + w[at(a - 1, b)] + w[at(a, b + 1)] + w[at(a, b - 1)] - 4 * w[at(a, b)]) / h2;
        const double rate = -u * wx - v * wy + lap / reynolds;
        w_new[at(a, b)] = w[at(a, b)] + dt * rate;
        change = std::max(change, std::abs(rate));
      }
    w.swap(w_new);
    // A few warm-started sweeps per pseudo-time step.
    for (int s = 0; s < 4; ++s) sor_sweep();
    if (it > 100 && change < 1e-7) break;
  }
  // Converge psi fully for the final vorticity.
  for (int s = 0; s < 2000; ++s)
    if (sor_sweep() < 1e-13) break;
  return psi;
}

std::shared_ptr<const CavitySolution> SolveCavity(double reynolds, int n, const CavityPsiSource& source) {
  static std::map<std::pair<double, int>, std::shared_ptr<const CavitySolution>> cache;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    auto it = cache.find({reynolds, n});
    if (it != cache.end()) return it->second;
  }
  auto sol = std::make_shared<CavitySolution>();
  sol->n = n;
  const double h = 1.0 / (n - 1);
  const auto N = static_cast<std::size_t>(n);
  auto at = [n](int a, int b) { return static_cast<std::size_t>(a + n * b); };
  sol->psi = source ? source(reynolds, n) : SolveCavityPsi(reynolds, n);
  AUVMAP_DEMAND(sol->psi.size() == N * N);
  const std::vector<double>& psi = sol->psi;  // u and v follow from it alike, loaded or solved
  sol->u.assign(N * N, 0.0);
  sol->v.assign(N * N, 0.0);
  for (int a = 0; a < n; ++a) sol->u[at(a, n - 1)] = 1.0;  // the lid
  for (int b = 1; b < n - 1; ++b)
    for (int a = 1; a < n - 1; ++a) {
      sol->u[at(a, b)] = (psi[at(a, b + 1)] - psi[at(a, b - 1)]) / (2 * h);
      sol->v[at(a, b)] = -(psi[at(a + 1, b)] - psi[at(a - 1, b)]) / (2 * h);
    }
  std::lock_guard<std::mutex> lock(g_mutex);
  auto [pos, inserted] = cache.emplace(std::make_pair(reynolds, n), std::move(sol));
  return pos->second;
}

}  // namespace internal

LidDrivenCavity::LidDrivenCavity(const LidDrivenCavityConfig& config, const CavityPsiSource& source) : config_(config) {
  config_.ValidateOrThrow();
  solution_ = internal::SolveCavity(config_.reynolds, config_.solver_nodes, source);
}

double LidDrivenCavity::Bilinear(const std::vector<double>& f, double xi, double eta) const {
  const int n = solution_->n;
  const double s = std::clamp(xi, 0.0, 1.0) * (n - 1), t = std::clamp(eta, 0.0, 1.0) * (n - 1);
  const int a = std::min(static_cast<int>(s), n - 2), b = std::min(static_cast<int>(t), n - 2);
  const double fs = s - a, ft = t - b;
  auto at = [&](int i, int j) { return f[static_cast<std::size_t>(i + n * j)]; };
  return (1 - fs) * (1 - ft) * at(a, b) + fs * (1 - ft) * at(a + 1, b) + (1 - fs) * ft * at(a, b + 1) +
         fs * ft * at(a + 1, b + 1);
}

std::pair<double, double> LidDrivenCavity::NonDimensionalVelocity(double xi, double eta) const {
  return {Bilinear(solution_->u, xi, eta), Bilinear(solution_->v, xi, eta)};
}

Vector3 LidDrivenCavity::Velocity(const Vector3& p_W, double) const {
  const double xi = (p_W[1] - config_.origin_east_m) / config_.side_m;
  const double eta = (p_W[0] - config_.origin_north_m) / config_.side_m;
  const auto [u, v] = NonDimensionalVelocity(xi, eta);
  // u runs along the lid (east), v toward the lid (north).
  return Vector3(config_.lid_speed_m_s * v, config_.lid_speed_m_s * u, 0.0);
}

double LidDrivenCavity::StreamFunction(double x_north, double y_east) const {
  const double xi = (y_east - config_.origin_east_m) / config_.side_m;
  const double eta = (x_north - config_.origin_north_m) / config_.side_m;
  // Psi_W = -U L psi gives u_north = dPsi/dy_east and u_east = -dPsi/dx_north.
  return -config_.lid_speed_m_s * config_.side_m * Bilinear(solution_->psi, xi, eta);
}

std::string LidDrivenCavity::Describe() const {
  std::ostringstream os;
  os << "lid-driven cavity, side " << config_.side_m << " m, lid " << config_.lid_speed_m_s << " m/s (north edge, moving east), Re "
     << config_.reynolds << ", " << config_.solver_nodes << "x" << config_.solver_nodes << " solver nodes";
  return os.str();
}

}  // namespace auvmap
