#include "auvmap/common/position_mass.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;

double StdNormalPdf(double t) { return kInvSqrt2Pi * std::exp(-0.5 * t * t); }

// The standard normal CDF from a table: Phi and phi = Phi' at every 1/128
// on [-8, 8] (from erfc and exp, once), joined by cubic Hermite pieces.
// The interpolation error is below h^4 / 384 times the largest fourth
// derivative of Phi (0.55), 6e-12 (the tests compare it with erfc);
// outside the table Phi is within 7e-16 of 0 or 1. A few multiplications
// where erfc takes tens of nanoseconds; an update evaluates it a few
// hundred times.
class NormalCdfTable {
 public:
  static constexpr double kEnd = 8.0;
  static constexpr int kPerUnit = 128;
  static constexpr int kKnots = static_cast<int>(2 * kEnd) * kPerUnit + 1;

  NormalCdfTable() {
    for (int n = 0; n < kKnots; ++n) {
      const double t = -kEnd + static_cast<double>(n) / kPerUnit;
      knot_[n] = {0.5 * std::erfc(-t * kInvSqrt2), StdNormalPdf(t) / kPerUnit};
    }
  }

  double operator()(double t) const {
    if (!(t > -kEnd)) return 0.0;  // NaN too: callers have checked finiteness
    if (t >= kEnd) return 1.0;
    const double x = (t + kEnd) * kPerUnit;
    const int n = std::min(static_cast<int>(x), kKnots - 2);
    const double u = x - n;
    const Knot& a = knot_[n];
    const Knot& b = knot_[n + 1];
    // p(u) = a.f + a.d u + c2 u^2 + c3 u^3 with p(1) = b.f, p'(1) = b.d.
    const double df = b.f - a.f;
    const double c2 = 3.0 * df - 2.0 * a.d - b.d;
    const double c3 = a.d + b.d - 2.0 * df;
    return a.f + u * (a.d + u * (c2 + u * c3));
  }

 private:
  struct Knot {
    double f;  // Phi
    double d;  // phi h
  };
  Knot knot_[kKnots];
};

double StdNormalCdf(double t) {
  static const NormalCdfTable table;
  return table(t);
}

// One axis of the chain rule: a 1D Gaussian N(mean, sd^2) cut into pieces by
// the cell edges of one grid axis, each cell split into `strata` equal pieces,
// restricted to the window [lo, hi]. For each piece: its cell, its mass and,
// when `points` (a later axis depends on this one), the truncated-Gaussian
// mean of the piece; otherwise the piece's midpoint, which nothing reads.
struct Piece {
  int cell;
  double mass;
  double point;
};

void Pieces(double mean, double sd, double origin, double h, int first_cell, int last_cell, int strata,
            double lo, double hi, bool points, std::vector<Piece>& out) {
  out.clear();
  double prev_edge = std::max(lo, origin + first_cell * h);
  double prev_t = (prev_edge - mean) / sd;
  double prev_cdf = StdNormalCdf(prev_t);
  double prev_pdf = points ? StdNormalPdf(prev_t) : 0.0;
  for (int c = first_cell; c <= last_cell; ++c) {
    for (int s = 1; s <= strata; ++s) {
      double edge = origin + (c + static_cast<double>(s) / strata) * h;
      edge = std::min(edge, hi);
      if (edge <= prev_edge) continue;
      const double t = (edge - mean) / sd;
      const double cdf = StdNormalCdf(t);
      const double pdf = points ? StdNormalPdf(t) : 0.0;
      const double w = cdf - prev_cdf;
      if (w > 0.0) {
        double point = 0.5 * (prev_edge + edge);
        if (points && w > 1e-13) point = mean + sd * (prev_pdf - pdf) / w;
        point = std::clamp(point, prev_edge, edge);
        out.push_back(Piece{c, w, point});
      }
      prev_edge = edge;
      prev_cdf = cdf;
      prev_pdf = pdf;
    }
  }
}

