#include "auvmap/common/field_map.hpp"

#include <algorithm>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/flow_field.hpp"

namespace auvmap {
namespace {

using ::testing::HasSubstr;

const Grid3 kGrid({12, 10, 3}, Vector3(1.0, 1.0, 1.0), Vector3::Zero());

FieldMapConfig Config(double prior_mean = 10.0, double prior_variance = 4.0) {
  FieldMapConfig c;
  c.prior_mean = prior_mean;
  c.prior_variance = prior_variance;
  return c;
}

PointMeasurement At(const Vector3& p, double value, double r, double pos_var, std::uint64_t seq = 1) {
  PointMeasurement m;
  m.origin = 1;
  m.seq = seq;
  m.p_W = p;
  m.p_cov = Matrix3::Identity() * pos_var;
  m.value = value;
  m.noise_variance = r;
  return m;
}

TEST(FieldMap, StartsAtThePrior) {
  FieldMap map(kGrid, Config());
  for (std::size_t c = 0; c < kGrid.size(); ++c) {
    EXPECT_DOUBLE_EQ(map.Estimate(c), 10.0);
    EXPECT_DOUBLE_EQ(map.Variance(c), 4.0);
  }
  EXPECT_DOUBLE_EQ(map.RegionInformation(0.01), static_cast<double>(kGrid.size()) / 4.0);
}

TEST(FieldMap, VarianceShrinksToScalarKalmanClosedForm) {
  // n measurements at a cell centre with tiny position error: the scalar
  // Kalman filter gives B = 1 / (1/B0 + n/R) and the posterior mean
  // (theta0/B0 + sum z / R) * B.
  const double b0 = 4.0, r = 0.25, theta0 = 10.0;
  FieldMap map(kGrid, Config(theta0, b0));
  const CellIndex cell{5, 4, 1};
  const std::size_t n_cell = kGrid.Linear(cell);
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, std::sqrt(r));
  const double truth = 13.0;
  double sum_z = 0.0;
  for (int n = 1; n <= 400; ++n) {
    const double z = truth + noise(rng);
    sum_z += z;
    const UpdateResult res = map.Update(At(kGrid.CellCenter(cell), z, r, 1e-10, static_cast<std::uint64_t>(n)));
    ASSERT_TRUE(res.ok()) << res.message;
    ASSERT_EQ(res.cells_touched, 1u);
    const double b_expect = 1.0 / (1.0 / b0 + n / r);
    EXPECT_NEAR(map.Variance(n_cell), b_expect, 1e-12 * b_expect);
    EXPECT_NEAR(map.Estimate(n_cell), (theta0 / b0 + sum_z / r) * b_expect, 1e-9);
  }
  EXPECT_NEAR(map.Estimate(n_cell), truth, 4.0 * std::sqrt(r / 400));
  // Other cells are untouched.
  EXPECT_DOUBLE_EQ(map.Variance(kGrid.Linear(CellIndex{0, 0, 0})), b0);
}

TEST(FieldMap, WidePositionCovarianceSpreadsTheUpdateAndShrinksLess) {
  const CellIndex cell{6, 5, 1};
  const std::size_t n_cell = kGrid.Linear(cell);
  FieldMap sharp(kGrid, Config()), wide(kGrid, Config());
  const UpdateResult rs = sharp.Update(At(kGrid.CellCenter(cell), 12.0, 0.1, 0.01));
  const UpdateResult rw = wide.Update(At(kGrid.CellCenter(cell), 12.0, 0.1, 2.0));
  ASSERT_TRUE(rs.ok() && rw.ok());
  EXPECT_GT(rw.cells_touched, 10 * rs.cells_touched);
  EXPECT_GT(wide.Variance(n_cell), 2.0 * sharp.Variance(n_cell));
  EXPECT_LT(std::abs(wide.Estimate(n_cell) - 12.0), std::abs(12.0 - 10.0));
  EXPECT_GT(std::abs(wide.Estimate(n_cell) - 12.0), std::abs(sharp.Estimate(n_cell) - 12.0));
  // The information added sums to less than 1/R: position doubt costs knowledge.
  const double gained = wide.RegionInformation(1e-9) - static_cast<double>(kGrid.size()) / 4.0;
  EXPECT_GT(gained, 0.0);
  EXPECT_LT(gained, 1.0 / 0.1);
}

TEST(FieldMap, BatchIsIndependentOfArrivalOrder) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0.5, 11.5), uy(0.5, 9.5), uz(0.2, 2.8), val(8.0, 14.0);
  std::vector<PointMeasurement> batch;
  for (int n = 0; n < 300; ++n) {
    PointMeasurement m = At(Vector3(ux(rng), uy(rng), uz(rng)), val(rng), 0.05, 0.6, static_cast<std::uint64_t>(n / 3));
    m.origin = static_cast<std::uint16_t>(n % 3);
    m.t_s = 5.0;
    m.p_cov(0, 1) = m.p_cov(1, 0) = 0.2;
    batch.push_back(m);
  }
  FieldMap a(kGrid, Config()), b(kGrid, Config()), c(kGrid, Config());
  a.UpdateBatch(batch);
  std::shuffle(batch.begin(), batch.end(), rng);
  b.UpdateBatch(batch);
  for (std::size_t n = 0; n < kGrid.size(); ++n) {
    EXPECT_NEAR(a.Estimate(n), b.Estimate(n), 1e-12);
    EXPECT_NEAR(a.Variance(n), b.Variance(n), 1e-12);
  }
  EXPECT_EQ(a.Checksum(), b.Checksum());
  // Applied one by one in arrival order, the P-weighted update is not
  // commutative: this is why the batch has a canonical order.
  for (const auto& m : batch) c.Update(m);
  EXPECT_NE(a.Checksum(), c.Checksum());
}

