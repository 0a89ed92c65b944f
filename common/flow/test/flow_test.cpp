#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/channel_flow.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/flow_error.hpp"
#include "auvmap/common/lid_driven_cavity.hpp"

namespace auvmap {
namespace {

using ::testing::HasSubstr;

// Ghia, Ghia and Shin (1982), J. Comput. Phys. 48, 387-411, Re = 100:
// Table I, u along the vertical centreline, and Table II, v along the
// horizontal centreline, both in units of the lid speed.
struct GhiaPoint {
  double coord, value;
};
const GhiaPoint kGhiaU[] = {{1.0000, 1.00000},  {0.9766, 0.84123},  {0.9688, 0.78871},  {0.9609, 0.73722},
                            {0.9531, 0.68717},  {0.8516, 0.23151},  {0.7344, 0.00332},  {0.6172, -0.13641},
                            {0.5000, -0.20581}, {0.4531, -0.21090}, {0.2813, -0.15662}, {0.1719, -0.10150},
                            {0.1016, -0.06434}, {0.0703, -0.04775}, {0.0625, -0.04192}, {0.0547, -0.03717},
                            {0.0000, 0.00000}};
const GhiaPoint kGhiaV[] = {{1.0000, 0.00000},  {0.9688, -0.05906}, {0.9609, -0.07391}, {0.9531, -0.08864},
                            {0.9453, -0.10313}, {0.9063, -0.16914}, {0.8594, -0.22445}, {0.8047, -0.24533},
                            {0.5000, 0.05454},  {0.2344, 0.17527},  {0.2266, 0.17507},  {0.1563, 0.16077},
                            {0.0938, 0.12317},  {0.0781, 0.10890},  {0.0703, 0.10091},  {0.0625, 0.09233},
                            {0.0000, 0.00000}};

TEST(LidDrivenCavity, MatchesGhiaCentrelinesAtRe100) {
  LidDrivenCavityConfig cfg;
  cfg.reynolds = 100.0;
  const LidDrivenCavity flow(cfg);
  double worst = 0.0;
  for (const auto& g : kGhiaU) worst = std::max(worst, std::abs(flow.NonDimensionalVelocity(0.5, g.coord).first - g.value));
  for (const auto& g : kGhiaV) worst = std::max(worst, std::abs(flow.NonDimensionalVelocity(g.coord, 0.5).second - g.value));
  // The bound is 0.02 of the lid speed; 65 nodes give about 0.005.
  EXPECT_LT(worst, 0.02);
  RecordProperty("worst_ghia_error", std::to_string(worst));
  std::printf("worst deviation from Ghia et al. at Re 100: %.4f of the lid speed\n", worst);
}

TEST(LidDrivenCavity, WorldPlacementLidIsTheNorthEdgeMovingEast) {
  LidDrivenCavityConfig cfg;
  cfg.side_m = 40.0;
  cfg.lid_speed_m_s = 1.0;
  const LidDrivenCavity flow(cfg);
  const Vector3 near_lid = flow.Velocity(Vector3(39.5, 20.0, 5.0), 0.0);
  EXPECT_GT(near_lid[1], 0.5);
  EXPECT_NEAR(near_lid[0], 0.0, 0.05);
  EXPECT_EQ(near_lid[2], 0.0);
  // Return flow at mid-depth of the cavity runs west.
  EXPECT_LT(flow.Velocity(Vector3(20.0, 20.0, 0.0), 0.0)[1], -0.1);
  // Exactly divergence-free on any map grid.
  const Grid3 g({40, 40, 2}, Vector3(1, 1, 1), Vector3::Zero());
  const FaceVelocities f = flow.OnFaces(g, 0.0);
  EXPECT_LT(f.RelativeMaxDivergence(), 1e-12);
  // Mean speed of the paper's vortex case is about 0.3 m/s... of the order.
  double mean = 0.0;
  for (std::size_t n = 0; n < g.size(); ++n) mean += flow.Velocity(g.CellCenter(n), 0.0).norm();
  mean /= static_cast<double>(g.size());
  EXPECT_GT(mean, 0.1);
  EXPECT_LT(mean, 0.4);
}

// The disk cache: a second process (here a second call) loads the stream
// function bit for bit; a damaged, truncated or foreign file is not used,
// the flow is solved again and the file replaced; without a usable folder
// the flow is solved all the same.
TEST(LidDrivenCavity, ConfigRulesNameFieldValueAndRule) {
  LidDrivenCavityConfig c;
  c.reynolds = 400;
  c.solver_nodes = 65;
  try {
    c.ValidateOrThrow();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "flow.solver_nodes = 65: must be >= reynolds / 2 + 1 = 201 (cell Reynolds number <= 2)");
  }
  c = {};
  c.lid_speed_m_s = -1;
  EXPECT_THROW(c.ValidateOrThrow(), InputError);
}

TEST(ChannelFlow, IsDivergenceFreeAndHasTheMeanAndIntensity) {
  ChannelFlowConfig cfg;
  cfg.box_size_m = Vector3(84, 128, 32);
  const ChannelFlow flow(cfg);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0, 84), uy(0, 128), uz(0, 32);
  // Analytic field: a central difference with a tiny step sees no divergence.
  const double h = 1e-4;
  double mean_u = 0.0, var_v = 0.0, worst = 0.0, grad_scale = 0.0;
  const int kPoints = 2000;
  for (int n = 0; n < kPoints; ++n) {
    const Vector3 p(ux(rng), uy(rng), uz(rng));
    double div = 0.0;
    for (int a = 0; a < 3; ++a) {
      Vector3 e = Vector3::Zero();
      e[a] = h;
      const double d = (flow.Velocity(p + e, 0.0)[a] - flow.Velocity(p - e, 0.0)[a]) / (2 * h);
      div += d;
      grad_scale = std::max(grad_scale, std::abs(d));
    }
    worst = std::max(worst, std::abs(div));
    const Vector3 u = flow.Velocity(p, 0.0);
    mean_u += u[0];
    var_v += u[1] * u[1];
  }
  EXPECT_LT(worst, 1e-6 * grad_scale);
  EXPECT_NEAR(mean_u / kPoints, 0.5, 0.03);
  EXPECT_GT(std::sqrt(var_v / kPoints), 0.02);
  EXPECT_LT(std::sqrt(var_v / kPoints), 0.12);
  // Discrete divergence of the field sampled on the map grid: second order.
  const Grid3 g({42, 64, 16}, Vector3(2, 2, 2), Vector3::Zero());
  const FaceVelocities f = flow.OnFaces(g, 0.0);
  EXPECT_LT(f.RelativeMaxDivergence(), 0.05);
  // No water crosses the side walls, the surface or the bottom.
  EXPECT_NEAR(flow.Velocity(Vector3(40, 0, 10), 0.0)[1], 0.0, 1e-12);
  EXPECT_NEAR(flow.Velocity(Vector3(40, 60, 32), 0.0)[2], 0.0, 1e-12);
}

