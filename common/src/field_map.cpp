#include "auvmap/common/field_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap {
namespace {

using internal::FormatNumber;

// Koren's limited third-order (kappa = 1/3) slope from the upwind-side
// difference dm and the downwind-side difference dp, in Sweby's
// flux-limiter form: phi(r) dp with r = dm / dp.
inline double LimitedSlope(double dm, double dp) {
  if (dm * dp <= 0.0) return 0.0;
  const double a = std::min({2.0 * std::abs(dm), std::abs(dm + 2.0 * dp) / 3.0, 2.0 * std::abs(dp)});
  return dp > 0.0 ? a : -a;
}

// Flux (velocity times face value) through the face between cell L (at axis
// position p - 1) and R (at p) of an axis with n cells, for one quantity q
// with inflow value qb. r is the linear index R would have, s the stride.
inline double FaceFlux(double u, double c, const double* q, std::ptrdiff_t r, std::ptrdiff_t s, int p, int n,
                       double qb) {
  const bool has_l = p >= 1, has_r = p <= n - 1;
  if (u >= 0.0) {
    if (!has_l) return u * qb;
    const double ql = q[r - s];
    const double dm = p >= 2 ? ql - q[r - 2 * s] : 0.0;
    const double dp = has_r ? q[r] - ql : 0.0;
    return u * (ql + 0.5 * (1.0 - c) * LimitedSlope(dm, dp));
  }
  if (!has_r) return u * qb;
  const double qr = q[r];
  const double dm = p <= n - 2 ? qr - q[r + s] : 0.0;
  const double dp = has_l ? q[r - s] - qr : 0.0;
  return u * (qr + 0.5 * (1.0 + c) * LimitedSlope(dm, dp));
}

std::uint64_t Round40(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  constexpr std::uint64_t kDrop = 12;  // 52 - 40 mantissa bits
  bits += std::uint64_t{1} << (kDrop - 1);
  bits &= ~((std::uint64_t{1} << kDrop) - 1);
  return bits;
}

}  // namespace

const char* ToString(RejectReason r) {
  switch (r) {
    case RejectReason::kNone: return "none";
    case RejectReason::kNotFinite: return "not finite";
    case RejectReason::kBadNoiseVariance: return "bad noise variance";
    case RejectReason::kOutsideGrid: return "outside grid";
    case RejectReason::kBadCovariance: return "bad position covariance";
    case RejectReason::kNoMassInside: return "no position mass inside grid";
  }
  return "?";
}

void FieldMapConfig::ValidateOrThrow(const std::string& prefix) const {
  auto bad = [&](const char* field, double v, const char* rule) {
    throw InputError(prefix + "." + field + " = " + FormatNumber(v) + ": " + rule);
  };
  if (!std::isfinite(prior_mean)) bad("prior_mean", prior_mean, "must be finite");
  if (!std::isfinite(prior_variance) || prior_variance <= 0.0) bad("prior_variance", prior_variance, "must be finite and > 0");
  if (!std::isfinite(process_noise) || process_noise < 0.0) bad("process_noise", process_noise, "must be finite and >= 0");
  if (!std::isfinite(diffusivity_m2_s) || diffusivity_m2_s < 0.0)
    bad("diffusivity_m2_s", diffusivity_m2_s, "must be finite and >= 0");
  if (!(max_courant > 0.0 && max_courant <= 1.0)) bad("max_courant", max_courant, "must be in (0, 1]");
}

FieldMap::FieldMap(const Grid3& grid, const FieldMapConfig& config)
    : grid_(grid), config_(config), mass_(config.position_mass) {
  config_.ValidateOrThrow();
  info_.assign(grid_.size(), 1.0 / config_.prior_variance);
  y_.assign(grid_.size(), config_.prior_mean / config_.prior_variance);
}

