// The simulated truth against closed forms: exact transport of linear
// fields with ambient inflow, translation and rotation of a blob, the
// Gaussian solution of diffusion, a flow that reverses.
#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/simulator/true_ocean.hpp"

namespace auvmap::simulator {
namespace {

Grid3 Basin() { return Grid3({40, 40, 2}, Vector3(1, 1, 1), Vector3(0, 0, 2)); }

TrueFieldConfig Blob(const Vector3& c, double sigma, double amplitude) {
  TrueFieldConfig f;
  f.background = 10.0;
  f.blobs.push_back({c, Vector3(sigma, sigma, 1e6), amplitude});
  return f;
}

TEST(TrueOcean, LinearFieldIsCarriedExactlyAndInflowIsAmbient) {
  // Theta = 10 + 0.05 x + 0.02 y - 0.1 z in a flow of 0.3 m/s north. Water
  // that was in the basin at the start is the initial field shifted by u t
  // (cubic interpolation reproduces linear fields; away from the kink where
  // inflow meets it and from the outflow face, which the stencils reach
  // only a few cells into); water that entered
  // through the south face carries the ambient field from where it entered.
  TrueFieldConfig f;
  f.background = 10.0;
  f.gradient_per_m = Vector3(0.05, 0.02, -0.1);
  const UniformFlow flow(Vector3(0.3, 0.0, 0.0));
  TrueOcean ocean(Basin(), f, flow);
  ocean.Advance(60.0);
  double worst_interior = 0.0, worst_inflow = 0.0;
  for (std::size_t c = 0; c < ocean.grid().size(); ++c) {
    const Vector3 x = ocean.grid().CellCenter(c);
    if (x.x() > 24.0 && x.x() < 34.0) {
      const double exact = f.Evaluate(x - Vector3(0.3 * 60.0, 0, 0), Basin().origin());
      worst_interior = std::max(worst_interior, std::abs(ocean.Value(c) - exact));
    } else if (x.x() < 17.0) {
      // Entered at the face (x = 0, within one step's travel of 0.3 m).
      const double entered = f.Evaluate(Vector3(0.0, x.y(), x.z()), Basin().origin());
      worst_inflow = std::max(worst_inflow, std::abs(ocean.Value(c) - entered));
    }
  }
  EXPECT_LT(worst_interior, 1e-4);  // of a 0.9 degC change
  EXPECT_LT(worst_inflow, 0.05 * 0.3 + 1e-9);
  EXPECT_DOUBLE_EQ(ocean.t(), 60.0);
}

TEST(TrueOcean, BlobTranslatesWithTheFlow) {
  const TrueFieldConfig f = Blob(Vector3(12, 20, 3), 3.0, 1.0);
  const UniformFlow flow(Vector3(0.25, 0.1, 0.0));
  TrueOcean ocean(Basin(), f, flow);
  ocean.Advance(60.0);
  double se = 0.0, peak = 0.0, mx = 0.0, my = 0.0, mass = 0.0;
  for (std::size_t c = 0; c < ocean.grid().size(); ++c) {
    const Vector3 x = ocean.grid().CellCenter(c);
    const double exact = f.Evaluate(x - Vector3(15, 6, 0), Basin().origin());
    se += std::pow(ocean.Value(c) - exact, 2);
    const double a = ocean.Value(c) - 10.0;
    peak = std::max(peak, a);
    mx += a * x.x();
    my += a * x.y();
    mass += a;
  }
  EXPECT_LT(std::sqrt(se / static_cast<double>(ocean.grid().size())), 0.005);
  EXPECT_GT(peak, 0.97);
  EXPECT_NEAR(mx / mass, 27.0, 0.05);
  EXPECT_NEAR(my / mass, 26.0, 0.05);
}

TEST(TrueOcean, RotationReturnsTheBlobWithoutNewExtrema) {
  // Solid-body rotation about the basin centre, one revolution in 200 s.
  const double omega = 2.0 * M_PI / 200.0;
  const SolidBodyRotation flow(20.0, 20.0, omega);
  const TrueFieldConfig f = Blob(Vector3(20, 30, 3), 3.0, 1.0);
  TrueOcean ocean(Basin(), f, flow);
  ocean.Advance(200.0);
  double se = 0.0, peak = -1e9, low = 1e9;
  for (std::size_t c = 0; c < ocean.grid().size(); ++c) {
    const double exact = f.Evaluate(ocean.grid().CellCenter(c), Basin().origin());
    se += std::pow(ocean.Value(c) - exact, 2);
    peak = std::max(peak, ocean.Value(c));
    low = std::min(low, ocean.Value(c));
  }
  EXPECT_LT(std::sqrt(se / static_cast<double>(ocean.grid().size())), 0.01);
  EXPECT_GT(peak, 10.9);
  EXPECT_LE(peak, 11.0 + 1e-12);
  EXPECT_GE(low, 10.0 - 1e-12);
}

TEST(TrueOcean, DiffusionSpreadsAGaussianAsTheHeatKernel) {
  // In 2D a Gaussian of variance s0^2 stays Gaussian with s0^2 + 2 k t;
  // its peak falls by s0^2 / (s0^2 + 2 k t). No flux leaves the basin.
  TrueFieldConfig f = Blob(Vector3(20, 20, 3), 3.0, 1.0);
  f.diffusivity_m2_s = 0.05;
  const UniformFlow still(Vector3::Zero());
  TrueOcean ocean(Basin(), f, still);
  const double total0 = ocean.Total();
  ocean.Advance(40.0);
  const double expected_peak = 9.0 / (9.0 + 2.0 * 0.05 * 40.0);
  EXPECT_NEAR(ocean.Sample(Vector3(20, 20, 3)) - 10.0, expected_peak, 0.01);
  EXPECT_NEAR(ocean.Total() / total0, 1.0, 1e-12);
}

// Flows north for 30 s, then south: the field comes back.
class Reversing final : public FlowField {
 public:
  Vector3 Velocity(const Vector3&, double t) const override { return Vector3(t < 30.0 ? 0.2 : -0.2, 0, 0); }
  bool IsTimeInvariant() const override { return false; }
  std::string Describe() const override { return "reversing"; }
};

TEST(TrueOcean, TimeVaryingFlowIsReSampledEveryStep) {
  const TrueFieldConfig f = Blob(Vector3(15, 20, 3), 3.0, 1.0);
  const Reversing flow;
  TrueOcean ocean(Basin(), f, flow);
  ocean.Advance(30.0);
  EXPECT_NEAR(ocean.Sample(Vector3(21, 20, 3)), 11.0, 0.02);
  ocean.Advance(60.0);
  EXPECT_NEAR(ocean.Sample(Vector3(15, 20, 3)), 11.0, 0.04);  // 60 steps of cubic interpolation
}

TEST(TrueOcean, MapGridAveragesAndSamplesInterpolate) {
  TrueFieldConfig f;
  f.gradient_per_m = Vector3(0.1, -0.2, 0.3);
  const UniformFlow still(Vector3::Zero());
  TrueOcean ocean(Basin(), f, still);
  EXPECT_EQ(ocean.grid().size(), Basin().size() * 8);
  const std::vector<double> m = ocean.OnMapGrid();
  ASSERT_EQ(m.size(), Basin().size());
  for (std::size_t c = 0; c < m.size(); c += 97)
    EXPECT_NEAR(m[c], f.Evaluate(Basin().CellCenter(c), Basin().origin()), 1e-12);
  const Vector3 p(7.3, 11.9, 2.8);
  EXPECT_NEAR(ocean.Sample(p), f.Evaluate(p, Basin().origin()), 1e-12);
  const Vector3 outside(-5, 3, 3);
  EXPECT_DOUBLE_EQ(ocean.Sample(outside), f.Evaluate(outside, Basin().origin()));
}

TEST(TrueOcean, OversizeTruthGridIsAnInputError) {
  TrueFieldConfig f;
  f.refine = 8;
  const UniformFlow still(Vector3::Zero());
  try {
    TrueOcean ocean(Grid3({400, 400, 4}, Vector3(1, 1, 1), Vector3::Zero()), f, still);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("field.refine = 8"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace auvmap::simulator