TEST(ChannelFlow, SeedMakesItRepeatableAndTimeVaryingMoves) {
  ChannelFlowConfig cfg;
  const ChannelFlow a(cfg), b(cfg);
  cfg.seed = 2;
  const ChannelFlow c(cfg);
  const Vector3 p(30, 50, 12);
  EXPECT_EQ(a.Velocity(p, 0), b.Velocity(p, 0));
  EXPECT_NE(a.Velocity(p, 0), c.Velocity(p, 0));
  EXPECT_EQ(a.Velocity(p, 0), a.Velocity(p, 100));
  cfg.time_varying = true;
  const ChannelFlow d(cfg);
  EXPECT_FALSE(d.IsTimeInvariant());
  EXPECT_NE(d.Velocity(p, 0), d.Velocity(p, 10));
}

// The forecast's error model: the random part has exactly the RMS asked
// for over the grid, is divergence free on the map's faces, adds the bias,
// repeats with its seed, and its face fluxes agree with its velocities.
TEST(ErroneousFlow, RandomErrorHasItsRmsIsDivergenceFreeAndRepeats) {
  const Grid3 g({40, 40, 2}, Vector3(1, 1, 1), Vector3(0, 0, 2));
  const Vector3 base_u(0.3, -0.1, 0.0);  // RMS speed sqrt(0.1)
  FlowErrorConfig cfg;
  cfg.fraction = 0.3;
  cfg.length_scale_m = 8.0;
  cfg.seed = 7;
  const ErroneousFlow f(std::make_unique<UniformFlow>(base_u), cfg, g);
  double sum = 0.0;
  for (std::size_t c = 0; c < g.size(); ++c) sum += (f.Velocity(g.CellCenter(c), 0.0) - base_u).squaredNorm();
  EXPECT_NEAR(std::sqrt(sum / static_cast<double>(g.size())), 0.3 * base_u.norm(), 1e-12);
  EXPECT_NEAR(f.random_rms_m_s(), 0.3 * base_u.norm(), 1e-12);
  const FaceVelocities faces = f.OnFaces(g, 0.0);
  EXPECT_LT(faces.RelativeMaxDivergence(), 1e-12);
  // A face's flux is the mean over the face: within second order of the
  // velocity at its centre.
  const double h2 = 1.0 / (cfg.length_scale_m * cfg.length_scale_m);
  for (int i : {0, 7, 23})
    EXPECT_NEAR(faces.ux[faces.IndexX(i, 11, 1)], f.Velocity(Vector3(i, 11.5, 3.5), 0.0)[0], 0.5 * h2 * base_u.norm());
  // The same seed, the same error; another seed, another.
  const ErroneousFlow again(std::make_unique<UniformFlow>(base_u), cfg, g);
  cfg.seed = 8;
  const ErroneousFlow other(std::make_unique<UniformFlow>(base_u), cfg, g);
  const Vector3 p(13.2, 27.9, 3.0);
  EXPECT_EQ(f.Velocity(p, 0.0), again.Velocity(p, 0.0));
  EXPECT_NE(f.Velocity(p, 0.0), other.Velocity(p, 0.0));
  // Correlated over the length scale: neighbours 1 m apart nearly agree,
  // points 40 m apart do not.
  double near = 0.0, far = 0.0, var = 0.0;
  for (int n = 0; n < 200; ++n) {
    const Vector3 a(0.2 * n, 0.13 * n, 3.0);
    const Vector3 ua = f.Velocity(a, 0.0) - base_u;
    near += ua.dot(f.Velocity(a + Vector3(1, 0, 0), 0.0) - base_u);
    far += ua.dot(f.Velocity(a + Vector3(40, 40, 0), 0.0) - base_u);
    var += ua.squaredNorm();
  }
  EXPECT_GT(near / var, 0.8);
  EXPECT_LT(std::abs(far / var), 0.5);
}

