// Transport of the map by a known flow, checked against closed forms:
// solid-body rotation returns a blob after one period, a closed flow
// conserves totals, a uniform state stays uniform, values stay bounded.
#include <cmath>
#include <random>
#include <vector>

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

TEST(Advection, EachLayerIsCarriedByItsOwnHorizontalFlow) {
  // Without vertical motion or diffusion the layers do not interact, so
  // each layer of a 3D map must end as a one-layer map carried by that
  // layer's flow alone. The flow of layer 1 differs from the others (its
  // Courant numbers cannot be shared); the second case has the same flow at
  // every depth (they can).
  const Vector3 a(0.3, 0.1, 0.0), b(-0.2, 0.25, 0.0);
  class Layered final : public FlowField {
   public:
    Layered(const Vector3& a, const Vector3& b, bool differ) : a_(a), b_(b), differ_(differ) {}
    Vector3 Velocity(const Vector3& p, double) const override { return differ_ && p[2] >= 1.0 && p[2] < 2.0 ? b_ : a_; }
    std::string Describe() const override { return "layered"; }

   private:
    Vector3 a_, b_;
    bool differ_;
  };
  for (const bool differ : {true, false}) {
    SCOPED_TRACE(differ ? "layer 1 differs" : "same at every depth");
    const int nx = 14, ny = 11, nz = 3;
    const Grid3 g({nx, ny, nz}, Vector3(1, 1, 1), Vector3::Zero());
    FieldMapConfig cfg;
    cfg.prior_mean = 5.0;
    cfg.prior_variance = 4.0;
    cfg.process_noise = 1e-3;
    FieldMap map(g, cfg);
    std::vector<FieldMap> layers;
    const Grid3 g1({nx, ny, 1}, Vector3(1, 1, 1), Vector3::Zero());
    for (int k = 0; k < nz; ++k) layers.emplace_back(g1, cfg);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> value(0.0, 10.0), variance(0.01, 3.0);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const double v = value(rng), var = variance(rng);
          map.SetCell(g.Linear({i, j, k}), v, var);
          layers[static_cast<std::size_t>(k)].SetCell(g1.Linear({i, j, 0}), v, var);
        }
    const FlowStep step(Layered(a, b, differ).OnFaces(g, 0.0), 2.0, cfg);
    std::vector<FlowStep> layer_steps;
    for (int k = 0; k < nz; ++k) layer_steps.emplace_back(UniformFlow(differ && k == 1 ? b : a).OnFaces(g1, 0.0), 2.0, cfg);
    for (int s = 0; s < 20; ++s) {
      map.Predict(step);
      for (int k = 0; k < nz; ++k) layers[static_cast<std::size_t>(k)].Predict(layer_steps[static_cast<std::size_t>(k)]);
    }
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t c = g.Linear({i, j, k}), c1 = g1.Linear({i, j, 0});
          const FieldMap& one = layers[static_cast<std::size_t>(k)];
          ASSERT_NEAR(map.Estimate(c), one.Estimate(c1), 1e-12 * std::abs(one.Estimate(c1))) << i << "," << j << "," << k;
          ASSERT_NEAR(map.Variance(c), one.Variance(c1), 1e-12 * one.Variance(c1)) << i << "," << j << "," << k;
        }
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

// Water the prior (mean zero) flushes in leaves tails that decay toward
// zero; they must end as zeros, not as subnormal numbers (which cost about
// a hundred times more per operation), whichever kernels run. Estimates
// of about 1e-289 and above are kept.
TEST(Advection, EstimatesDecayingTowardZeroBecomeZerosNotSubnormals) {
  const Grid3 g({24, 10, 6}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMapConfig cfg;
  cfg.prior_mean = 0.0;
  cfg.prior_variance = 1.0;
  cfg.process_noise = 1e-3;
  const FaceVelocities faces = UniformFlow(Vector3(0.3, 0.2, 0.1)).OnFaces(g, 0.0);
  for (TransportKernels kernels : {TransportKernels::kPortable, TransportKernels::kWide}) {
    if (kernels == TransportKernels::kWide && !WideTransportKernelsAvailable()) continue;
    SCOPED_TRACE(kernels == TransportKernels::kWide ? "AVX-512 kernels" : "portable kernels");
    cfg.transport.kernels = kernels;
    FieldMap map(g, cfg);
    for (std::size_t n = 0; n < g.size(); ++n) {
      const CellIndex c = g.Unlinear(n);
      if (c.i < 12) map.SetCell(n, c.j % 2 ? 1e-300 : -3e-298, 0.5);  // y below 2^-960
      else map.SetCell(n, c.j % 2 ? 1e-280 : 4e-286, 0.5);           // y above it
    }
    const FlowStep step(faces, 1.0, cfg);
    for (int s = 0; s < 3; ++s) {
      map.Predict(step);
      std::size_t tiny = 0, kept = 0;
      for (double y : map.SaveState().y) {
        if (y != 0.0 && std::abs(y) < 0x1p-960) ++tiny;
        if (std::abs(y) >= 1e-286) ++kept;
      }
      EXPECT_EQ(tiny, 0u) << "step " << s;
      EXPECT_GT(kept, g.size() / 4) << "step " << s;
    }
  }
}

}  // namespace
}  // namespace auvmap
