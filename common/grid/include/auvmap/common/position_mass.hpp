#pragma once
/// \file
/// P(eta = r): the probability that a vehicle whose position estimate is
/// N(mean_W, cov_W) is in cell r (PAPER.md, eq. 4-5).
///
/// The mass of the full 3D Gaussian over every cell box is computed by the
/// chain rule p(x) p(y | x) p(z | x, y): the marginal of x and each
/// conditional are integrated exactly per cell with the normal CDF (tabulated
/// from erfc, interpolated to within 6e-12); where
/// a later axis depends on an earlier one (a correlated covariance) the
/// earlier axis is split into `strata` sub-intervals per cell, and the
/// conditional is taken at the truncated-Gaussian mean of each sub-interval.
/// The result is exact for a covariance that is diagonal in the grid axes and
/// converges with `strata` otherwise (about 1e-3 absolute per cell at the
/// default 3, checked against Monte Carlo in the tests).
///
/// The Gaussian is truncated at `sigmas` standard deviations per axis and the
/// mass is renormalised over the cells inside the grid, so the returned
/// masses sum to one. Not thread safe per object (it reuses scratch memory);
/// use one PositionMass per thread.

#include <cstddef>
#include <string>
#include <vector>

#include "auvmap/common/frames.hpp"
#include "auvmap/common/grid3.hpp"

namespace auvmap {

struct CellMass {
  std::size_t cell = 0;  ///< linear cell index
  double mass = 0.0;     ///< P(eta = cell), sums to one over the list
};

struct PositionMassOptions {
  double sigmas = 4.0;        ///< truncation half-width in standard deviations
  int strata = 3;             ///< sub-intervals per cell for correlated axes
  double min_mass = 1e-12;    ///< cells below this share are dropped before renormalising
};

enum class PositionMassStatus {
  kOk,
  kNotFinite,           ///< a mean or covariance entry is NaN or infinite
  kOutsideGrid,         ///< the mean lies outside the grid
  kNotPositiveDefinite, ///< the covariance is not symmetric positive definite
  kNoMassInside,        ///< (almost) none of the distribution falls in the grid
};

const char* ToString(PositionMassStatus s);

class PositionMass {
 public:
  explicit PositionMass(PositionMassOptions options = {});

  /// Fills `out` (cleared first) with the cell masses. On any status other
  /// than kOk `out` is empty and `message` (if given) says why.
  PositionMassStatus Compute(const Grid3& grid, const Vector3& mean_W, const Matrix3& cov_W,
                             std::vector<CellMass>& out, std::string* message = nullptr);

 private:
  PositionMassOptions options_;
  std::vector<double> box_;  // scratch: masses over the truncation box
};

}  // namespace auvmap