TEST(FieldMap, RejectsBadMeasurementsAndLeavesTheMapUnchanged) {
  FieldMap map(kGrid, Config());
  map.Update(At(Vector3(3, 3, 1), 11.0, 0.1, 0.5));
  const std::uint64_t before = map.Checksum();
  struct Case {
    PointMeasurement m;
    RejectReason reason;
    const char* text;
  };
  PointMeasurement nan_value = At(Vector3(3, 3, 1), std::nan(""), 0.1, 0.5);
  PointMeasurement bad_r = At(Vector3(3, 3, 1), 11.0, -1.0, 0.5);
  PointMeasurement zero_r = At(Vector3(3, 3, 1), 11.0, 0.0, 0.5);
  PointMeasurement outside = At(Vector3(3, 30, 1), 11.0, 0.1, 0.5);
  PointMeasurement nan_pos = At(Vector3(3, std::nan(""), 1), 11.0, 0.1, 0.5);
  PointMeasurement bad_cov = At(Vector3(3, 3, 1), 11.0, 0.1, 0.5);
  bad_cov.p_cov(2, 2) = -1.0;
  const Case cases[] = {
      {nan_value, RejectReason::kNotFinite, "value = nan, t_s = 0: must be finite"},
      {bad_r, RejectReason::kBadNoiseVariance, "noise_variance = -1: must be finite and > 0"},
      {zero_r, RejectReason::kBadNoiseVariance, "noise_variance = 0: must be finite and > 0"},
      {outside, RejectReason::kOutsideGrid, "must lie inside the grid"},
      {nan_pos, RejectReason::kNotFinite, "not finite"},
      {bad_cov, RejectReason::kBadCovariance, "p_cov: must be symmetric positive definite"},
  };
  for (const Case& c : cases) {
    const UpdateResult r = map.Update(c.m);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.reason, c.reason);
    EXPECT_THAT(r.message, HasSubstr(c.text));
    EXPECT_EQ(map.Checksum(), before);
  }
}

TEST(FieldMap, VarianceStaysPositiveOverManySeededTrials) {
  for (unsigned seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(0.0, 12.0), uy(0.0, 10.0), uz(0.0, 3.0), lr(-8.0, 1.0), lp(-6.0, 1.5);
    FieldMap map(kGrid, Config());
    for (int n = 0; n < 200; ++n) {
      const double r = std::pow(10.0, lr(rng));
      map.Update(At(Vector3(ux(rng), uy(rng), uz(rng)), 10.0 + lr(rng), r, std::pow(10.0, lp(rng))));
    }
    for (std::size_t c = 0; c < kGrid.size(); ++c) {
      ASSERT_GT(map.Variance(c), 0.0);
      ASSERT_LE(map.Variance(c), 4.0);
      ASSERT_TRUE(std::isfinite(map.Estimate(c)));
    }
  }
}

