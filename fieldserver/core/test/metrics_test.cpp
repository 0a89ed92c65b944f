// Metrics against values worked out by hand on small maps.
#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/fieldserver/metrics.hpp"

namespace auvmap::fieldserver {
namespace {

FieldMapConfig Prior() {
  FieldMapConfig c;
  c.prior_mean = 10.0;
  c.prior_variance = 1.0;
  return c;
}

TEST(Metrics, PriorMapHasNoInformationBeyondThePriorAndNoMeasuredCells) {
  const Grid3 g({4, 5, 2}, Vector3(1, 1, 1), Vector3::Zero());
  const FieldMap map(g, Prior());
  MetricsConfig c;
  c.r_ref = 0.01;
  const std::vector<float> truth(g.size(), 10.5f);
  const MapMetrics m = Evaluate(map, c, 3, 3.0, &truth);
  EXPECT_EQ(m.step, 3u);
  EXPECT_DOUBLE_EQ(m.information, 40.0);  // 40 cells of 1/B = 1
  EXPECT_DOUBLE_EQ(m.best_attainable, 4000.0);
  EXPECT_DOUBLE_EQ(m.information_share, 0.01);
  EXPECT_DOUBLE_EQ(m.mean_variance, 1.0);
  EXPECT_DOUBLE_EQ(m.coverage, 0.0);
  EXPECT_EQ(m.measured_cells, 0u);
  ASSERT_TRUE(m.rmse);
  EXPECT_NEAR(*m.rmse, 0.5, 1e-12);
  EXPECT_FALSE(m.consistency);  // nothing measured
}

TEST(Metrics, CappedInformationCoverageRmseAndConsistencyByHand) {
  const Grid3 g({2, 2, 1}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMap map(g, Prior());
  map.SetCell(0, 11.0, 0.005);  // better than the sensor: capped at 1/r = 100
  map.SetCell(1, 12.0, 0.02);   // information 50, covered (<= 2 r), measured
  map.SetCell(2, 10.0, 0.25);   // information 4, measured (<= 0.5 prior)
  // cell 3 stays at the prior: information 1
  MetricsConfig c;
  c.r_ref = 0.01;
  const std::vector<float> truth = {11.1f, 11.8f, 10.5f, 10.0f};
  const MapMetrics m = Evaluate(map, c, 0, 0.0, &truth);
  EXPECT_NEAR(m.information, 100 + 50 + 4 + 1, 1e-9);
  EXPECT_NEAR(m.information_share, 155.0 / 400.0, 1e-12);
  EXPECT_NEAR(m.mean_variance, (0.005 + 0.02 + 0.25 + 1.0) / 4, 1e-12);
  EXPECT_DOUBLE_EQ(m.coverage, 0.5);
  EXPECT_EQ(m.measured_cells, 3u);
  const double e0 = 11.0 - 11.1f, e1 = 12.0 - 11.8f, e2 = 10.0 - 10.5f;
  EXPECT_NEAR(*m.rmse, std::sqrt((e0 * e0 + e1 * e1 + e2 * e2) / 4), 1e-12);
  EXPECT_NEAR(*m.consistency, (e0 * e0 / 0.005 + e1 * e1 / 0.02 + e2 * e2 / 0.25) / 3, 1e-9);
}

TEST(Metrics, WithoutTruthThereIsNoRmse) {
  const Grid3 g({2, 2, 1}, Vector3(1, 1, 1), Vector3::Zero());
  const FieldMap map(g, Prior());
  const MapMetrics m = Evaluate(map, MetricsConfig{}, 0, 0.0);
  EXPECT_FALSE(m.rmse);
  EXPECT_FALSE(m.consistency);
}

TEST(Metrics, TruthOfTheWrongSizeIsAnError) {
  const Grid3 g({2, 2, 1}, Vector3(1, 1, 1), Vector3::Zero());
  const FieldMap map(g, Prior());
  const std::vector<float> truth(3, 0.0f);
  try {
    Evaluate(map, MetricsConfig{}, 0, 0.0, &truth);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "truth: 3 values: must be one per map cell (4)");
  }
}

TEST(Metrics, ConfigRulesNameTheField) {
  MetricsConfig c;
  c.coverage_factor = 0.5;
  try {
    c.ValidateOrThrow();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--coverage-factor = 0.5: must be finite and >= 1");
  }
}

TEST(Metrics, TimeToShareInterpolatesBetweenRows) {
  std::vector<MapMetrics> rows(3);
  rows[0].t_s = 0;
  rows[0].information_share = 0.1;
  rows[1].t_s = 10;
  rows[1].information_share = 0.8;
  rows[2].t_s = 20;
  rows[2].information_share = 1.0;
  EXPECT_NEAR(*TimeToShare(rows, 0.9), 15.0, 1e-12);
  EXPECT_NEAR(*TimeToShare(rows, 0.05), 0.0, 1e-12);
  EXPECT_FALSE(TimeToShare(rows, 1.01));
}

TEST(Metrics, TimeToVarianceRemovedInterpolatesTheShareOfThePrior) {
  std::vector<MapMetrics> rows(3);
  const double prior = 0.25;
  rows[0].t_s = 0;
  rows[0].mean_variance = prior;  // nothing removed
  rows[1].t_s = 100;
  rows[1].mean_variance = 0.15;  // 40% removed
  rows[2].t_s = 200;
  rows[2].mean_variance = 0.05;  // 80% removed
  EXPECT_NEAR(*TimeToVarianceRemoved(rows, prior, 0.5), 125.0, 1e-9);
  EXPECT_NEAR(*TimeToVarianceRemoved(rows, prior, 0.8), 200.0, 1e-9);
  EXPECT_NEAR(*TimeToVarianceRemoved(rows, prior, 0.0), 0.0, 1e-12);
  EXPECT_FALSE(TimeToVarianceRemoved(rows, prior, 0.9));
}

TEST(Metrics, AgreedThroughIsTheFirstMeasurementSomeoneLacks) {
  MeasurementLog log;
  for (std::uint16_t origin : {std::uint16_t{1}, std::uint16_t{2}})
    for (std::uint64_t seq = 1; seq <= 10; ++seq) {
      PointMeasurement m;
      m.origin = origin;
      m.seq = seq;
      m.t_s = static_cast<double>(seq) + 0.1 * static_cast<double>(origin);
      m.noise_variance = 0.01;
      log.Add(m);
    }
  // Everyone holds everything: agreed through now.
  EXPECT_DOUBLE_EQ(AgreedThrough(log, {{{1, 10}, {2, 10}}, {{1, 10}, {2, 10}}}, 30.0), 30.0);
  // One participant lacks origin 2 from seq 4 (taken at 4.2 s).
  EXPECT_DOUBLE_EQ(AgreedThrough(log, {{{1, 10}, {2, 10}}, {{1, 10}, {2, 3}}}, 30.0), 4.2);
  // Another has not heard of origin 1 at all: its first measurement bounds it.
  EXPECT_DOUBLE_EQ(AgreedThrough(log, {{{2, 10}}, {{1, 10}, {2, 3}}}, 30.0), 1.1);
  // A participant holds more of origin 1 than this log (seq 11 and on,
  // times unknown here): the last measurement all hold bounds it.
  EXPECT_DOUBLE_EQ(AgreedThrough(log, {{{1, 14}, {2, 10}}, {{1, 10}, {2, 10}}}, 30.0), 10.1);
  // An origin only a participant knows: nothing is agreed.
  EXPECT_DOUBLE_EQ(AgreedThrough(log, {{{1, 10}, {2, 10}, {3, 5}}}, 30.0), 0.0);
}

}  // namespace
}  // namespace auvmap::fieldserver
