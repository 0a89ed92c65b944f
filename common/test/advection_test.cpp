// Transport of the map by a known flow, checked against closed forms:
// solid-body rotation returns a blob after one period, a closed flow
// conserves totals, a uniform state stays uniform, values stay bounded.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"

namespace auvmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed cellular vortex psi = A sin(pi x / L) sin(pi y / L): zero normal
// flow on the square's edges, so nothing enters or leaves.
class CellularVortex final : public StreamFunctionFlow2D {
 public:
  CellularVortex(double length, double amplitude) : l_(length), a_(amplitude) {}
  double StreamFunction(double x, double y) const override {
    return a_ * std::sin(kPi * x / l_) * std::sin(kPi * y / l_);
  }
  Vector3 Velocity(const Vector3& p, double) const override {
    const double k = kPi / l_;
    return Vector3(a_ * k * std::sin(k * p[0]) * std::cos(k * p[1]), -a_ * k * std::cos(k * p[0]) * std::sin(k * p[1]),
                   0.0);
  }
  std::string Describe() const override { return "cellular vortex"; }

 private:
  double l_, a_;
};

TEST(Advection, SolidBodyRotationReturnsTheBlobAfterOnePeriod) {
  // Large enough that the blob's tails never reach the open edges.
  const Grid3 g({100, 100, 1}, Vector3(1, 1, 1), Vector3::Zero());
  const double period = 240.0;
  const SolidBodyRotation flow(50.0, 50.0, 2.0 * kPi / period);
  FieldMapConfig cfg;
  cfg.prior_mean = 0.0;
  cfg.prior_variance = 1.0;
  FieldMap map(g, cfg);
  const Vector3 c0(50.0 + 15.0, 50.0, 0.5);
  const double sigma = 4.0;
  std::vector<double> initial(g.size());
  for (std::size_t n = 0; n < g.size(); ++n) {
    const Vector3 d = g.CellCenter(n) - c0;
    initial[n] = std::exp(-(d[0] * d[0] + d[1] * d[1]) / (2 * sigma * sigma));
    map.SetCell(n, initial[n], 0.01);
  }
  const FaceVelocities faces = flow.OnFaces(g, 0.0);
  EXPECT_LT(faces.RelativeMaxDivergence(), 1e-12);
  double total0 = 0.0;
  for (double v : initial) total0 += v;
  for (int step = 0; step < static_cast<int>(period); ++step) map.Predict(faces, 1.0);
  double err2 = 0.0, ref2 = 0.0, total = 0.0, peak = 0.0, y_total = 0.0;
  Vector3 centroid = Vector3::Zero();
  for (std::size_t n = 0; n < g.size(); ++n) {
    const double v = map.Estimate(n);
    err2 += (v - initial[n]) * (v - initial[n]);
    ref2 += initial[n] * initial[n];
    total += v;
    y_total += v * map.Information(n);
    peak = std::max(peak, v);
    centroid += v * g.CellCenter(n);
  }
  centroid /= total;
  // A Gaussian of sigma = 4 cells after 94 m of travel in 240 steps
  // (Courant 0.39 at the blob): measured relative L2 error 0.109, peak 0.796
  // (the limiter clips extrema), centroid off by 0.25 m. Bounds with margin:
  EXPECT_LT(std::sqrt(err2 / ref2), 0.13);
  EXPECT_GT(peak, 0.75);
  EXPECT_LT((centroid - c0).head<2>().norm(), 0.35);
  // The conserved tracer is y = Theta / B (B = 0.01 where the blob is).
  EXPECT_NEAR(y_total, 100.0 * total0, 1e-9 * 100.0 * total0);
}