TEST(FieldMap, ChecksumIsDeterministicAndSensitive) {
  FieldMap a(kGrid, Config()), b(kGrid, Config());
  EXPECT_EQ(a.Checksum(), b.Checksum());
  a.Update(At(Vector3(3, 3, 1), 11.0, 0.1, 0.5));
  EXPECT_NE(a.Checksum(), b.Checksum());
  b.Update(At(Vector3(3, 3, 1), 11.0, 0.1, 0.5));
  EXPECT_EQ(a.Checksum(), b.Checksum());
}

// The map keeps its rows padded to whole cache lines (kGrid's rows of 12
// cells to 16); the state, the metrics and the checksum see the cells only.
TEST(FieldMap, StateAndMetricsSeeEveryCellAndNoPad) {
  FieldMap map(kGrid, Config());
  for (std::size_t c = 0; c < kGrid.size(); ++c) map.SetCell(c, 0.5 * static_cast<double>(c), 1.0 + 0.01 * static_cast<double>(c));
  const FieldMap::State s = map.SaveState();
  ASSERT_EQ(s.info.size(), kGrid.size());
  ASSERT_EQ(s.y.size(), kGrid.size());
  double variance_sum = 0.0, information = 0.0;
  for (std::size_t c = 0; c < kGrid.size(); ++c) {
    EXPECT_EQ(s.info[c], map.Information(c));
    EXPECT_EQ(s.y[c] / s.info[c], map.Estimate(c));
    variance_sum += map.Variance(c);
    information += std::min(map.Information(c), 1.0 / 1.5);
  }
  EXPECT_DOUBLE_EQ(map.MeanVariance(), variance_sum / static_cast<double>(kGrid.size()));
  EXPECT_DOUBLE_EQ(map.RegionInformation(1.5), information);

  FieldMap restored(kGrid, Config());
  EXPECT_NE(restored.Checksum(), map.Checksum());
  restored.RestoreState(s);
  EXPECT_EQ(restored.Checksum(), map.Checksum());
  for (std::size_t c = 0; c < kGrid.size(); ++c) {
    EXPECT_EQ(restored.Information(c), map.Information(c));
    EXPECT_EQ(restored.Estimate(c), map.Estimate(c));
  }
}

// A fixed short mission: correlated position errors (the stratified
// position mass), a rotating current with diffusion and process noise, 40
// steps. Its checksum is a constant: the map must come out the same on any
// machine (x86-64 with any of its vector clones, arm64 under
// `./auvmap cross arm64`). A deliberate change to the map's arithmetic
// changes the constant; then print the new one and update it here.
TEST(FieldMap, ChecksumOfAFixedMissionIsTheSameOnEveryMachine) {
  const Grid3 g({24, 20, 3}, Vector3(1.5, 1.5, 1.0), Vector3(-3.0, 2.0, 0.0));
  FieldMapConfig cfg = Config(12.0, 4.0);
  cfg.process_noise = 2e-4;
  cfg.diffusivity_m2_s = 0.01;
  FieldMap map(g, cfg);
  const SolidBodyRotation flow(15.0, 17.0, 0.01);
  const FlowStep step(flow.OnFaces(g, 0.0), 1.0, cfg);
  std::uint64_t seq = 0;
  for (int s = 0; s < 40; ++s) {
    std::vector<PointMeasurement> batch;
    for (int v = 0; v < 3; ++v) {
      PointMeasurement m = At(Vector3(1.0 + 0.61 * s + 4.0 * v, 4.0 + 0.43 * s + 3.0 * v, 0.4 + 0.5 * v),
                              12.0 + 0.05 * s - 0.3 * v, 0.02, 0.0, ++seq);
      m.origin = static_cast<std::uint16_t>(v + 1);
      m.t_s = s;
      m.p_cov << 0.64, 0.2, 0.0, 0.2, 0.5, 0.05, 0.0, 0.05, 0.04;
      batch.push_back(m);
    }
    for (const UpdateResult& r : map.UpdateBatch(batch)) ASSERT_TRUE(r.ok()) << r.message;
    map.Predict(step);
  }
  EXPECT_EQ(map.Checksum(), 0x48538f40c2d86349ull) << std::hex << "0x" << map.Checksum();
}