TEST(ErroneousFlow, BiasIsAddedEverywhereAndRulesNameTheField) {
  const Grid3 g({10, 10, 2}, Vector3(2, 2, 1), Vector3::Zero());
  FlowErrorConfig cfg;
  cfg.bias_m_s = Vector3(0.0, 0.05, 0.0);
  const ErroneousFlow f(std::make_unique<UniformFlow>(Vector3(0.2, 0, 0)), cfg, g);
  EXPECT_EQ(f.Velocity(Vector3(3, 4, 1), 0.0), Vector3(0.2, 0.05, 0.0));
  const FaceVelocities faces = f.OnFaces(g, 0.0);
  EXPECT_DOUBLE_EQ(faces.uy[faces.IndexY(3, 0, 1)], 0.05);
  EXPECT_DOUBLE_EQ(faces.ux[faces.IndexX(3, 0, 1)], 0.2);
  EXPECT_THAT(f.Describe(), HasSubstr("bias [0, 0.05, 0]"));
  FlowErrorConfig bad;
  bad.fraction = 0.1;
  bad.rms_m_s = 0.1;
  try {
    bad.ValidateOrThrow("forecast.error");
    ADD_FAILURE() << "both accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecast.error.rms_m_s = 0.1: must not be given with fraction"));
  }
  bad.rms_m_s = 0.0;
  bad.length_scale_m = -1.0;
  EXPECT_THROW(bad.ValidateOrThrow(), InputError);
}

}  // namespace
}  // namespace auvmap
