#include "auvmap/simulator/true_ocean.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "auvmap/common/demand.hpp"

namespace auvmap::simulator {
namespace {

Grid3 Refined(const Grid3& g, int r) {
  const double cells = static_cast<double>(g.size()) * r * r * r;
  if (cells > 5e7)
    throw InputError("field.refine = " + std::to_string(r) + ": the truth grid would hold " +
                     std::to_string(static_cast<long long>(cells)) + " cells, more than 50,000,000");
  return Grid3({g.nx() * r, g.ny() * r, g.nz() * r}, g.spacing() / r, g.origin());
}

// Catmull-Rom weights for the nodes i-1, i, i+1, i+2 at fraction f in [0, 1).
void CubicWeights(double f, double w[4]) {
  const double f2 = f * f, f3 = f2 * f;
  w[0] = -0.5 * f3 + f2 - 0.5 * f;
  w[1] = 1.5 * f3 - 2.5 * f2 + 1.0;
  w[2] = -1.5 * f3 + 2.0 * f2 + 0.5 * f;
  w[3] = 0.5 * f3 - 0.5 * f2;
}

}  // namespace

TrueOcean::TrueOcean(const Grid3& map_grid, const TrueFieldConfig& field, const FlowField& flow, double t0_s)
    : map_grid_(map_grid),
      grid_(Refined(map_grid, field.refine)),
      field_(field),
      flow_(flow),
      refine_(field.refine),
      t_(t0_s) {
  q_.resize(grid_.size());
  for (std::size_t n = 0; n < grid_.size(); ++n) q_[n] = field_.Evaluate(grid_.CellCenter(n), map_grid_.origin());
  next_.resize(grid_.size());
}

void TrueOcean::BuildStencils(double dt) {
  const std::size_t n = grid_.size();
  stencils_.resize(n);
  ambient_.assign(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<Vector3> xi(n);  // departure points in cell-centre index coordinates
  bool moves[3] = {false, false, false};
  const Vector3 h = grid_.spacing(), o = grid_.origin();
  for (std::size_t c = 0; c < n; ++c) {
    const Vector3 x = grid_.CellCenter(c);
    const Vector3 u1 = flow_.Velocity(x, t_ + dt);
    const Vector3 xm = x - 0.5 * dt * u1;
    const Vector3 dep = x - dt * flow_.Velocity(xm, t_ + 0.5 * dt);
    if (!grid_.Contains(dep)) ambient_[c] = field_.Evaluate(dep, map_grid_.origin());
    xi[c] = (dep - o).cwiseQuotient(h) - Vector3::Constant(0.5);
    const CellIndex ci = grid_.Unlinear(c);
    const int own[3] = {ci.i, ci.j, ci.k};
    for (int a = 0; a < 3; ++a)
      if (xi[c][a] != static_cast<double>(own[a])) moves[a] = true;
  }
  const int cells[3] = {grid_.nx(), grid_.ny(), grid_.nz()};
  for (int a = 0; a < 3; ++a) taps_[a] = moves[a] ? 4 : 1;
  for (std::size_t c = 0; c < n; ++c) {
    Stencil& s = stencils_[c];
    for (int a = 0; a < 3; ++a) {
      const double base = std::floor(xi[c][a]);
      const int i1 = static_cast<int>(base);
      if (taps_[a] == 1) {
        s.index[a][0] = std::clamp(i1, 0, cells[a] - 1);
        s.weight[a][0] = 1.0;
        continue;
      }
      CubicWeights(xi[c][a] - base, s.weight[a]);
      for (int t = 0; t < 4; ++t) s.index[a][t] = std::clamp(i1 - 1 + t, 0, cells[a] - 1);
    }
  }
  stencil_dt_ = dt;
  stencil_t_ = t_;
}

void TrueOcean::AdvectStep() {
  const std::size_t n = grid_.size();
  const std::size_t sx = 1, sy = static_cast<std::size_t>(grid_.nx()),
                    sz = static_cast<std::size_t>(grid_.nx()) * static_cast<std::size_t>(grid_.ny());
  // The limiter's range comes from the two middle nodes of a moving axis.
  const int lo[3] = {taps_[0] == 4 ? 1 : 0, taps_[1] == 4 ? 1 : 0, taps_[2] == 4 ? 1 : 0};
  const int hi[3] = {taps_[0] == 4 ? 2 : 0, taps_[1] == 4 ? 2 : 0, taps_[2] == 4 ? 2 : 0};
  for (std::size_t c = 0; c < n; ++c) {
    if (!std::isnan(ambient_[c])) {
      next_[c] = ambient_[c];
      continue;
    }
    const Stencil& s = stencils_[c];
    double sum = 0.0;
    double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
    for (int k = 0; k < taps_[2]; ++k) {
      const std::size_t zk = static_cast<std::size_t>(s.index[2][k]) * sz;
      double sum_j = 0.0;
      for (int j = 0; j < taps_[1]; ++j) {
        const std::size_t yj = zk + static_cast<std::size_t>(s.index[1][j]) * sy;
        double sum_i = 0.0;
        for (int i = 0; i < taps_[0]; ++i) {
          const double v = q_[yj + static_cast<std::size_t>(s.index[0][i]) * sx];
          sum_i += s.weight[0][i] * v;
          if (i >= lo[0] && i <= hi[0] && j >= lo[1] && j <= hi[1] && k >= lo[2] && k <= hi[2]) {
            vmin = std::min(vmin, v);
            vmax = std::max(vmax, v);
          }
        }
        sum_j += s.weight[1][j] * sum_i;
      }
      sum += s.weight[2][k] * sum_j;
    }
    next_[c] = std::clamp(sum, vmin, vmax);
  }
  q_.swap(next_);
}

void TrueOcean::Diffuse(double dt) {
  const double kappa = field_.diffusivity_m2_s;
  if (kappa <= 0.0 || dt <= 0.0) return;
  const Vector3 h = grid_.spacing();
  const double inv_h2[3] = {1.0 / (h[0] * h[0]), 1.0 / (h[1] * h[1]), 1.0 / (h[2] * h[2])};
  const double number = kappa * dt * (inv_h2[0] + inv_h2[1] + inv_h2[2]);
  const int sub = std::max(1, static_cast<int>(std::ceil(number / 0.5)));
  const double d = dt / sub;
  const int nx = grid_.nx(), ny = grid_.ny(), nz = grid_.nz();
  for (int s = 0; s < sub; ++s) {
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t c = grid_.Linear({i, j, k});
          const double q = q_[c];
          double lap = 0.0;
          // No flux through the outer faces: a missing neighbour counts as q.
          lap += ((i > 0 ? q_[c - 1] : q) + (i + 1 < nx ? q_[c + 1] : q) - 2.0 * q) * inv_h2[0];
          const std::size_t sy = static_cast<std::size_t>(nx), sz = sy * static_cast<std::size_t>(ny);
          lap += ((j > 0 ? q_[c - sy] : q) + (j + 1 < ny ? q_[c + sy] : q) - 2.0 * q) * inv_h2[1];
          lap += ((k > 0 ? q_[c - sz] : q) + (k + 1 < nz ? q_[c + sz] : q) - 2.0 * q) * inv_h2[2];
          next_[c] = q + kappa * d * lap;
        }
    q_.swap(next_);
  }
}

void TrueOcean::Advance(double t_end) {
  AUVMAP_DEMAND(t_end + 1e-9 >= t_);
  while (t_ + 1e-9 < t_end) {
    const double dt = std::min(field_.time_step_s, t_end - t_);
    const bool rebuild = stencil_dt_ != dt || (!flow_.IsTimeInvariant() && stencil_t_ != t_);
    if (rebuild) BuildStencils(dt);
    AdvectStep();
    Diffuse(dt);
    t_ += dt;
  }
}

double TrueOcean::Sample(const Vector3& p) const {
  if (!grid_.Contains(p)) return field_.Evaluate(p, map_grid_.origin());
  return grid_.InterpolateCentres(q_, p);
}

std::vector<double> TrueOcean::OnMapGrid() const {
  std::vector<double> out(map_grid_.size(), 0.0);
  const int r = refine_;
  for (int k = 0; k < grid_.nz(); ++k)
    for (int j = 0; j < grid_.ny(); ++j)
      for (int i = 0; i < grid_.nx(); ++i)
        out[map_grid_.Linear({i / r, j / r, k / r})] += q_[grid_.Linear({i, j, k})];
  const double children = static_cast<double>(r) * r * r;
  for (double& v : out) v /= children;
  return out;
}

double TrueOcean::Total() const {
  double s = 0.0;
  for (double v : q_) s += v;
  return s * grid_.cell_volume();
}

}  // namespace auvmap::simulator