// The cells of one axis that [lo, hi] overlaps, clipped to the grid.
bool CellRange(double lo, double hi, double origin, double h, int n, int& first, int& last) {
  const double a = std::floor((lo - origin) / h);
  const double b = std::floor((hi - origin) / h);
  if (b < 0.0 || a > n - 1) return false;
  first = static_cast<int>(std::max(0.0, a));
  last = static_cast<int>(std::min(static_cast<double>(n - 1), b));
  return first <= last;
}

}  // namespace

const char* ToString(PositionMassStatus s) {
  switch (s) {
    case PositionMassStatus::kOk: return "ok";
    case PositionMassStatus::kNotFinite: return "not finite";
    case PositionMassStatus::kOutsideGrid: return "outside grid";
    case PositionMassStatus::kNotPositiveDefinite: return "covariance not positive definite";
    case PositionMassStatus::kNoMassInside: return "no mass inside grid";
  }
  return "?";
}

PositionMass::PositionMass(PositionMassOptions options) : options_(options) {
  AUVMAP_DEMAND(options_.sigmas > 0.0 && options_.strata >= 1);
}

PositionMassStatus PositionMass::Compute(const Grid3& grid, const Vector3& mean, const Matrix3& cov,
                                         std::vector<CellMass>& out, std::string* message) {
  out.clear();
  auto fail = [&](PositionMassStatus s, const std::string& why) {
    if (message) *message = why;
    return s;
  };
  if (!mean.allFinite() || !cov.allFinite()) {
    std::ostringstream os;
    os << "position or covariance not finite (p_W = [" << mean.transpose() << "])";
    return fail(PositionMassStatus::kNotFinite, os.str());
  }
  if (!grid.Contains(mean)) {
    std::ostringstream os;
    os << "p_W = [" << mean[0] << ", " << mean[1] << ", " << mean[2] << "]: must lie inside the grid ["
       << grid.origin().transpose() << "] .. [" << grid.max_corner().transpose() << "]";
    return fail(PositionMassStatus::kOutsideGrid, os.str());
  }
  const double scale = cov.cwiseAbs().maxCoeff();
  if (!((cov - cov.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale) || scale <= 0.0) {
    return fail(PositionMassStatus::kNotPositiveDefinite, "p_cov: must be symmetric positive definite");
  }
  Eigen::LLT<Matrix3> llt(cov);
  if (llt.info() != Eigen::Success || cov(0, 0) <= 0.0) {
    return fail(PositionMassStatus::kNotPositiveDefinite, "p_cov: must be symmetric positive definite");
  }

  // Chain rule coefficients: x ~ N(mx, vx); y | x ~ N(my + kyx dx, vy);
  // z | x, y ~ N(mz + bzx dx + bzy dy, vz).
  const double vx = cov(0, 0);
  const double kyx = cov(0, 1) / vx;
  const double vy = cov(1, 1) - cov(0, 1) * kyx;
  const Eigen::Matrix2d sxy = cov.topLeftCorner<2, 2>();
  const Eigen::Vector2d c = cov.block<2, 1>(0, 2);
  const Eigen::Vector2d b = sxy.ldlt().solve(c);
  const double vz = cov(2, 2) - c.dot(b);
  if (!(vy > 0.0) || !(vz > 0.0)) {
    return fail(PositionMassStatus::kNotPositiveDefinite, "p_cov: must be symmetric positive definite");
  }
  const double sx = std::sqrt(vx), sy = std::sqrt(vy), sz = std::sqrt(vz);
  const double n = options_.sigmas;
  const Vector3& o = grid.origin();
  const Vector3& h = grid.spacing();

  // Truncation box: marginal +- n sigma per axis, clipped to the grid.
  int x0, x1, y0, y1, z0, z1;
  const double sdy_marg = std::sqrt(cov(1, 1)), sdz_marg = std::sqrt(cov(2, 2));
  const double wx_lo = mean[0] - n * sx, wx_hi = mean[0] + n * sx;
  const double wy_lo = mean[1] - n * sdy_marg, wy_hi = mean[1] + n * sdy_marg;
  const double wz_lo = mean[2] - n * sdz_marg, wz_hi = mean[2] + n * sdz_marg;
  if (!CellRange(wx_lo, wx_hi, o[0], h[0], grid.nx(), x0, x1) ||
      !CellRange(wy_lo, wy_hi, o[1], h[1], grid.ny(), y0, y1) ||
      !CellRange(wz_lo, wz_hi, o[2], h[2], grid.nz(), z0, z1)) {
    return fail(PositionMassStatus::kNoMassInside, "position distribution does not overlap the grid");
  }
  const int bx = x1 - x0 + 1, by = y1 - y0 + 1, bz = z1 - z0 + 1;
  box_.assign(static_cast<std::size_t>(bx) * static_cast<std::size_t>(by) * static_cast<std::size_t>(bz), 0.0);

  // Axes a later axis depends on are stratified; independent ones are exact.
  const double tiny = 1e-12;
  const bool y_dep_x = std::abs(kyx) * sx > tiny * h[1];
  const bool z_dep_x = std::abs(b[0]) * sx > tiny * h[2];
  const bool z_dep_y = std::abs(b[1]) * sy > tiny * h[2];
  const int strata_x = (y_dep_x || z_dep_x) ? options_.strata : 1;
  const int strata_y = z_dep_y ? options_.strata : 1;

  std::vector<Piece> xs, ys, zs;
  xs.reserve(static_cast<std::size_t>(bx * strata_x));
  Pieces(mean[0], sx, o[0], h[0], x0, x1, strata_x, wx_lo, wx_hi, y_dep_x || z_dep_x, xs);
  const bool z_fixed = !z_dep_x && !z_dep_y;
  if (z_fixed) Pieces(mean[2], sz, o[2], h[2], z0, z1, 1, wz_lo, wz_hi, false, zs);

  for (const Piece& px : xs) {
    const double dx = px.point - mean[0];
    const double my = mean[1] + kyx * dx;
    int cy0, cy1;
    if (!CellRange(std::max(wy_lo, my - n * sy), std::min(wy_hi, my + n * sy), o[1], h[1], grid.ny(), cy0, cy1))
      continue;
    cy0 = std::max(cy0, y0);
    cy1 = std::min(cy1, y1);
    Pieces(my, sy, o[1], h[1], cy0, cy1, strata_y, std::max(wy_lo, my - n * sy), std::min(wy_hi, my + n * sy), z_dep_y,
           ys);
    for (const Piece& py : ys) {
      const double wxy = px.mass * py.mass;
      if (!z_fixed) {
        const double mz = mean[2] + b[0] * dx + b[1] * (py.point - mean[1]);
        int cz0, cz1;
        const double lo = std::max(wz_lo, mz - n * sz), hi = std::min(wz_hi, mz + n * sz);
        if (!CellRange(lo, hi, o[2], h[2], grid.nz(), cz0, cz1)) continue;
        cz0 = std::max(cz0, z0);
        cz1 = std::min(cz1, z1);
        Pieces(mz, sz, o[2], h[2], cz0, cz1, 1, lo, hi, false, zs);
      }
      const std::size_t base_xy =
          static_cast<std::size_t>(px.cell - x0) + static_cast<std::size_t>(bx) * static_cast<std::size_t>(py.cell - y0);
      for (const Piece& pz : zs) {
        box_[base_xy + static_cast<std::size_t>(bx) * static_cast<std::size_t>(by) *
                           static_cast<std::size_t>(pz.cell - z0)] += wxy * pz.mass;
      }
    }
  }

  double total = 0.0;
  for (double v : box_) total += v;
  if (!(total > 1e-9)) {
    return fail(PositionMassStatus::kNoMassInside, "position distribution does not overlap the grid");
  }
  const double keep = options_.min_mass * total;
  double kept = 0.0;
  for (int k = 0; k < bz; ++k)
    for (int j = 0; j < by; ++j)
      for (int i = 0; i < bx; ++i) {
        const double v = box_[static_cast<std::size_t>(i + bx * (j + by * k))];
        if (v <= keep) continue;
        out.push_back(CellMass{grid.Linear(CellIndex{x0 + i, y0 + j, z0 + k}), v});
        kept += v;
      }
  for (CellMass& cm : out) cm.mass /= kept;
  return PositionMassStatus::kOk;
}

}  // namespace auvmap
