#include "auvmap/common/position_mass.hpp"

#include <random>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

namespace auvmap {
namespace {

double Sum(const std::vector<CellMass>& v) {
  double s = 0.0;
  for (const auto& c : v) s += c.mass;
  return s;
}

TEST(PositionMass, SumsToOneInsideTheGrid) {
  const Grid3 g({20, 20, 4}, Vector3(1, 1, 1), Vector3::Zero());
  PositionMass pm;
  std::vector<CellMass> out;
  Matrix3 cov;
  cov << 4.0, 1.5, 0.2, 1.5, 2.0, 0.1, 0.2, 0.1, 0.5;
  // Near a corner: much of the Gaussian lies outside and is renormalised.
  for (const Vector3& p : {Vector3(10, 10, 2), Vector3(0.5, 0.5, 0.2), Vector3(19.9, 0.1, 3.9)}) {
    ASSERT_EQ(pm.Compute(g, p, cov, out), PositionMassStatus::kOk);
    EXPECT_NEAR(Sum(out), 1.0, 1e-12);
    for (const auto& c : out) {
      EXPECT_GT(c.mass, 0.0);
      EXPECT_LT(c.cell, g.size());
    }
  }
}

// Exact for a diagonal covariance, up to the normal CDF's table (within
// 6e-12 of erfc, so within 3e-11 per cell after three axes and the
// renormalisation); many means and widths sweep the table's pieces.
TEST(PositionMass, DiagonalCovarianceMatchesTheErfProduct) {
  const Grid3 g({30, 30, 6}, Vector3(1, 1, 1), Vector3::Zero());
  PositionMass pm(PositionMassOptions{8.0, 3, 0.0});
  std::vector<CellMass> out;
  auto axis = [](double lo, double m, double s) {
    return 0.5 * (std::erf((lo + 1.0 - m) / (s * std::sqrt(2.0))) - std::erf((lo - m) / (s * std::sqrt(2.0))));
  };
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const Vector3 mean(15.3 + 0.0137 * n, 14.8 - 0.0091 * n, 3.1 + 0.0043 * n);
    const Vector3 sd(1.2 - 0.004 * n, 0.7 + 0.003 * n, 0.4 - 0.0015 * n);
    ASSERT_EQ(pm.Compute(g, mean, sd.cwiseProduct(sd).asDiagonal().toDenseMatrix(), out), PositionMassStatus::kOk);
    for (const auto& c : out) {
      const CellIndex ci = g.Unlinear(c.cell);
      const double expect = axis(ci.i, mean[0], sd[0]) * axis(ci.j, mean[1], sd[1]) * axis(ci.k, mean[2], sd[2]);
      worst = std::max(worst, std::abs(c.mass - expect));
    }
  }
  EXPECT_LT(worst, 3e-11);
}

TEST(PositionMass, CorrelatedCovarianceMatchesMonteCarlo) {
  const Grid3 g({24, 24, 6}, Vector3(1, 1, 1), Vector3::Zero());
  PositionMass pm;
  std::vector<CellMass> out;
  const Vector3 mean(12.2, 11.7, 3.0);
  Matrix3 cov;
  cov << 2.0, 1.6, 0.3, 1.6, 2.5, -0.2, 0.3, -0.2, 0.6;
  ASSERT_EQ(pm.Compute(g, mean, cov, out), PositionMassStatus::kOk);
  std::vector<double> mc(g.size(), 0.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  const Matrix3 l = cov.llt().matrixL();
  const int kSamples = 2'000'000;
  int inside = 0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector3 p = mean + l * Vector3(n01(rng), n01(rng), n01(rng));
    const auto c = g.CellOf(p);
    if (!c) continue;
    mc[g.Linear(*c)] += 1.0;
    ++inside;
  }
  std::vector<double> ours(g.size(), 0.0);
  for (const auto& c : out) ours[c.cell] = c.mass;
  double worst = 0.0;
  for (std::size_t c = 0; c < g.size(); ++c) worst = std::max(worst, std::abs(ours[c] - mc[c] / inside));
  // Monte Carlo standard error of a 5% cell is 1.5e-4; stratification error ~1e-3.
  EXPECT_LT(worst, 2.5e-3);
}

TEST(PositionMass, TinyCovarianceFallsInOneCell) {
  const Grid3 g({10, 10, 2}, Vector3(1, 1, 1), Vector3::Zero());
  PositionMass pm;
  std::vector<CellMass> out;
  ASSERT_EQ(pm.Compute(g, Vector3(3.5, 4.5, 0.5), Matrix3::Identity() * 1e-8, out), PositionMassStatus::kOk);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].cell, g.Linear(CellIndex{3, 4, 0}));
  EXPECT_DOUBLE_EQ(out[0].mass, 1.0);
}

TEST(PositionMass, RejectsBadInputWithAReason) {
  const Grid3 g({10, 10, 2}, Vector3(1, 1, 1), Vector3::Zero());
  PositionMass pm;
  std::vector<CellMass> out;
  std::string why;
  EXPECT_EQ(pm.Compute(g, Vector3(30, 4, 1), Matrix3::Identity(), out, &why), PositionMassStatus::kOutsideGrid);
  EXPECT_NE(why.find("must lie inside the grid"), std::string::npos);
  EXPECT_EQ(pm.Compute(g, Vector3(std::nan(""), 4, 1), Matrix3::Identity(), out, &why), PositionMassStatus::kNotFinite);
  Matrix3 not_pd = Matrix3::Identity();
  not_pd(0, 1) = not_pd(1, 0) = 2.0;
  EXPECT_EQ(pm.Compute(g, Vector3(3, 4, 1), not_pd, out, &why), PositionMassStatus::kNotPositiveDefinite);
  Matrix3 asym = Matrix3::Identity();
  asym(0, 1) = 0.5;
  EXPECT_EQ(pm.Compute(g, Vector3(3, 4, 1), asym, out, &why), PositionMassStatus::kNotPositiveDefinite);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace auvmap