// The variance a flow uncertainty sigma_u adds to knowledge a old over a
// step [a, a + dt]: the integral of sigma_u^2 tau (1 - exp(-a / tau)) times
// the squared horizontal slope (Taylor's displacement, half of it along the
// gradient).
double TaylorGrowth(double sigma, double tau, double a, double dt) {
  return sigma * sigma * tau * (dt - tau * (std::exp(-a / tau) - std::exp(-(a + dt) / tau)));
}

// The estimate after a flow uncertainty took a cell from variance b to
// b + g: what it knew above the prior (mean m0, variance p0) is taken in
// proportion, so it goes back toward the prior mean.
double Reverted(double estimate, double b, double g, double m0, double p0) {
  const double floor = 1.0 / p0, before = 1.0 / b, after = 1.0 / (b + g);
  return (m0 * floor + (estimate * before - m0 * floor) * ((after - floor) / (before - floor))) / after;
}

// A flow uncertainty grows each cell's variance with its horizontal slope
// and the age of its knowledge: exactly so for a linear field known in
// every cell (central differences are exact, one-sided at a wall), and
// not at all for a vertical slope (the error is horizontal). The
// estimate goes back toward the prior mean as the knowledge goes.
TEST(FieldMap, FlowUncertaintyGrowsTheVarianceWithTheSlopeAndTheAge) {
  FieldMapConfig c = Config(10.0, 4.0);
  c.flow_uncertainty_m_s = 0.1;
  c.flow_error_time_s = 20.0;
  FieldMap map(kGrid, c);
  const double slope = 0.3, b0 = 1e-4;  // degC per m north, variance of every cell
  for (std::size_t n = 0; n < kGrid.size(); ++n) map.SetCell(n, 10.0 + slope * kGrid.Unlinear(n).i, b0);
  const std::size_t inner = kGrid.Linear({5, 4, 1}), wall = kGrid.Linear({0, 4, 1});
  EXPECT_EQ(map.KnowledgeAge(inner), 0.0);
  map.Predict(FaceVelocities(kGrid), 2.0);
  const double g = TaylorGrowth(0.1, 20.0, 0.0, 2.0) * slope * slope;
  EXPECT_NEAR(map.Variance(inner), b0 + g, 1e-12);
  EXPECT_NEAR(map.Variance(wall), b0 + g, 1e-12);
  EXPECT_NEAR(map.Estimate(inner), Reverted(10.0 + slope * 5, b0, g, 10.0, 4.0), 1e-9);
  EXPECT_LT(map.Estimate(inner), 10.0 + slope * 5);
  EXPECT_DOUBLE_EQ(map.KnowledgeAge(inner), 2.0);
  // Young knowledge grows as under a frozen error, by sigma^2 a per second
  // (sigma^2 dt^2 / 2 over the first step, to within a tenth here); old
  // knowledge by sigma^2 tau per second, as under white noise.
  EXPECT_NEAR(TaylorGrowth(0.1, 20.0, 0.0, 2.0), 0.01 * 2.0 * 2.0 / 2.0, 0.01 * 0.2);
  FieldMapConfig brief = c;
  brief.flow_error_time_s = 1.0;
  FieldMap old(kGrid, brief);
  for (std::size_t n = 0; n < kGrid.size(); ++n) old.SetCell(n, 10.0 + slope * kGrid.Unlinear(n).i, b0);
  for (int s = 0; s < 10; ++s) old.Predict(FaceVelocities(kGrid), 2.0);
  // Still linear (every inner cell lost alike); its slope now:
  const double now = 0.5 * (old.Estimate(kGrid.Linear({6, 4, 1})) - old.Estimate(kGrid.Linear({4, 4, 1})));
  const double before = old.Variance(inner);
  old.Predict(FaceVelocities(kGrid), 2.0);
  EXPECT_NEAR(old.Variance(inner), before + TaylorGrowth(0.1, 1.0, 20.0, 2.0) * now * now, 1e-12);
  EXPECT_NEAR(TaylorGrowth(0.1, 1.0, 20.0, 2.0), 0.01 * 1.0 * 2.0, 1e-9);
  // A vertical slope adds nothing.
  FieldMap layered(kGrid, c);
  for (std::size_t n = 0; n < kGrid.size(); ++n) layered.SetCell(n, 10.0 + slope * kGrid.Unlinear(n).k, b0);
  layered.Predict(FaceVelocities(kGrid), 2.0);
  EXPECT_DOUBLE_EQ(layered.Variance(inner), b0);
  // Never above the prior, and then the prior's mean.
  FieldMap steep(kGrid, c);
  for (std::size_t n = 0; n < kGrid.size(); ++n) steep.SetCell(n, 100.0 * kGrid.Unlinear(n).i, b0);
  for (int s = 0; s < 10; ++s) steep.Predict(FaceVelocities(kGrid), 2.0);
  EXPECT_DOUBLE_EQ(steep.Variance(inner), 4.0);
  EXPECT_DOUBLE_EQ(steep.Estimate(inner), 10.0);
  // Without an uncertainty, nothing changes and no age is kept.
  FieldMap known(kGrid, Config(10.0, 4.0));
  known.SetCell(inner, 11.0, b0);
  known.Predict(FaceVelocities(kGrid), 2.0);
  EXPECT_DOUBLE_EQ(known.Variance(inner), b0);
  EXPECT_EQ(known.KnowledgeAge(inner), 0.0);
  EXPECT_TRUE(known.SaveState().age.empty());
}