void FieldMap::SetCell(std::size_t cell, double estimate, double variance) {
  AUVMAP_DEMAND(cell < grid_.size());
  if (!std::isfinite(estimate)) throw InputError("estimate = " + FormatNumber(estimate) + ": must be finite");
  if (!std::isfinite(variance) || variance <= 0.0)
    throw InputError("variance = " + FormatNumber(variance) + ": must be finite and > 0");
  info_[cell] = 1.0 / variance;
  y_[cell] = estimate / variance;
}

UpdateResult FieldMap::Update(const PointMeasurement& m) {
  UpdateResult result;
  auto reject = [&](RejectReason reason, std::string message) {
    result.status = UpdateStatus::kRejected;
    result.reason = reason;
    result.message = std::move(message);
    return result;
  };
  if (!std::isfinite(m.value) || !std::isfinite(m.t_s))
    return reject(RejectReason::kNotFinite, "value = " + FormatNumber(m.value) + ", t_s = " + FormatNumber(m.t_s) + ": must be finite");
  if (!std::isfinite(m.noise_variance) || m.noise_variance <= 0.0)
    return reject(RejectReason::kBadNoiseVariance,
                  "noise_variance = " + FormatNumber(m.noise_variance) + ": must be finite and > 0");
  std::string why;
  switch (mass_.Compute(grid_, m.p_W, m.p_cov, masses_, &why)) {
    case PositionMassStatus::kOk: break;
    case PositionMassStatus::kNotFinite: return reject(RejectReason::kNotFinite, why);
    case PositionMassStatus::kOutsideGrid: return reject(RejectReason::kOutsideGrid, why);
    case PositionMassStatus::kNotPositiveDefinite: return reject(RejectReason::kBadCovariance, why);
    case PositionMassStatus::kNoMassInside: return reject(RejectReason::kNoMassInside, why);
  }
  const double r = m.noise_variance;
  double predicted = 0.0;
  for (const CellMass& cm : masses_) {
    const double info = info_[cm.cell];
    const double b = 1.0 / info;
    const double theta = y_[cm.cell] * b;
    predicted += cm.mass * theta;
    const double gain = b / (b + r);  // 1 / (1 + R / B)
    const double theta_post = theta + cm.mass * gain * (m.value - theta);
    const double b_post = b - cm.mass * b * gain;  // B - P B^2 / (B + R), eq. 5 corrected
    info_[cm.cell] = 1.0 / b_post;
    y_[cm.cell] = theta_post / b_post;
  }
  result.cells_touched = masses_.size();
  result.predicted_value = predicted;
  return result;
}

std::vector<UpdateResult> FieldMap::UpdateBatch(const std::vector<PointMeasurement>& batch) {
  std::vector<std::size_t> order(batch.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const PointMeasurement& x = batch[a];
    const PointMeasurement& y = batch[b];
    if (x.t_s != y.t_s) return x.t_s < y.t_s;
    if (x.origin != y.origin) return x.origin < y.origin;
    return x.seq < y.seq;
  });
  std::vector<UpdateResult> results(batch.size());
  for (std::size_t idx : order) results[idx] = Update(batch[idx]);
  return results;
}

PredictResult FieldMap::Predict(const FaceVelocities& faces, double dt_s) {
  AUVMAP_DEMAND(faces.grid == grid_);
  AUVMAP_DEMAND(std::isfinite(dt_s) && dt_s >= 0.0);
  PredictResult result;
  if (dt_s == 0.0) return result;
  const double courant = faces.MaxCourant(dt_s);
  const Vector3& h = grid_.spacing();
  const double diffusion_number =
      config_.diffusivity_m2_s * dt_s * 2.0 * (1.0 / (h[0] * h[0]) + 1.0 / (h[1] * h[1]) + 1.0 / (h[2] * h[2]));
  // Explicit diffusion is monotone for a diffusion number <= 1; keep half.
  const double need = std::max(courant / config_.max_courant, diffusion_number / 0.5);
  const int substeps = std::max(1, static_cast<int>(std::ceil(need - 1e-12)));
  const double dt = dt_s / substeps;
  if (courant > 0.0 || config_.diffusivity_m2_s > 0.0)
    for (int s = 0; s < substeps; ++s) Transport(faces, dt);
  result.substeps = substeps;
  result.courant = courant / substeps;

  // Process noise: B += q dt, i.e. I *= 1 / (1 + q dt I), Theta unchanged,
  // never less known than the prior.
  const double growth = config_.process_noise * dt_s;
  const double info_floor = 1.0 / config_.prior_variance;
  if (growth > 0.0) {
    for (std::size_t c = 0; c < info_.size(); ++c) {
      const double f = 1.0 / (1.0 + growth * info_[c]);
      const double info = info_[c] * f;
      if (info >= info_floor) {
        info_[c] = info;
        y_[c] *= f;
      } else {
        y_[c] *= info_floor / info_[c];
        info_[c] = info_floor;
      }
    }
  }
  return result;
}