TEST(Advection, ClosedFlowConservesTotalsAndStaysBounded) {
  const Grid3 g({40, 40, 2}, Vector3(1, 1, 1), Vector3::Zero());
  const CellularVortex flow(40.0, 40.0 * 0.5 / kPi);  // peak speed 0.5 m/s
  FieldMapConfig cfg;
  cfg.prior_variance = 50.0;
  FieldMap map(g, cfg);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> est(-3.0, 7.0), lvar(-3.0, std::log10(50.0));
  double lo = 1e300, hi = -1e300;
  for (std::size_t n = 0; n < g.size(); ++n) {
    map.SetCell(n, est(rng), std::pow(10.0, lvar(rng)));
    lo = std::min(lo, map.Information(n));
    hi = std::max(hi, map.Information(n));
  }
  auto totals = [&] {
    double info = 0.0, y = 0.0;
    for (std::size_t n = 0; n < g.size(); ++n) {
      info += map.Information(n);
      y += map.Estimate(n) * map.Information(n);
    }
    return std::pair<double, double>(info, y);
  };
  const auto t0 = totals();
  const FaceVelocities faces = flow.OnFaces(g, 0.0);
  for (int step = 0; step < 100; ++step) {
    const PredictResult r = map.Predict(faces, 2.0);
    ASSERT_LE(r.courant, cfg.max_courant + 1e-12);
  }
  const auto t1 = totals();
  EXPECT_NEAR(t1.first, t0.first, 1e-9 * std::abs(t0.first));
  EXPECT_NEAR(t1.second, t0.second, 1e-9 * std::abs(t0.first));
  for (std::size_t n = 0; n < g.size(); ++n) {
    ASSERT_TRUE(std::isfinite(map.Variance(n)));
    ASSERT_GT(map.Variance(n), 0.0);
    // Monotone: no new extrema of the information.
    ASSERT_GE(map.Information(n), lo * (1 - 1e-12));
    ASSERT_LE(map.Information(n), hi * (1 + 1e-12));
  }
}

TEST(Advection, UniformStateStaysUniformInADivergentSampledFlow) {
  // Sampled at face centres a flow is not exactly divergence-free; the
  // correction keeps a uniform map uniform.
  class Spreading final : public FlowField {
   public:
    Vector3 Velocity(const Vector3& p, double) const override {
      return Vector3(0.05 * (p[0] - 10), 0.02 * std::sin(p[1]), 0.0);
    }
    std::string Describe() const override { return "spreading"; }
  } flow;
  const Grid3 g({20, 20, 1}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMapConfig cfg;
  cfg.prior_mean = 3.0;
  cfg.prior_variance = 2.0;
  FieldMap map(g, cfg);
  const FaceVelocities faces = flow.OnFaces(g, 0.0);
  for (int s = 0; s < 50; ++s) map.Predict(faces, 1.0);
  for (std::size_t n = 0; n < g.size(); ++n) {
    EXPECT_NEAR(map.Estimate(n), 3.0, 1e-12);
    EXPECT_NEAR(map.Variance(n), 2.0, 1e-12);
  }
}

TEST(Advection, ProcessNoiseGrowsVarianceLinearlyUpToThePrior) {
  const Grid3 g({4, 4, 1}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMapConfig cfg;
  cfg.prior_variance = 1.0;
  cfg.process_noise = 0.01;
  FieldMap map(g, cfg);
  map.SetCell(5, 2.5, 0.1);
  const FaceVelocities still(g);
  map.Predict(still, 3.0);
  EXPECT_NEAR(map.Variance(5), 0.1 + 0.03, 1e-12);
  EXPECT_NEAR(map.Estimate(5), 2.5, 1e-12);
  map.Predict(still, 1000.0);
  EXPECT_DOUBLE_EQ(map.Variance(5), 1.0);
}

TEST(Advection, DiffusionSpreadsAPeakAndConservesIt) {
  const Grid3 g({21, 21, 1}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMapConfig cfg;
  cfg.prior_mean = 0.0;
  cfg.prior_variance = 1.0;
  cfg.diffusivity_m2_s = 0.05;
  FieldMap map(g, cfg);
  for (std::size_t n = 0; n < g.size(); ++n) map.SetCell(n, 0.0, 0.5);
  map.SetCell(g.Linear(CellIndex{10, 10, 0}), 1.0, 0.5);
  const FaceVelocities still(g);
  // Continuous solution: a Gaussian of variance 2 kappa t per axis; total 1.
  map.Predict(still, 20.0);
  double total = 0.0, second_moment = 0.0;
  for (std::size_t n = 0; n < g.size(); ++n) {
    const Vector3 d = g.CellCenter(n) - Vector3(10.5, 10.5, 0.5);
    total += map.Estimate(n);
    second_moment += map.Estimate(n) * d[0] * d[0];
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_NEAR(second_moment, 2 * 0.05 * 20.0, 1e-9);
}

}  // namespace
}  // namespace auvmap