// The slope is taken over the span the water may have come from, one RMS
// displacement either side: a cell on a flat plateau beside a front gains
// nothing while its knowledge is young and the front is beyond reach, and
// gains once the displacement reaches it; at a front the slope over a wide
// span is the front's step over the span, not its steepest local slope.
TEST(FieldMap, FlowUncertaintyReachesAsFarAsTheWaterMayHaveMoved) {
  FieldMapConfig c = Config(10.0, 4.0);
  c.flow_uncertainty_m_s = 0.1;
  c.flow_error_time_s = 1000.0;  // about frozen over these ages: the reach along an axis about 0.1 a / sqrt(2)
  const double b0 = 1e-4;
  auto front = [&](FieldMap& m) {  // 10 north of i = 7.5, 11 south of it
    for (std::size_t n = 0; n < kGrid.size(); ++n) m.SetCell(n, kGrid.Unlinear(n).i >= 8 ? 11.0 : 10.0, b0);
  };
  const std::size_t plateau = kGrid.Linear({3, 4, 1});  // 4.5 m from the front
  FieldMap young(kGrid, c);
  front(young);
  young.Predict(FaceVelocities(kGrid), 2.0);  // reach 0: one cell either side, flat
  EXPECT_DOUBLE_EQ(young.Variance(plateau), b0);
  FieldMap aged(kGrid, c);
  front(aged);
  for (int s = 0; s < 40; ++s) aged.Predict(FaceVelocities(kGrid), 2.0);  // age 80 s
  const double reach = std::sqrt(0.01 * 1000.0 * (78.0 + 1000.0 * std::expm1(-78.0 / 1000.0)));
  ASSERT_GT(reach, 4.5);  // the last steps' span reached the front
  EXPECT_GT(aged.Variance(plateau), 10 * b0);
  // At the front after the same time: over the reach's span, not the one
  // cell across the step (1 degC per m would have added ten times more).
  const std::size_t edge = kGrid.Linear({7, 4, 1});
  FieldMap narrow(kGrid, c);
  front(narrow);
  narrow.Predict(FaceVelocities(kGrid), 2.0);
  EXPECT_NEAR(narrow.Variance(edge), b0 + TaylorGrowth(0.1, 1000.0, 0.0, 2.0) * 0.25, 1e-12);  // (1 / 2 m)^2
}

