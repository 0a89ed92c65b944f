#include "auvmap/common/field_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>


#include "auvmap/common/demand.hpp"
#include "auvmap/common/fnv.hpp"
#include "auvmap/common/format.hpp"
#include "transport_wide.hpp"

namespace auvmap {
namespace {

using internal::FormatNumber;

// Hot loops get one clone per x86-64 level (AVX-512, AVX2, baseline) and
// the loader picks the best the CPU has. No clone fuses multiply-adds (the
// library builds with -ffp-contract=off), so every clone rounds alike and
// the map's checksum stays the same on every machine.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(AUVMAP_NO_CLONES)
#define AUVMAP_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define AUVMAP_VECTOR_CLONES
#endif

// Koren's limited third-order (kappa = 1/3) slope, halved, from the
// upwind-side difference dm and the downwind-side difference dp: the face
// value is q_upwind + (1 - |c|) * HalfSlope(dm, dp), Sweby's form
// q_upwind + 0.5 (1 - |c|) phi(r) dp with r = dm / dp and
// phi(r) = max(0, min(2 r, (1 + 2 r) / 3, 2)). Written without branches so
// row loops vectorise: flip both differences so that dp >= 0, then
// phi(r) dp / 2 = max(0, min(dm, (dm + 2 dp) / 6, dp)).
inline double HalfSlope(double dm, double dp) {
  const double s = std::copysign(1.0, dp);
  const double a = dm * s, b = std::abs(dp);
  double m = a < b ? a : b;
  const double t = (a + 2.0 * b) * (1.0 / 6.0);
  m = t < m ? t : m;
  m = m > 0.0 ? m : 0.0;
  return m * s;
}

// The face value of an interior face (two cells on each side: lo2 lo1 |
// face | hi1 hi2) for flow toward +axis (pos) or -axis, with k = 1 - |c|.
inline double FaceValue(bool pos, double k, double lo2, double lo1, double hi1, double hi2) {
  const double qu = pos ? lo1 : hi1;
  const double qd = pos ? hi1 : lo1;
  const double quu = pos ? lo2 : hi2;
  return qu + k * HalfSlope(qu - quu, qd - qu);
}

// The same for any face, near the boundary too: the face between cell L (at
// axis position p - 1) and R (at p) of an axis with n cells. r is the linear
// index R would have, s the axis stride, qb the value of inflowing water.
// A missing far neighbour makes the slope zero (first order at the edge).
inline double EdgeFlux(double c, const double* q, std::ptrdiff_t r, std::ptrdiff_t s, int p, int n, double qb) {
  const bool has_l = p >= 1, has_r = p <= n - 1;
  if (c >= 0.0) {
    if (!has_l) return c * qb;
    const double ql = q[r - s];
    const double dm = p >= 2 ? ql - q[r - 2 * s] : 0.0;
    const double dp = has_r ? q[r] - ql : 0.0;
    return c * (ql + (1.0 - c) * HalfSlope(dm, dp));
  }
  if (!has_r) return c * qb;
  const double qr = q[r];
  const double dm = p <= n - 2 ? qr - q[r + s] : 0.0;
  const double dp = has_l ? q[r - s] - qr : 0.0;
  return c * (qr + (1.0 + c) * HalfSlope(dm, dp));
}

// EdgeFlux for a row of n faces that share their axis position (the y or z
// faces next to the grid's boundary): ll, l, r, rr are the rows at axis
// positions p - 2 .. p + 1, each flagged whether it exists (a missing row's
// pointer may be any readable row; its values are not used). Both upwind
// directions are computed and one is selected, so the loop vectorises; the
// selected arithmetic is EdgeFlux's.
AUVMAP_VECTOR_CLONES
void EdgeRow(int n, const double* __restrict c, const double* ll, const double* l, const double* r, const double* rr,
             bool has_ll, bool has_l, bool has_r, bool has_rr, double qb, double* __restrict out) {
  // The row's flags as factors 0 or 1: x * 1 and x + 0 are exact, so the
  // arithmetic stays EdgeFlux's while the loop has no branch.
  const double wll = has_ll ? 1.0 : 0.0, wl = has_l ? 1.0 : 0.0, wr = has_r ? 1.0 : 0.0, wrr = has_rr ? 1.0 : 0.0;
  const double bl = has_l ? 0.0 : qb, br = has_r ? 0.0 : qb;
  for (int t = 0; t < n; ++t) {
    const double ct = c[t];
    const double vll = ll[t], vl = l[t], vr = r[t], vrr = rr[t];
    const double pos = wl * (vl + (1.0 - ct) * HalfSlope(wll * (vl - vll), wr * (vr - vl))) + bl;
    const double neg = wr * (vr + (1.0 + ct) * HalfSlope(wrr * (vr - vrr), wl * (vl - vr))) + br;
    out[t] = ct * (ct >= 0.0 ? pos : neg);
  }
}

// The same for the faces at axis position p of an axis with `cells` cells
// and stride s, the cell at p having linear index `base` (+ t along the row).
inline void EdgeRowAt(int n, const double* c, const double* q, std::ptrdiff_t base, std::ptrdiff_t s, int p,
                      int cells, double qb, double* out) {
  const bool has_ll = p >= 2, has_l = p >= 1, has_r = p <= cells - 1, has_rr = p <= cells - 2;
  const double* any = q + (has_r ? base : base - s);  // a row that exists
  EdgeRow(n, c, has_ll ? q + base - 2 * s : any, has_l ? q + base - s : any, has_r ? q + base : any,
          has_rr ? q + base + s : any, has_ll, has_l, has_r, has_rr, qb, out);
}

// Fluxes (c times the face value) of both tracers through n interior faces
// in a row: face t lies between cells base + t - s and base + t of q[0] and
// q[1], s being the axis stride.
AUVMAP_VECTOR_CLONES
void FluxRow(int n, const double* __restrict c, const double* q0, const double* q1, std::ptrdiff_t base,
             std::ptrdiff_t s, double* __restrict out0, double* __restrict out1) {
  const double* a = q0 + base;
  const double* b = q1 + base;
  for (int t = 0; t < n; ++t) {
    const double ct = c[t];
    const bool pos = ct >= 0.0;
    const double k = 1.0 - std::abs(ct);
    out0[t] = ct * FaceValue(pos, k, a[t - 2 * s], a[t - s], a[t], a[t + s]);
    out1[t] = ct * FaceValue(pos, k, b[t - 2 * s], b[t - s], b[t], b[t + s]);
  }
}

// The face fluxes and Courant numbers around one row of n cells: x faces
// (n + 1, the row's own), y and z faces below (lo) and above (hi) each cell.
struct RowFaces {
  const double* fx[2];
  const double* fy_lo[2];
  const double* fy_hi[2];
  const double* fz_lo[2];
  const double* fz_hi[2];
  const double* cx;
  const double* cy_lo;
  const double* cy_hi;
  const double* cz_lo;
  const double* cz_hi;
};

// Finite-volume update of both tracers in one row:
// q' = q - div(F) + q div(c), the last term keeping a uniform state uniform
// where the sampled flow has a discrete divergence. Without vertical motion
// the z terms are left out, which rounds alike: their fluxes and Courant
// numbers are zero.
template <bool kVertical>
__attribute__((always_inline)) inline void CombineRowOf(int n, const double* __restrict qi,
                                                        const double* __restrict qy, const RowFaces& f,
                                                        double* __restrict oi, double* __restrict oy) {
  const double* __restrict cx = f.cx;
  const double* __restrict cyl = f.cy_lo;
  const double* __restrict cyh = f.cy_hi;
  const double* __restrict czl = f.cz_lo;
  const double* __restrict czh = f.cz_hi;
  const double* __restrict fxi = f.fx[0];
  const double* __restrict fxy = f.fx[1];
  const double* __restrict fyli = f.fy_lo[0];
  const double* __restrict fyly = f.fy_lo[1];
  const double* __restrict fyhi = f.fy_hi[0];
  const double* __restrict fyhy = f.fy_hi[1];
  const double* __restrict fzli = f.fz_lo[0];
  const double* __restrict fzly = f.fz_lo[1];
  const double* __restrict fzhi = f.fz_hi[0];
  const double* __restrict fzhy = f.fz_hi[1];
  for (int t = 0; t < n; ++t) {
    double div = (cx[t + 1] - cx[t]) + (cyh[t] - cyl[t]);
    double di = qi[t] - (fxi[t + 1] - fxi[t]) - (fyhi[t] - fyli[t]);
    double dy = qy[t] - (fxy[t + 1] - fxy[t]) - (fyhy[t] - fyly[t]);
    if constexpr (kVertical) {
      div = div + (czh[t] - czl[t]);
      di = di - (fzhi[t] - fzli[t]);
      dy = dy - (fzhy[t] - fzly[t]);
    }
    oi[t] = di + qi[t] * div;
    oy[t] = dy + qy[t] * div;
  }
}

AUVMAP_VECTOR_CLONES
void CombineRow(int n, const double* __restrict qi, const double* __restrict qy, const RowFaces& f,
                double* __restrict oi, double* __restrict oy) {
  CombineRowOf<true>(n, qi, qy, f, oi, oy);
}

AUVMAP_VECTOR_CLONES
void CombineRowXY(int n, const double* __restrict qi, const double* __restrict qy, const RowFaces& f,
                  double* __restrict oi, double* __restrict oy) {
  CombineRowOf<false>(n, qi, qy, f, oi, oy);
}

// Explicit diffusion of one row of n cells added to `out`; the neighbour
// rows are the row itself at the grid's faces (no flux through the walls).
AUVMAP_VECTOR_CLONES
void DiffuseRow(int n, const double* __restrict q, const double* __restrict ym, const double* __restrict yp,
                const double* __restrict zm, const double* __restrict zp, double kx, double ky, double kz,
                double* __restrict out) {
  auto at = [&](int t, double xm, double xp) {
    const double c0 = q[t];
    return kx * (xm + xp - 2.0 * c0) + ky * (ym[t] + yp[t] - 2.0 * c0) + kz * (zm[t] + zp[t] - 2.0 * c0);
  };
  if (n == 1) {
    out[0] += at(0, q[0], q[0]);
    return;
  }
  out[0] += at(0, q[0], q[1]);
  for (int t = 1; t < n - 1; ++t) out[t] += at(t, q[t - 1], q[t + 1]);
  out[n - 1] += at(n - 1, q[n - 2], q[n - 1]);
}

// A process noise `growth` (B += growth) on a cell of information I:
// g = 1 + growth I, inv = 1 / (I g), and the new information
// next = I / (1 + growth I), with one division.
struct Noised {
  double g, inv, next;
};
inline Noised Noise(double i, double growth) {
  const double g = 1.0 + growth * i;
  const double inv = 1.0 / (i * g);
  return {g, inv, i * (i * inv)};
}

// Process noise over n cells: B += growth, i.e. I' = I / (1 + growth I),
// Theta unchanged, never less known than the prior (I >= floor). One
// division per cell.
AUVMAP_VECTOR_CLONES
void NoiseRow(std::size_t n, double growth, double floor, double* __restrict info, double* __restrict y) {
  for (std::size_t t = 0; t < n; ++t) {
    const double i = info[t];
    const Noised d = Noise(i, growth);
    const double keep_factor = i * d.inv, floor_factor = floor * (d.g * d.inv);
    const bool keep = d.next >= floor;
    y[t] *= keep ? keep_factor : floor_factor;
    info[t] = keep ? d.next : floor;
  }
}

// The last pass over a transported row: y of magnitude below
// kSmallestEstimate becomes zero (see transport_wide.hpp). (Folded into
// NoiseRow's loop, the two selects compile to a chain of mask moves three
// times as slow.)
AUVMAP_VECTOR_CLONES
void FlushRow(std::size_t n, double* __restrict y) {
  for (std::size_t t = 0; t < n; ++t) y[t] = std::abs(y[t]) < internal::kSmallestEstimate ? 0.0 : y[t];
}

// Rows per slab of the vertical transport (see Transport): a slab's live
// planes, 96 bytes per cell of a slab's plane, in half the L2 cache; at
// least 2 rows, so a slab's first faces only read rows of the slab before.
int SlabRows(const TransportTuning& tuning, int nx, int ny) {
  const std::size_t fit = tuning.l2_cache_bytes / 2 / (96 * static_cast<std::size_t>(nx));
  const int rows =
      tuning.slab_rows > 0 ? tuning.slab_rows : static_cast<int>(std::min<std::size_t>(fit, static_cast<std::size_t>(ny)));
  return std::clamp(rows, std::min(2, ny), ny);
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

bool WideTransportKernelsAvailable() { return internal::WideKernelsAvailable(); }

const char* ToString(RejectReason r) {
  switch (r) {
    case RejectReason::kNone: return "none";
    case RejectReason::kNotFinite: return "not finite";
    case RejectReason::kBadNoiseVariance: return "bad noise variance";
    case RejectReason::kOutsideGrid: return "outside grid";
    case RejectReason::kBadCovariance: return "bad position covariance";
    case RejectReason::kNoMassInside: return "no position mass inside grid";
    case RejectReason::kOnLand: return "on land";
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
  if (!(flow_uncertainty_m_s >= 0.0 && flow_uncertainty_m_s <= 5.0))
    bad("flow_uncertainty_m_s", flow_uncertainty_m_s, "must be in [0, 5] m/s");
  if (!(flow_error_time_s >= 0.0 && flow_error_time_s <= 86400.0))
    bad("flow_error_time_s", flow_error_time_s, "must be in [0, 86400] s (0: one cell's crossing)");
  if (transport.slab_rows < 0)
    throw InputError(prefix + ".transport.slab_rows = " + std::to_string(transport.slab_rows) + ": must be >= 0");
  if (transport.l2_cache_bytes == 0) throw InputError(prefix + ".transport.l2_cache_bytes = 0: must be > 0");
}

FieldMap::FieldMap(const Grid3& grid, const FieldMapConfig& config)
    : grid_(grid), config_(config), mass_(config.position_mass) {
  config_.ValidateOrThrow();
  nx_ = static_cast<std::size_t>(grid_.nx());
  stride_ = LinedDoubles(nx_);
  const std::size_t slots = grid_.size() / nx_ * stride_;
  info_.assign(slots, 1.0 / config_.prior_variance);
  y_.assign(slots, config_.prior_mean / config_.prior_variance);
  if (config_.flow_uncertainty_m_s > 0.0) age_.assign(slots, 0.0);
}

FieldMap::State FieldMap::SaveState() const {
  State s;
  SaveState(s);
  return s;
}

void FieldMap::SaveState(State& s) const {
  s.info.resize(grid_.size());
  s.y.resize(grid_.size());
  s.age.resize(age_.empty() ? 0 : grid_.size());
  ForEachRow([&](std::size_t cell, std::size_t slot) {
    std::copy_n(info_.data() + slot, nx_, s.info.data() + cell);
    std::copy_n(y_.data() + slot, nx_, s.y.data() + cell);
    if (!age_.empty()) std::copy_n(age_.data() + slot, nx_, s.age.data() + cell);
  });
}

void FieldMap::SetCell(std::size_t cell, double estimate, double variance) {
  AUVMAP_DEMAND(cell < grid_.size());
  if (!std::isfinite(estimate)) throw InputError("estimate = " + FormatNumber(estimate) + ": must be finite");
  if (!std::isfinite(variance) || variance <= 0.0)
    throw InputError("variance = " + FormatNumber(variance) + ": must be finite and > 0");
  info_[Slot(cell)] = 1.0 / variance;
  y_[Slot(cell)] = estimate / variance;
  if (!age_.empty()) age_[Slot(cell)] = 0.0;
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
  if (!land_.empty() && !WaterMassOnly()) {
    return reject(RejectReason::kOnLand, "position " + FormatNumber(m.p_W.x()) + ", " + FormatNumber(m.p_W.y()) + ", " +
                                             FormatNumber(m.p_W.z()) + ": its position mass lies on land only");
  }
  const double r = m.noise_variance;
  double predicted = 0.0;
  for (const CellMass& cm : masses_) {
    const std::size_t slot = Slot(cm.cell);
    const double info = info_[slot];
    const double b = 1.0 / info;
    const double theta = y_[slot] * b;
    predicted += cm.mass * theta;
    const double gain = b / (b + r);  // 1 / (1 + R / B)
    const double theta_post = theta + cm.mass * gain * (m.value - theta);
    const double b_post = b - cm.mass * b * gain;  // B - P B^2 / (B + R), eq. 5 corrected
    info_[slot] = 1.0 / b_post;
    y_[slot] = theta_post / b_post;
    // The information-weighted age of what the cell knows above the prior:
    // the new sample's is 0.
    if (!age_.empty()) {
      const double floor = 1.0 / config_.prior_variance, known = info_[slot] - floor;
      if (known > 0.0) age_[slot] *= std::max(0.0, info - floor) / known;
    }
  }
  result.cells_touched = masses_.size();
  result.predicted_value = predicted;
  return result;
}

bool CanonicalBefore(const PointMeasurement& x, const PointMeasurement& y) {
  if (x.t_s != y.t_s) return x.t_s < y.t_s;
  if (x.origin != y.origin) return x.origin < y.origin;
  return x.seq < y.seq;
}

void FieldMap::RestoreState(const State& s) {
  AUVMAP_DEMAND(s.info.size() == grid_.size() && s.y.size() == grid_.size());
  AUVMAP_DEMAND(s.age.size() == (age_.empty() ? 0 : grid_.size()));
  ForEachRow([&](std::size_t cell, std::size_t slot) {
    std::copy_n(s.info.data() + cell, nx_, info_.data() + slot);
    std::copy_n(s.y.data() + cell, nx_, y_.data() + slot);
    if (!age_.empty()) std::copy_n(s.age.data() + cell, nx_, age_.data() + slot);
  });
}

std::vector<UpdateResult> FieldMap::UpdateBatch(const std::vector<PointMeasurement>& batch) {
  std::vector<std::size_t> order(batch.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return CanonicalBefore(batch[a], batch[b]); });
  std::vector<UpdateResult> results(batch.size());
  for (std::size_t idx : order) results[idx] = Update(batch[idx]);
  return results;
}

FlowStep::FlowStep(const FaceVelocities& faces, double dt_s, const FieldMapConfig& config)
    : grid_(faces.grid), dt_s_(dt_s), diffusivity_m2_s_(config.diffusivity_m2_s), max_courant_(config.max_courant) {
  AUVMAP_DEMAND(std::isfinite(dt_s) && dt_s >= 0.0);
  AUVMAP_DEMAND(config.max_courant > 0.0 && config.diffusivity_m2_s >= 0.0);
  if (dt_s == 0.0) return;
  const double courant = faces.MaxCourant(dt_s);
  const Vector3& h = grid_.spacing();
  const double diffusion_number =
      diffusivity_m2_s_ * dt_s * 2.0 * (1.0 / (h[0] * h[0]) + 1.0 / (h[1] * h[1]) + 1.0 / (h[2] * h[2]));
  // Explicit diffusion is monotone for a diffusion number <= 1; keep half.
  const double need = std::max(courant / max_courant_, diffusion_number / 0.5);
  substeps_ = std::max(1, static_cast<int>(std::ceil(need - 1e-12)));
  courant_ = courant / substeps_;
  const double dt = dt_s / substeps_;
  // Rows of len faces, each padded to LinedDoubles(len) with zeros.
  const std::size_t nx = static_cast<std::size_t>(grid_.nx());
  auto scale = [&](const std::vector<double>& u, std::size_t len, double factor, AlignedVector<double>& c, bool& moves) {
    const std::size_t stride = LinedDoubles(len);
    c.assign(u.size() / len * stride, 0.0);
    double largest = 0.0;
    for (std::size_t r = 0; r < u.size() / len; ++r)
      for (std::size_t e = 0; e < len; ++e) {
        const double v = u[r * len + e] * factor;
        c[r * stride + e] = v;
        largest = std::max(largest, std::abs(v));
      }
    moves = largest > 0.0;
  };
  scale(faces.ux, nx + 1, dt / h[0], cx_, moves_[0]);
  scale(faces.uy, nx, dt / h[1], cy_, moves_[1]);
  scale(faces.uz, nx, dt / h[2], cz_, moves_[2]);
  // Keep one layer of an axis whose every layer equals the first.
  const int nz = grid_.nz();
  auto keep_one_layer = [](AlignedVector<double>& c, std::size_t layer, std::size_t layers) {
    for (std::size_t k = 1; k < layers; ++k)
      if (!std::equal(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(layer),
                      c.begin() + static_cast<std::ptrdiff_t>(layer * k)))
        return false;
    c.resize(layer);
    c.shrink_to_fit();
    return true;
  };
  const std::size_t layers = static_cast<std::size_t>(nz);
  layered_[0] = !keep_one_layer(cx_, cx_.size() / layers, layers);
  layered_[1] = !keep_one_layer(cy_, cy_.size() / layers, layers);
  if (moves_[2])
    layered_[2] = !keep_one_layer(cz_, cz_.size() / (layers + 1), layers + 1);
  else
    cz_.clear();
  auto kinds = [](const AlignedVector<double>& c, std::size_t len, std::vector<signed char>& kind) {
    const std::size_t stride = LinedDoubles(len);
    kind.resize(c.size() / stride);
    for (std::size_t r = 0; r < kind.size(); ++r) {
      bool pos = false, neg = false;
      for (std::size_t e = r * stride; e < r * stride + len; ++e) (c[e] >= 0.0 ? pos : neg) = true;
      kind[r] = static_cast<signed char>(neg ? (pos ? 0 : -1) : 1);
    }
  };
  kinds(cx_, nx + 1, kx_);
  kinds(cy_, nx, ky_);
  kinds(cz_, nx, kz_);
  if (config.flow_uncertainty_m_s > 0.0) CellShifts(faces, dt_s);
}

void FlowStep::CellShifts(const FaceVelocities& faces, double dt_s) {
  const Vector3& h = grid_.spacing();
  cell_shift_.resize(3 * grid_.size());
  std::size_t n = 0;
  for (int k = 0; k < grid_.nz(); ++k)
    for (int j = 0; j < grid_.ny(); ++j)
      for (int i = 0; i < grid_.nx(); ++i, n += 3) {
        const double ux = 0.5 * (faces.ux[faces.IndexX(i, j, k)] + faces.ux[faces.IndexX(i + 1, j, k)]);
        const double uy = 0.5 * (faces.uy[faces.IndexY(i, j, k)] + faces.uy[faces.IndexY(i, j + 1, k)]);
        const double uz = 0.5 * (faces.uz[faces.IndexZ(i, j, k)] + faces.uz[faces.IndexZ(i, j, k + 1)]);
        cell_shift_[n] = static_cast<float>(ux * dt_s / h[0]);
        cell_shift_[n + 1] = static_cast<float>(uy * dt_s / h[1]);
        cell_shift_[n + 2] = static_cast<float>(uz * dt_s / h[2]);
      }
}

PredictResult FieldMap::Predict(const FaceVelocities& faces, double dt_s) {
  AUVMAP_DEMAND(faces.grid == grid_);
  return Predict(FlowStep(faces, dt_s, config_));
}

PredictResult FieldMap::Predict(const FlowStep& step) {
  AUVMAP_DEMAND(step.grid_ == grid_);
  AUVMAP_DEMAND(step.diffusivity_m2_s_ == config_.diffusivity_m2_s && step.max_courant_ == config_.max_courant);
  PredictResult result;
  if (step.dt_s_ == 0.0) return result;
  result.substeps = step.substeps_;
  result.courant = step.courant_;
  const double growth = config_.process_noise * step.dt_s_;
  if (step.courant_ > 0.0 || config_.diffusivity_m2_s > 0.0) {
    for (int s = 0; s < step.substeps_; ++s) Transport(step, s + 1 == step.substeps_ ? growth : 0.0);
  } else if (growth > 0.0) {
    ForEachRow([&](std::size_t, std::size_t slot) {
      NoiseRow(nx_, growth, 1.0 / config_.prior_variance, info_.data() + slot, y_.data() + slot);
    });
  }
  if (config_.flow_uncertainty_m_s > 0.0) {
    CarryAge(step);
    FlowUncertaintyNoise(step.dt_s_);
  }
  ResetLand();
  return result;
}

void FieldMap::SetLand(const std::vector<std::uint8_t>& land) {
  AUVMAP_DEMAND(land.empty() || land.size() == grid_.size());
  land_cells_.clear();
  for (std::size_t c = 0; c < land.size(); ++c)
    if (land[c] != 0) land_cells_.push_back(c);
  land_ = land_cells_.empty() ? std::vector<std::uint8_t>{} : land;
  ResetLand();
}

void FieldMap::ResetLand() {
  const double floor = 1.0 / config_.prior_variance;
  for (std::size_t c : land_cells_) {
    info_[Slot(c)] = floor;
    y_[Slot(c)] = config_.prior_mean * floor;
    if (!age_.empty()) age_[Slot(c)] = 0.0;
  }
}

bool FieldMap::WaterMassOnly() {
  double total = 0.0, water = 0.0;
  for (const CellMass& cm : masses_) {
    total += cm.mass;
    if (!IsLand(cm.cell)) water += cm.mass;
  }
  if (!(water > 1e-9 * total)) return false;
  const double scale = total / water;
  masses_.erase(std::remove_if(masses_.begin(), masses_.end(), [&](const CellMass& cm) { return IsLand(cm.cell); }),
                masses_.end());
  for (CellMass& cm : masses_) cm.mass *= scale;
  return true;
}

void FieldMap::CarryAge(const FlowStep& step) {
  AUVMAP_DEMAND(step.cell_shift_.size() == 3 * grid_.size());
  const int n[3] = {grid_.nx(), grid_.ny(), grid_.nz()};
  std::vector<double>& old = scratch_age_;
  old.resize(grid_.size());
  ForEachRow([&](std::size_t first, std::size_t slot) {
    for (std::size_t t = 0; t < nx_; ++t) old[first + t] = age_[slot + t];
  });
  auto at = [&](int i, int j, int k) { return old[grid_.Linear({i, j, k})]; };
  std::size_t c = 0;
  for (int ck = 0; ck < n[2]; ++ck)
    for (int cj = 0; cj < n[1]; ++cj) {
      const std::size_t row = static_cast<std::size_t>(cj) + static_cast<std::size_t>(ck) * static_cast<std::size_t>(n[1]);
      const std::size_t first_slot = row * stride_;
      for (int ci = 0; ci < n[0]; ++ci, ++c) {
        const int idx[3] = {ci, cj, ck};
        int lo[3], hi[3];
        double w[3];
        bool entering = false;
        for (int a = 0; a < 3; ++a) {
          // The departure point in cell coordinates: beyond the grid's faces
          // the water is new; between the outer cells' centres and the faces
          // it reads the outer cells.
          const double x = idx[a] - static_cast<double>(step.cell_shift_[3 * c + static_cast<std::size_t>(a)]);
          if (x < -0.5 || x > n[a] - 0.5) entering = true;
          const double clamped = std::clamp(x, 0.0, static_cast<double>(n[a] - 1));
          lo[a] = std::min(static_cast<int>(clamped), n[a] - 1);
          hi[a] = std::min(lo[a] + 1, n[a] - 1);
          w[a] = clamped - lo[a];
        }
        double age = 0.0;
        if (!entering) {
          auto along_x = [&](int j, int k) { return at(lo[0], j, k) * (1 - w[0]) + at(hi[0], j, k) * w[0]; };
          const double near = along_x(lo[1], lo[2]) * (1 - w[1]) + along_x(hi[1], lo[2]) * w[1];
          const double far = along_x(lo[1], hi[2]) * (1 - w[1]) + along_x(hi[1], hi[2]) * w[1];
          age = near * (1 - w[2]) + far * w[2];
        }
        age_[first_slot + static_cast<std::size_t>(ci)] = age;
      }
    }
}

void FieldMap::FlowUncertaintyNoise(double dt_s) {
  const int nx = grid_.nx(), ny = grid_.ny(), nz = grid_.nz();
  const Vector3& h = grid_.spacing();
  // The estimates and variances before this step's growth, in scratch kept
  // from step to step (no allocation per prediction).
  std::vector<double>& theta = scratch_theta_;
  std::vector<double>& var = scratch_var_;
  theta.resize(grid_.size());
  var.resize(grid_.size());
  ForEachRow([&](std::size_t first, std::size_t slot) {
    for (std::size_t t = 0; t < nx_; ++t) {
      theta[first + t] = y_[slot + t] / info_[slot + t];
      var[first + t] = 1.0 / info_[slot + t];
    }
  });
  const double sigma = config_.flow_uncertainty_m_s;
  const double tau = config_.flow_error_time_s > 0.0 ? config_.flow_error_time_s : std::min(h[0], h[1]) / sigma;
  // Over [a, a + dt]: the integral of sigma^2 tau (1 - exp(-a / tau)).
  const double decay = -std::expm1(-dt_s / tau);
  auto growth_of_age = [&](double a) { return sigma * sigma * tau * (dt_s - tau * std::exp(-a / tau) * decay); };
  // The displacement's variance along one horizontal axis after an age a
  // (half of Taylor's 2 sigma^2 tau (a - tau (1 - exp(-a / tau)))).
  auto spread2 = [&](double a) { return sigma * sigma * tau * (a + tau * std::expm1(-a / tau)); };
  const double floor = 1.0 / config_.prior_variance, prior_y = config_.prior_mean * floor;
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = sy * static_cast<std::size_t>(ny);
  // The span the water may have come from along one axis, at index i of n
  // cells (stride s apart): the cells about one displacement (its RMS,
  // `reach` metres, at least one cell) either side, fewer at a wall or
  // before land, none along an axis of one cell.
  struct Span {
    std::size_t down, up;  // the span's ends (cells)
    double hd, hu;         // their distances, m
  };
  auto span_of = [&](std::size_t c, int i, int n, std::size_t s, double step, double reach) {
    int down = 0, up = 0;
    if (n > 1) {
      // (reach / step rounded half away from zero, as std::lround, without its call)
      const int cells = std::max(1, static_cast<int>(reach / step + 0.5));
      while (down < cells && i - down > 0 && !IsLand(c - static_cast<std::size_t>(down + 1) * s)) ++down;
      while (up < cells && i + up + 1 < n && !IsLand(c + static_cast<std::size_t>(up + 1) * s)) ++up;
    }
    return Span{c - static_cast<std::size_t>(down) * s, c + static_cast<std::size_t>(up) * s, step * down, step * up};
  };
  // The squared slope over the span. Over a span the slope saturates as
  // the error does: water displaced further than the field's features are
  // wide differs by those features, not by the local slope times the
  // distance. The estimates' difference is the error's own scale (what the
  // displaced water differs from this cell's estimate by), so their
  // variances are not taken off it.
  auto slope2 = [&](const Span& sp) {
    const double width = sp.hd + sp.hu;
    if (width == 0.0) return 0.0;
    const double d = theta[sp.up] - theta[sp.down];
    return d * d / (width * width);
  };
  // The variance's curvature over the span (mirrored at a wall): the water
  // that came in brings its own variance, the prior's from beyond an edge
  // of knowledge.
  auto curvature = [&](std::size_t c, const Span& sp) {
    if (sp.hd > 0.0 && sp.hu > 0.0)
      return 2.0 * ((var[sp.up] - var[c]) / sp.hu + (var[sp.down] - var[c]) / sp.hd) / (sp.hu + sp.hd);
    if (sp.hu > 0.0) return 2.0 * (var[sp.up] - var[c]) / (sp.hu * sp.hu);
    if (sp.hd > 0.0) return 2.0 * (var[sp.down] - var[c]) / (sp.hd * sp.hd);
    return 0.0;
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t first = static_cast<std::size_t>(j) * sy + static_cast<std::size_t>(k) * sz;
      const std::size_t row = static_cast<std::size_t>(j) + static_cast<std::size_t>(k) * static_cast<std::size_t>(ny);
      const std::size_t first_slot = row * stride_;
      for (int i = 0; i < nx; ++i) {
        const std::size_t c = first + static_cast<std::size_t>(i) * sx;
        const std::size_t slot = first_slot + static_cast<std::size_t>(i);
        // The error is horizontal: a vertical slope does not count.
        const double a = age_[slot];
        age_[slot] += dt_s;
        // Water never known stays so (the prior's mean and variance).
        if (info_[slot] == floor && y_[slot] == prior_y) continue;
        const double reach = std::sqrt(spread2(a));
        const Span along_x = span_of(c, i, nx, sx, h[0], reach), along_y = span_of(c, j, ny, sy, h[1], reach);
        // Taylor's second-order term, half the displacement's variance
        // times the curvature, taken over a span as wide as the
        // displacement itself, brings about half as much again as a
        // Gaussian displacement brings from beyond an edge of knowledge;
        // at half weight it follows that share (the unit test). Water less
        // known than its surroundings gains no knowledge from them.
        constexpr double kEdgeWeight = 0.5;
        const double brought = std::max(0.0, kEdgeWeight * 0.5 * (curvature(c, along_x) + curvature(c, along_y)));
        const double growth = growth_of_age(a) * (slope2(along_x) + slope2(along_y) + brought);
        if (growth > 0.0) {
          // What the error takes is knowledge above the prior: the estimate
          // goes back toward the prior mean as that knowledge goes (a cell
          // left with the prior's information holds the prior's mean; at
          // an edge of knowledge, the mixture's mean).
          const double before = info_[slot];
          const double after = std::max(floor, Noise(before, growth).next);
          y_[slot] = before > floor ? prior_y + (y_[slot] - prior_y) * ((after - floor) / (before - floor)) : prior_y;
          info_[slot] = after;
        }
      }
    }
}

void FieldMap::Transport(const FlowStep& step, double growth) {
  const int nx = grid_.nx(), ny = grid_.ny(), nz = grid_.nz();
  const Vector3& h = grid_.spacing();
  const double dt = step.dt_s_ / step.substeps_;
  const double kx = config_.diffusivity_m2_s * dt / (h[0] * h[0]);
  const double ky = config_.diffusivity_m2_s * dt / (h[1] * h[1]);
  const double kz = config_.diffusivity_m2_s * dt / (h[2] * h[2]);
  const bool diffuses = config_.diffusivity_m2_s > 0.0;
  const bool mx = step.moves_[0], my = step.moves_[1], mz = step.moves_[2];
  const bool wide = kernels() == TransportKernels::kWide;
  const double floor = 1.0 / config_.prior_variance;
  const double qb[2] = {floor, config_.prior_mean / config_.prior_variance};
  // The map's rows (of width cells) and the rows of y and z faces are
  // stride apart, those of x faces (row_len) cx_stride apart, each padded
  // to whole cache lines; a plane is sz.
  const std::size_t width = static_cast<std::size_t>(nx);
  const std::size_t stride = stride_;
  const std::size_t row_len = width + 1;
  const std::size_t cx_stride = LinedDoubles(row_len);
  const std::ptrdiff_t sy = static_cast<std::ptrdiff_t>(stride), sz = sy * ny;
  const std::size_t plane = static_cast<std::size_t>(sz);

  // In place, one row at a time, along x. Row l's new values wait in the
  // ring until no later row reads its old ones. Without vertical transport
  // or vertical diffusion the rows go in (j, k) order; the y faces and the
  // y diffusion of row l read the rows l - 1 to l + 2, so row l - 2 is
  // free. With them, row l also reads the planes k - 1 to k + 2 at its own
  // j, and the grid is done in slabs of rows j0 .. j1 - 1, each plane by
  // plane, so that the planes in use (four of the map, the ring and the
  // z fluxes: 96 bytes per cell of a slab's plane) stay in the core's L2
  // cache; the oldest row read is then l - h for a slab of h rows, so
  // row l - h - 1 is free. A slab's first y faces read the two rows below
  // it, which the slab before has updated: their new values wait in
  // `deferred` until the last slab is done. Every face still sees the old
  // values only, so the map is the same for any slab height.
  const bool vertical = mz || (diffuses && nz > 1);
  // Slabs of equal height (to one row), each at least 2 rows high.
  const int slab_rows = SlabRows(config_.transport, nx, ny);
  const int slabs = vertical ? std::max(1, std::min((ny + slab_rows - 1) / slab_rows, ny / 2)) : 1;
  auto slab_begin = [&](int s) { return static_cast<int>(static_cast<long long>(ny) * s / slabs); };
  const std::size_t tallest = static_cast<std::size_t>((ny + slabs - 1) / slabs);
  const std::size_t ring_rows = vertical ? tallest + 1 : 2;
  const std::size_t deferred_rows = 2 * static_cast<std::size_t>(slabs - 1) * static_cast<std::size_t>(nz);
  // The ring's rows (and the scratch's buffers) start on a cache line.
  ring_.resize(2 * (ring_rows + deferred_rows) * stride);
  double* ring[2] = {ring_.data(), ring_.data() + ring_rows * stride};
  double* deferred[2] = {ring_.data() + 2 * ring_rows * stride,
                         ring_.data() + (2 * ring_rows + deferred_rows) * stride};
  // Row r (0 or 1) of the two kept below slab + 1, in plane k.
  auto deferred_row = [&](int t, int slab, std::size_t k, std::size_t r) {
    return deferred[t] + ((static_cast<std::size_t>(slab) * static_cast<std::size_t>(nz) + k) * 2 + r) * stride;
  };
  double* q[2] = {info_.data(), y_.data()};
  const std::size_t lead = std::max<std::size_t>(4, 1024 / width);

  // Scratch, per tracer: the x fluxes of one row, the y fluxes below and
  // above it, the z fluxes of the plane's top faces (each row's replaced by
  // those of its bottom faces once the row is done) and a row of bottom
  // faces; then a row of zeros read in place of the fluxes and Courant
  // numbers of an axis the flow does not move along. Only the zeros need
  // setting: every other buffer is written before it is read.
  const std::size_t z_plane = mz ? plane : 0, z_row = mz ? row_len : 0;
  scratch_.resize(2 * (LinedDoubles(row_len) * 3 + LinedDoubles(z_plane) + LinedDoubles(z_row)) + LinedDoubles(row_len));
  double* next = scratch_.data();
  auto take = [&](std::size_t len) {
    double* p = next;
    next += LinedDoubles(len);
    return p;
  };
  double* fx[2] = {take(row_len), take(row_len)};
  double* fy[2][2] = {{take(row_len), take(row_len)}, {take(row_len), take(row_len)}};  // [lo/hi][tracer]
  double* fz[2] = {take(z_plane), take(z_plane)};
  double* fz_new[2] = {take(z_row), take(z_row)};
  double* zeros = take(row_len);
  std::fill(zeros, zeros + row_len, 0.0);
  const double* cx = step.cx_.data();
  const double* cy = step.cy_.data();
  const double* cz = step.cz_.data();
  // The layer of each axis's Courant numbers plane k reads.
  auto layer_of = [&](int axis, int k) { return step.layered_[axis] ? static_cast<std::size_t>(k) : 0; };

  // z faces at k = 0 (the top boundary).
  if (mz)
    for (int t = 0; t < 2; ++t)
      EdgeRowAt(static_cast<int>(sz), cz, q[t], 0, sz, 0, nz, qb[t], fz[t]);

  auto flux_row = [&](int kind, int n, const double* c, std::ptrdiff_t base, std::ptrdiff_t s, double* o0,
                      double* o1) {
    if (wide)
      internal::WideFluxRow(kind, n, c, q[0], q[1], base, s, o0, o1);
    else
      FluxRow(n, c, q[0], q[1], base, s, o0, o1);
  };
  // The fused kernel's row: what every row shares, then per row the rest.
  internal::WideRow w;
  w.n = nx;
  w.sy = sy;
  w.sz = sz;
  w.qb[0] = qb[0];
  w.qb[1] = qb[1];
  w.growth = diffuses ? 0.0 : growth;  // diffusion comes before the noise
  w.floor = floor;
  w.last = !diffuses;
  // The boundary faces' buffers (fy[0] and fy[1] swap only on rows the
  // fused kernel does not take, which never share a step with those it
  // does).
  for (int t = 0; t < 2; ++t) {
    w.fy_given[t] = fy[1][t];
    w.fz_given[t] = fz_new[t];
  }
  for (int slab = 0; slab < slabs; ++slab) {
    const int j0 = slab_begin(slab), j1 = slab_begin(slab + 1);
    const bool last_slab = slab + 1 == slabs;
    const std::size_t hs = static_cast<std::size_t>(j1 - j0);
    const std::size_t slab_len = hs * static_cast<std::size_t>(nz);
    const std::size_t delay = vertical ? hs + 1 : 2;
    // The rows' order in the slab: row l is (j0 + l % hs, l / hs).
    auto global_row = [&](std::size_t l) {
      return static_cast<std::size_t>(j0) + l % hs + static_cast<std::size_t>(ny) * (l / hs);
    };
    auto waiting = [&](int t, std::size_t l) { return ring[t] + (l % delay) * stride; };  // row l's new values
    auto write_back = [&](std::size_t l) {
      const std::size_t j = static_cast<std::size_t>(j0) + l % hs, k = l / hs;
      const bool kept = !last_slab && j + 2 >= static_cast<std::size_t>(j1);
      for (int t = 0; t < 2; ++t) {
        double* to = kept ? deferred_row(t, slab, k, j + 2 - static_cast<std::size_t>(j1)) : q[t] + global_row(l) * stride;
        std::memcpy(to, waiting(t, l), width * sizeof(double));
      }
    };
    // The first read of a row: two rows ahead (y faces), or two planes of
    // the slab ahead with vertical transport (z faces).
    const std::size_t first_read = mz ? 2 * hs : 2;
    for (int k = 0; k < nz; ++k) {
      const std::size_t layer_x = layer_of(0, k);
      const double* cy_plane = cy + stride * static_cast<std::size_t>(ny + 1) * layer_of(1, k);
      const double* cz_lo = mz ? cz + plane * layer_of(2, k) : zeros;
      const double* cz_hi = mz ? cz + plane * layer_of(2, k + 1) : zeros;
      // The y faces at j0 of this plane, below the slab's first row.
      if (my) {
        const std::ptrdiff_t r = sz * k + sy * j0;
        const double* c = cy_plane + stride * static_cast<std::size_t>(j0);
        if (j0 >= 2 && j0 + 1 <= ny - 1) {
          const std::size_t y_row = static_cast<std::size_t>(j0) + static_cast<std::size_t>(ny + 1) * layer_of(1, k);
          flux_row(step.ky_[y_row], nx, c, r, sy, fy[0][0], fy[0][1]);
        } else {
          for (int t = 0; t < 2; ++t) EdgeRowAt(nx, c, q[t], r, sy, j0, ny, qb[t], fy[0][t]);
        }
      }
      for (int j = j0; j < j1; ++j) {
        const std::size_t l = static_cast<std::size_t>(j - j0) + hs * static_cast<std::size_t>(k);
        if (l >= delay) write_back(l - delay);
        const std::ptrdiff_t row = sy * j + sz * k;
        const std::size_t col = static_cast<std::size_t>(sy * j);
        const double* cx_row = cx + cx_stride * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * layer_x);
        const double* cy_hi = cy_plane + stride * static_cast<std::size_t>(j + 1);
        // Whether the y faces above the row and the z faces below it have two
        // rows or planes on either side (else they are boundary faces).
        const bool y_inside = my && j >= 1 && j + 2 <= ny - 1, z_inside = mz && k >= 1 && k + 2 <= nz - 1;
        const int x_kind = mx ? step.kx_[static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * layer_x] : 0;
        // The fused kernel takes the boundary faces computed here.
        const bool fused = wide && my;
        // It computes the x faces 1 .. nx itself where they flow one way,
        // on rows with a row before and after them: its loads reach one
        // cell before the row and 8 after it, which the padded row keeps
        // within its pad and the next row's first two cells.
        const bool inner_row = row > 0 && row + sy < sz * nz;
        const bool x_in_kernel = fused && x_kind != 0 && nx >= 4 && inner_row;
        // Ask for the rows the faces will first read about 8 KB from now, so
        // they arrive from memory while this row computes (without it the
        // 1,000,000-cell step waits on loads for a quarter of its time), and
        // for the Courant numbers that differ by depth, which stream with
        // the map. The fused kernel spreads the requests over its loop (it
        // always makes five; unused ones repeat the row's own cells).
        const double* ahead[5];
        int rows_ahead = 0;
        if (const std::size_t la = l + first_read + lead; la < slab_len) {
          const std::size_t ga = global_row(la);
          ahead[rows_ahead++] = q[0] + ga * stride;
          ahead[rows_ahead++] = q[1] + ga * stride;
        }
        if (const std::size_t la = l + lead; la < slab_len) {
          // Row ga is (ja, ka): the x faces of row ga, the y faces above it
          // and the z faces below it.
          const std::size_t ga = global_row(la), ja = ga % static_cast<std::size_t>(ny), ka = la / hs;
          if (step.layered_[0] && mx) ahead[rows_ahead++] = cx + ga * cx_stride;
          if (step.layered_[1] && my) ahead[rows_ahead++] = cy + stride * (ga + ka + 1);
          if (step.layered_[2] && mz) ahead[rows_ahead++] = cz + plane * (ka + 1) + stride * ja;
        }
        if (fused)
          for (int e = rows_ahead; e < 5; ++e) ahead[e] = q[0] + row;
        else
          for (int e = 0; e < rows_ahead; ++e)
            for (std::size_t c = 0; c < width; c += 8) __builtin_prefetch(ahead[e] + c);
        for (int t = 0; t < 2; ++t) {
          const double* qt = q[t];
          if (mx) {
            // The boundary x faces 0, 1, nx - 1 and nx (only face 0 where the
            // fused kernel computes the others).
            const int lo_end = x_in_kernel ? 0 : std::min(nx, 1), hi_begin = x_in_kernel ? nx + 1 : std::max(nx - 1, 2);
            for (int f = 0; f <= lo_end; ++f) fx[t][f] = EdgeFlux(cx_row[f], qt, row + f, 1, f, nx, qb[t]);
            for (int f = hi_begin; f <= nx; ++f) fx[t][f] = EdgeFlux(cx_row[f], qt, row + f, 1, f, nx, qb[t]);
          }
          if (my) {
            const std::ptrdiff_t r = row + sy;  // the cell above this row
            if (!y_inside)
              EdgeRowAt(nx, cy_hi, qt, r, sy, j + 1, ny, qb[t], fy[1][t]);
          }
          if (mz) {
            const std::ptrdiff_t r = row + sz;  // the cell below this row
            const double* c = cz_hi + col;
            if (!z_inside)
              EdgeRowAt(nx, c, qt, r, sz, k + 1, nz, qb[t], fz_new[t]);
          }
        }
        // Interior faces, both tracers at once.
        // Row kinds (see FlowStep): the x faces of this row, the y faces above
        // it and the z faces below it.
        const std::size_t y_row = static_cast<std::size_t>(j + 1) + static_cast<std::size_t>(ny + 1) * layer_of(1, k);
        const std::size_t z_face_row = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * layer_of(2, k + 1);
        if (mx && nx >= 4 && !x_in_kernel) flux_row(x_kind, nx - 3, cx_row + 2, row + 2, 1, fx[0] + 2, fx[1] + 2);
        double* out[2] = {waiting(0, l), waiting(1, l)};
        if (fused) {
          // The y and z faces above the row computed where they are combined
          // (the boundary faces were computed above).
          w.cx = mx ? cx_row : zeros;
          w.cy_lo = cy_hi - stride;
          w.cy_hi = cy_hi;
          w.cz_lo = mz ? cz_lo + col : zeros;
          w.cz_hi = mz ? cz_hi + col : zeros;
          for (int t = 0; t < 2; ++t) {
            w.q[t] = q[t] + row;
            w.fx[t] = mx ? fx[t] : zeros;
            w.fy[t] = fy[0][t];  // in place: the row above reads them from fy[0]
            w.fz[t] = mz ? fz[t] + col : nullptr;  // in place, as fy
            w.out[t] = out[t];
          }
          w.x_kind = x_in_kernel ? x_kind : internal::kGivenFaces;
          w.y_kind = y_inside ? step.ky_[y_row] : internal::kGivenFaces;
          w.z_kind = !mz ? 1 : z_inside ? step.kz_[z_face_row] : internal::kGivenFaces;
          for (int e = 0; e < 5; ++e) w.ahead[e] = ahead[e];
          internal::WideRowUpdate(w, mz);
        } else {
          if (y_inside) flux_row(step.ky_[y_row], nx, cy_hi, row + sy, sy, fy[1][0], fy[1][1]);
          if (z_inside) flux_row(step.kz_[z_face_row], nx, cz_hi + col, row + sz, sz, fz_new[0], fz_new[1]);
          RowFaces f{{mx ? fx[0] : zeros, mx ? fx[1] : zeros},
                     {my ? fy[0][0] : zeros, my ? fy[0][1] : zeros},
                     {my ? fy[1][0] : zeros, my ? fy[1][1] : zeros},
                     {mz ? fz[0] + col : zeros, mz ? fz[1] + col : zeros},
                     {mz ? fz_new[0] : zeros, mz ? fz_new[1] : zeros},
                     mx ? cx_row : zeros,
                     my ? cy_hi - stride : zeros,
                     my ? cy_hi : zeros,
                     mz ? cz_lo + col : zeros,
                     mz ? cz_hi + col : zeros};
          if (mz) {
            CombineRow(nx, q[0] + row, q[1] + row, f, out[0], out[1]);
            for (int t = 0; t < 2; ++t) std::memcpy(fz[t] + col, fz_new[t], width * sizeof(double));
          } else {
            CombineRowXY(nx, q[0] + row, q[1] + row, f, out[0], out[1]);
          }
        }
        if (diffuses) {
          for (int t = 0; t < 2; ++t) {
            const double* c0 = q[t] + row;
            DiffuseRow(nx, c0, j > 0 ? c0 - sy : c0, j < ny - 1 ? c0 + sy : c0, k > 0 ? c0 - sz : c0,
                       k < nz - 1 ? c0 + sz : c0, kx, ky, kz, out[t]);
          }
        }
        if (!(fused && !diffuses)) {
          if (growth > 0.0) NoiseRow(width, growth, floor, out[0], out[1]);
          FlushRow(width, out[1]);
        }
        if (!fused) std::swap(fy[0], fy[1]);
      }
    }
    for (std::size_t l = slab_len > delay ? slab_len - delay : 0; l < slab_len; ++l) write_back(l);
  }
  // The rows kept old for the next slab's first faces.
  for (int slab = 0; slab + 1 < slabs; ++slab) {
    const std::size_t j1 = static_cast<std::size_t>(slab_begin(slab + 1));
    for (std::size_t k = 0; k < static_cast<std::size_t>(nz); ++k)
      for (std::size_t r = 0; r < 2; ++r)
        for (int t = 0; t < 2; ++t)
          std::memcpy(q[t] + (j1 - 2 + r + static_cast<std::size_t>(ny) * k) * stride, deferred_row(t, slab, k, r),
                      width * sizeof(double));
  }
}

double FieldMap::RegionInformation(double r_ref) const {
  AUVMAP_DEMAND(r_ref > 0.0);
  const double cap = 1.0 / r_ref;
  double sum = 0.0;
  ForEachRow([&](std::size_t, std::size_t slot) {
    for (std::size_t c = slot; c < slot + nx_; ++c) sum += std::min(info_[c], cap);
  });
  for (std::size_t c : land_cells_) sum -= std::min(info_[Slot(c)], cap);  // land is no cell
  return sum;
}

double FieldMap::MeanVariance() const {
  double sum = 0.0;
  ForEachRow([&](std::size_t, std::size_t slot) {
    for (std::size_t c = slot; c < slot + nx_; ++c) sum += 1.0 / info_[c];
  });
  for (std::size_t c : land_cells_) sum -= 1.0 / info_[Slot(c)];
  return WaterCells() > 0 ? sum / static_cast<double>(WaterCells()) : 0.0;
}

std::uint64_t FieldMap::Checksum() const {
  std::uint64_t hash = kFnv1aBasis;
  auto mix = [&](std::uint64_t word) {
    for (int b = 0; b < 8; ++b) {
      hash ^= (word >> (8 * b)) & 0xffu;
      hash *= 1099511628211ull;  // FNV-1a 64 prime
    }
  };
  mix(grid_.size());
  ForEachRow([&](std::size_t, std::size_t slot) {
    for (std::size_t c = slot; c < slot + nx_; ++c) {
      mix(Round40(y_[c] / info_[c]));
      mix(Round40(1.0 / info_[c]));
    }
  });
  return hash;
}

}  // namespace auvmap