void FieldMap::Transport(const FaceVelocities& faces, double dt) {
  const int nx = grid_.nx(), ny = grid_.ny(), nz = grid_.nz();
  const Vector3& h = grid_.spacing();
  const double cx = dt / h[0], cy = dt / h[1], cz = dt / h[2];
  const double kx = config_.diffusivity_m2_s * dt / (h[0] * h[0]);
  const double ky = config_.diffusivity_m2_s * dt / (h[1] * h[1]);
  const double kz = config_.diffusivity_m2_s * dt / (h[2] * h[2]);
  const double qb_info = 1.0 / config_.prior_variance;
  const double qb_y = config_.prior_mean / config_.prior_variance;
  const std::ptrdiff_t sy = nx, sz = static_cast<std::ptrdiff_t>(nx) * ny;
  const std::size_t plane = static_cast<std::size_t>(sz);

  info_next_.resize(info_.size());
  y_next_.resize(y_.size());
  // Scratch: x-face fluxes of one row, y-face fluxes of the previous row,
  // z-face fluxes of the previous plane (two quantities each).
  plane_flux_.assign(2 * static_cast<std::size_t>(nx + 1) + 2 * static_cast<std::size_t>(nx) + 2 * plane, 0.0);
  double* fx_i = plane_flux_.data();
  double* fx_y = fx_i + (nx + 1);
  double* fy_i = fx_y + (nx + 1);
  double* fy_y = fy_i + nx;
  double* fz_i = fy_y + nx;
  double* fz_y = fz_i + plane;
  const double* qi = info_.data();
  const double* qy = y_.data();

  // z-faces at k = 0 (the top boundary).
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t col = static_cast<std::size_t>(i + nx * j);
      const double u = faces.uz[faces.IndexZ(i, j, 0)];
      const auto r = static_cast<std::ptrdiff_t>(col);
      fz_i[col] = FaceFlux(u, u * cz, qi, r, sz, 0, nz, qb_info);
      fz_y[col] = FaceFlux(u, u * cz, qy, r, sz, 0, nz, qb_y);
    }
  for (int k = 0; k < nz; ++k) {
    // y-faces at j = 0 of this plane.
    for (int i = 0; i < nx; ++i) {
      const double u = faces.uy[faces.IndexY(i, 0, k)];
      const auto r = static_cast<std::ptrdiff_t>(i) + sz * k;
      fy_i[i] = FaceFlux(u, u * cy, qi, r, sy, 0, ny, qb_info);
      fy_y[i] = FaceFlux(u, u * cy, qy, r, sy, 0, ny, qb_y);
    }
    for (int j = 0; j < ny; ++j) {
      const std::ptrdiff_t row = sy * j + sz * k;
      for (int f = 0; f <= nx; ++f) {
        const double u = faces.ux[faces.IndexX(f, j, k)];
        fx_i[f] = FaceFlux(u, u * cx, qi, row + f, 1, f, nx, qb_info);
        fx_y[f] = FaceFlux(u, u * cx, qy, row + f, 1, f, nx, qb_y);
      }
      for (int i = 0; i < nx; ++i) {
        const std::ptrdiff_t n = row + i;
        const std::size_t col = static_cast<std::size_t>(i + nx * j);
        const double uy_hi = faces.uy[faces.IndexY(i, j + 1, k)];
        const double uz_hi = faces.uz[faces.IndexZ(i, j, k + 1)];
        const double fy_i_hi = FaceFlux(uy_hi, uy_hi * cy, qi, n + sy, sy, j + 1, ny, qb_info);
        const double fy_y_hi = FaceFlux(uy_hi, uy_hi * cy, qy, n + sy, sy, j + 1, ny, qb_y);
        const double fz_i_hi = FaceFlux(uz_hi, uz_hi * cz, qi, n + sz, sz, k + 1, nz, qb_info);
        const double fz_y_hi = FaceFlux(uz_hi, uz_hi * cz, qy, n + sz, sz, k + 1, nz, qb_y);
        const double div = cx * (faces.ux[faces.IndexX(i + 1, j, k)] - faces.ux[faces.IndexX(i, j, k)]) +
                           cy * (uy_hi - faces.uy[faces.IndexY(i, j, k)]) +
                           cz * (uz_hi - faces.uz[faces.IndexZ(i, j, k)]);
        const double a_i = qi[n], a_y = qy[n];
        double new_i = a_i - cx * (fx_i[i + 1] - fx_i[i]) - cy * (fy_i_hi - fy_i[i]) - cz * (fz_i_hi - fz_i[col]) +
                       a_i * div;
        double new_y = a_y - cx * (fx_y[i + 1] - fx_y[i]) - cy * (fy_y_hi - fy_y[i]) - cz * (fz_y_hi - fz_y[col]) +
                       a_y * div;
        if (config_.diffusivity_m2_s > 0.0) {
          auto lap = [&](const double* q) {
            const double c0 = q[n];
            const double xm = i > 0 ? q[n - 1] : c0, xp = i < nx - 1 ? q[n + 1] : c0;
            const double ym = j > 0 ? q[n - sy] : c0, yp = j < ny - 1 ? q[n + sy] : c0;
            const double zm = k > 0 ? q[n - sz] : c0, zp = k < nz - 1 ? q[n + sz] : c0;
            return kx * (xm + xp - 2.0 * c0) + ky * (ym + yp - 2.0 * c0) + kz * (zm + zp - 2.0 * c0);
          };
          new_i += lap(qi);
          new_y += lap(qy);
        }
        info_next_[static_cast<std::size_t>(n)] = new_i;
        y_next_[static_cast<std::size_t>(n)] = new_y;
        fy_i[i] = fy_i_hi;
        fy_y[i] = fy_y_hi;
        fz_i[col] = fz_i_hi;
        fz_y[col] = fz_y_hi;
      }
    }
  }
  info_.swap(info_next_);
  y_.swap(y_next_);
}

double FieldMap::RegionInformation(double r_ref) const {
  AUVMAP_DEMAND(r_ref > 0.0);
  const double cap = 1.0 / r_ref;
  double sum = 0.0;
  for (double v : info_) sum += std::min(v, cap);
  return sum;
}

double FieldMap::MeanVariance() const {
  double sum = 0.0;
  for (double v : info_) sum += 1.0 / v;
  return sum / static_cast<double>(info_.size());
}

std::uint64_t FieldMap::Checksum() const {
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a 64 offset basis
  auto mix = [&](std::uint64_t word) {
    for (int b = 0; b < 8; ++b) {
      hash ^= (word >> (8 * b)) & 0xffu;
      hash *= 1099511628211ull;  // FNV-1a 64 prime
    }
  };
  mix(grid_.size());
  for (std::size_t c = 0; c < info_.size(); ++c) {
    mix(Round40(y_[c] / info_[c]));
    mix(Round40(1.0 / info_[c]));
  }
  return hash;
}

}  // namespace auvmap