// At an edge of knowledge (known water beside unknown water of the same
// estimate) the water that may have come from beyond the edge brings the
// prior's variance: the closed form for a Gaussian displacement of RMS s
// along the axis is the share Phi(-d / s) of water from beyond an edge d
// away. The variance's curvature over the span, at half weight, follows
// it to within 0.05 of the gap (at full weight it takes 0.37 to 0.52 where
// Phi gives 0.25 to 0.37); the unknown water stays at the prior, and the
// estimates, alike on both sides, stay.
TEST(FieldMap, FlowUncertaintyBringsInTheVarianceFromBeyondAnEdgeOfKnowledge) {
  const Grid3 line({80, 1, 1}, Vector3(1.0, 1.0, 1.0), Vector3::Zero());
  FieldMapConfig c = Config(10.0, 0.3);
  c.flow_uncertainty_m_s = 0.1;
  c.flow_error_time_s = 50.0;
  FieldMap map(line, c);
  const int edge = 40;  // cells 0 .. 39 known, 40 .. 79 unknown
  const double b0 = 0.01, prior = 0.3;
  for (int i = 0; i < edge; ++i) map.SetCell(line.Linear({i, 0, 0}), 10.0, b0);
  auto spread = [&](double a) { return std::sqrt(0.01 * 50.0 * (a + 50.0 * std::expm1(-a / 50.0))); };
  for (const int back : {2, 4}) {
    const double d = back - 0.5;  // from the cell's centre to the edge, m
    FieldMap m = map;
    double age = 0.0;
    for (const double ratio : {1.5, 2.0, 3.0}) {
      while (spread(age) < ratio * d) {
        m.Predict(FaceVelocities(line), 1.0);
        age += 1.0;
      }
      const std::size_t cell = line.Linear({edge - back, 0, 0});
      const double share = (m.Variance(cell) - b0) / (prior - b0);
      const double exact = 0.5 * std::erfc(d / (spread(age) * std::sqrt(2.0)));
      EXPECT_NEAR(share, exact, 0.05) << back << " cells from the edge, s = " << spread(age) << " m";
      EXPECT_DOUBLE_EQ(m.Variance(line.Linear({edge + back, 0, 0})), prior);
      EXPECT_NEAR(m.Estimate(cell), 10.0, 1e-12);
    }
  }
  // Land is no water that could have come in: beside it the known water
  // keeps its variance, though land holds the prior's.
  FieldMap coast = map;
  std::vector<std::uint8_t> land(line.size(), 0);
  for (int i = edge; i < 80; ++i) land[line.Linear({i, 0, 0})] = 1;
  coast.SetLand(land);
  for (int s = 0; s < 400; ++s) coast.Predict(FaceVelocities(line), 1.0);
  ASSERT_GT(spread(400.0), 3.0 * 1.5);  // the span has long reached past the edge
  EXPECT_DOUBLE_EQ(coast.Variance(line.Linear({edge - 2, 0, 0})), b0);
  EXPECT_DOUBLE_EQ(coast.Variance(line.Linear({edge - 1, 0, 0})), b0);
}

// The age of a cell's knowledge: a measurement makes it the
// information-weighted mean of what the cell knew above the prior (its old
// age) and of the sample (0); it moves with the water; water entering the
// grid is new; a checkpoint keeps it.
TEST(FieldMap, KnowledgeAgeIsWeighedByInformationAndCarriedWithTheWater) {
  FieldMapConfig c = Config(10.0, 4.0);
  c.flow_uncertainty_m_s = 0.1;
  FieldMap map(kGrid, c);
  const std::size_t cell = kGrid.Linear({5, 4, 1});
  for (std::size_t n = 0; n < kGrid.size(); ++n) map.SetCell(n, 10.0, 0.5);
  for (int s = 0; s < 5; ++s) map.Predict(FaceVelocities(kGrid), 2.0);
  EXPECT_DOUBLE_EQ(map.KnowledgeAge(cell), 10.0);
  const double info_before = map.Information(cell);
  ASSERT_TRUE(map.Update(At(kGrid.CellCenter(cell), 10.0, 0.5, 1e-8)).ok());
  const double floor = 1.0 / 4.0;
  EXPECT_NEAR(map.KnowledgeAge(cell), 10.0 * (info_before - floor) / (map.Information(cell) - floor), 1e-9);
  EXPECT_LT(map.KnowledgeAge(cell), 10.0);
  // One cell east per step: east of the young cell its age arrives; the
  // west wall's cells take in new water.
  FieldMap carried(kGrid, c);
  for (std::size_t n = 0; n < kGrid.size(); ++n) carried.SetCell(n, 10.0, 0.5);
  carried.Predict(FaceVelocities(kGrid), 3.0);  // every age 3
  carried.SetCell(cell, 10.0, 0.5);             // this one 0
  FaceVelocities east(kGrid);
  for (double& u : east.uy) u = 0.5;
  const FieldMap::State kept = carried.SaveState();
  carried.Predict(east, 2.0);
  EXPECT_DOUBLE_EQ(carried.KnowledgeAge(kGrid.Linear({5, 5, 1})), 2.0);
  EXPECT_DOUBLE_EQ(carried.KnowledgeAge(kGrid.Linear({5, 6, 1})), 5.0);
  EXPECT_DOUBLE_EQ(carried.KnowledgeAge(kGrid.Linear({5, 0, 1})), 2.0);
  // Half a cell: the mean of the two.
  carried.RestoreState(kept);
  EXPECT_DOUBLE_EQ(carried.KnowledgeAge(cell), 0.0);
  carried.Predict(east, 1.0);
  EXPECT_DOUBLE_EQ(carried.KnowledgeAge(kGrid.Linear({5, 5, 1})), 1.0 + 1.5);
}

// Land is no cell of the map: it stays at the prior whatever comes, a
// measurement's mass on it goes to the water cells, a measurement wholly
// on land is refused, and the metrics count water only.
TEST(FieldMap, LandStaysAtThePriorAndCountsInNoMetric) {
  FieldMap map(kGrid, Config(10.0, 4.0));
  std::vector<std::uint8_t> land(kGrid.size(), 0);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 6; i < 12; ++i) land[kGrid.Linear({i, j, k})] = 1;  // the north half
  map.SetLand(land);
  EXPECT_EQ(map.WaterCells(), kGrid.size() / 2);
  EXPECT_TRUE(map.IsLand(kGrid.Linear({8, 2, 1})));
  // On the coast: a wide position spreads over land and water; only water
  // learns, and by the whole mass (as if the sample were known in water).
  const UpdateResult coast = map.Update(At(Vector3(6.0, 4.5, 1.5), 13.0, 0.01, 1.0));
  ASSERT_TRUE(coast.ok());
  EXPECT_DOUBLE_EQ(map.Variance(kGrid.Linear({7, 4, 1})), 4.0);
  EXPECT_DOUBLE_EQ(map.Estimate(kGrid.Linear({7, 4, 1})), 10.0);
  EXPECT_LT(map.Variance(kGrid.Linear({5, 4, 1})), 4.0);
  // Wholly on land: refused, the map unchanged.
  const std::uint64_t before = map.Checksum();
  const UpdateResult inland = map.Update(At(Vector3(10.5, 4.5, 1.5), 13.0, 0.01, 1e-4));
  EXPECT_EQ(inland.reason, RejectReason::kOnLand);
  EXPECT_THAT(inland.message, HasSubstr("its position mass lies on land only"));
  EXPECT_EQ(map.Checksum(), before);
  // Metrics: water only. One known water cell among 180.
  FieldMap lone(kGrid, Config(10.0, 4.0));
  lone.SetLand(land);
  lone.SetCell(kGrid.Linear({2, 2, 1}), 11.0, 0.01);
  EXPECT_NEAR(lone.MeanVariance(), (179 * 4.0 + 0.01) / 180.0, 1e-12);
  EXPECT_NEAR(lone.RegionInformation(0.01), 179 / 4.0 + 100.0, 1e-9);
  // A prediction (a current flowing north, onto the land) leaves the land
  // at the prior.
  FaceVelocities faces(kGrid);
  for (double& u : faces.ux) u = 0.5;
  lone.SetCell(kGrid.Linear({5, 2, 1}), 12.0, 0.01);
  lone.Predict(faces, 2.0);
  for (std::size_t c = 0; c < kGrid.size(); ++c)
    if (land[c]) {
      ASSERT_DOUBLE_EQ(lone.Variance(c), 4.0) << c;
      ASSERT_DOUBLE_EQ(lone.Estimate(c), 10.0) << c;
    }
}

TEST(FieldMapConfig, EveryRuleNamesFieldValueAndRule) {
  auto message = [](FieldMapConfig c) {
    try {
      c.ValidateOrThrow();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FieldMapConfig c;
  c.prior_variance = 0;
  EXPECT_EQ(message(c), "map.prior_variance = 0: must be finite and > 0");
  c = {};
  c.prior_mean = std::nan("");
  EXPECT_EQ(message(c), "map.prior_mean = nan: must be finite");
  c = {};
  c.process_noise = -1;
  EXPECT_EQ(message(c), "map.process_noise = -1: must be finite and >= 0");
  c = {};
  c.diffusivity_m2_s = -0.5;
  EXPECT_EQ(message(c), "map.diffusivity_m2_s = -0.5: must be finite and >= 0");
  c = {};
  c.max_courant = 2;
  EXPECT_EQ(message(c), "map.max_courant = 2: must be in (0, 1]");
}

}  // namespace
}  // namespace auvmap
