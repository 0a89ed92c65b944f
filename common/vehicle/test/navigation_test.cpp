// Navigation error model: closed forms for the covariance growth and the
// fixes, and the consistency of the estimate with its covariance (the
// normalised estimation error squared is chi-square with 3 degrees of
// freedom over many seeded runs).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/navigation.hpp"
#include "auvmap/common/sensor.hpp"

namespace auvmap {
namespace {

NavigationConfig Quiet() {
  NavigationConfig c;
  c.initial_sigma_m = 0.0;
  c.random_walk_m2_per_s = 0.0;
  c.drift_correlation_m = 1e12;  // constant scale and heading errors
  c.gnss_max_depth_m = 0.0;
  return c;
}

// Drives a model along straight legs at 1 m/s with 1 s steps.
void Leg(NavigationModel& nav, Vector3& p, double& t, const Vector3& dir, int seconds) {
  for (int i = 0; i < seconds; ++i) {
    p += dir;
    t += 1.0;
    nav.Advance(p, t);
  }
}

TEST(Navigation, StraightTrackSigmaGrowsWithDistanceAlongAndAcross) {
  NavigationConfig c = Quiet();
  c.scale_fraction = 0.002;
  c.drift_fraction = 0.005;
  Vector3 p(0, 0, 10);
  double t = 0.0;
  NavigationModel nav(c, p, t, 1);
  Leg(nav, p, t, Vector3(1, 0, 0), 1000);  // 1000 m north
  const auto& P = nav.covariance();
  EXPECT_NEAR(P(0, 0), std::pow(0.002 * 1000, 2), 1e-6);  // along track: scale
  EXPECT_NEAR(P(1, 1), std::pow(0.005 * 1000, 2), 1e-6);  // across: heading
  EXPECT_NEAR(P(0, 1), 0.0, 1e-9);
}

TEST(Navigation, CovarianceIsElongatedAcrossADiagonalTrack) {
  NavigationConfig c = Quiet();
  Vector3 p(0, 0, 10);
  double t = 0.0;
  NavigationModel nav(c, p, t, 1);
  const Vector3 dir = Vector3(1, 1, 0) / std::sqrt(2.0);
  Leg(nav, p, t, dir, 500);
  const double d2 = 500.0 * 500.0, sa2 = 0.002 * 0.002, sc2 = 0.005 * 0.005;
  const auto& P = nav.covariance();
  EXPECT_NEAR(P(0, 1), d2 * (sa2 - sc2) / 2.0, 1e-6);
  EXPECT_NEAR(P(0, 0), d2 * (sa2 + sc2) / 2.0, 1e-6);
  const NavFix f = nav.Estimate();
  EXPECT_DOUBLE_EQ(f.p_cov(0, 1), P(0, 1));
  EXPECT_DOUBLE_EQ(f.p_cov(1, 0), P(0, 1));
  EXPECT_DOUBLE_EQ(f.p_cov(2, 2), c.depth_sigma_m * c.depth_sigma_m);
  EXPECT_EQ(f.p_cov(0, 2), 0.0);
}

TEST(Navigation, RandomWalkGrowsWithTimeAtRest) {
  NavigationConfig c = Quiet();
  c.initial_sigma_m = 0.5;
  c.random_walk_m2_per_s = 0.002;
  Vector3 p(5, 5, 10);
  NavigationModel nav(c, p, 0.0, 1);
  for (int i = 1; i <= 300; ++i) nav.Advance(p, i * 1.0);
  EXPECT_NEAR(nav.covariance()(0, 0), 0.25 + 0.002 * 300, 1e-9);
  EXPECT_NEAR(nav.covariance()(1, 1), 0.25 + 0.002 * 300, 1e-9);
}

TEST(Navigation, LongTracksGrowLikeARandomWalkInDistance) {
  // Many correlation lengths: the heading error decorrelates, so the
  // cross-track variance grows by about 2 sigma^2 L per metre.
  NavigationConfig c = Quiet();
  c.scale_fraction = 0.0;
  c.drift_correlation_m = 100.0;
  Vector3 p(0, 0, 10);
  double t = 0.0;
  NavigationModel nav(c, p, t, 1);
  Leg(nav, p, t, Vector3(1, 0, 0), 20000);
  const double expected = 2.0 * 0.005 * 0.005 * 100.0 * 20000.0;
  EXPECT_NEAR(nav.covariance()(1, 1) / expected, 1.0, 0.02);
}

TEST(Navigation, GnssFixAtTheSurfaceIsTheScalarKalmanUpdate) {
  NavigationConfig c = Quiet();
  c.initial_sigma_m = 10.0;
  c.gnss_max_depth_m = 0.5;
  c.gnss_sigma_m = 3.0;
  const Vector3 p(0, 0, 0.2);
  NavigationModel nav(c, p, 0.0, 1);
  nav.Advance(p, 0.0);
  EXPECT_EQ(nav.gnss_fixes(), 1u);
  EXPECT_NEAR(nav.covariance()(0, 0), 1.0 / (1.0 / 100.0 + 1.0 / 9.0), 1e-9);
  EXPECT_TRUE(nav.Estimate().at_surface);
  nav.Advance(p, 0.5);  // at most one fix per second
  EXPECT_EQ(nav.gnss_fixes(), 1u);
  nav.Advance(p, 1.0);
  EXPECT_EQ(nav.gnss_fixes(), 2u);
  nav.Advance(Vector3(0, 0, 3.0), 2.0);  // dived: no fix
  EXPECT_EQ(nav.gnss_fixes(), 2u);
  EXPECT_FALSE(nav.Estimate().at_surface);
}

TEST(Navigation, AcousticFixesComeAtTheirInterval) {
  NavigationConfig c = Quiet();
  c.acoustic_fix_interval_s = 60.0;
  c.acoustic_sigma_m = 2.0;
  Vector3 p(0, 0, 10);
  double t = 0.0;
  NavigationModel nav(c, p, t, 1);
  Leg(nav, p, t, Vector3(1, 0, 0), 600);
  EXPECT_EQ(nav.acoustic_fixes(), 10u);
  // Without fixes the cross-track sigma would be 3 m after 600 m; the fixes
  // (2 m) keep it below their own accuracy.
  EXPECT_LT(nav.covariance()(1, 1), 4.0);
}

TEST(Navigation, SameSeedSameErrorsOtherSeedOthers) {
  NavigationConfig c;
  auto run = [&](std::uint64_t seed) {
    Vector3 p(0, 0, 10);
    double t = 0.0;
    NavigationModel nav(c, p, t, seed);
    Leg(nav, p, t, Vector3(1, 0, 0), 100);
    return nav.Estimate().p_W;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

// Wilson-Hilferty: the p-quantile of chi-square with k degrees of freedom.
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

TEST(Navigation, NeesIsChiSquareWithThreeDegreesOfFreedom) {
  // A survey with everything switched on: launch error, scale and heading
  // errors that decorrelate, a random walk, acoustic fixes every 120 s, a
  // surfacing with GNSS fixes, then another dive. The NEES
  // e^T P^-1 e of the estimate is checked at several times over 1000 runs:
  // the sum over runs is chi-square with 3 * 1000 degrees of freedom.
  NavigationConfig c;
  c.initial_sigma_m = 0.5;
  c.drift_fraction = 0.01;
  c.scale_fraction = 0.003;
  c.drift_correlation_m = 300.0;
  c.random_walk_m2_per_s = 0.002;
  c.acoustic_fix_interval_s = 120.0;
  c.acoustic_sigma_m = 1.5;
  c.gnss_sigma_m = 3.0;
  constexpr int kRuns = 1000;
  const std::vector<int> checkpoints = {30, 150, 299, 420, 610, 700};
  std::vector<double> nees_sum(checkpoints.size(), 0.0);
  int inside95 = 0, total = 0;
  for (int run = 0; run < kRuns; ++run) {
    Vector3 p(0, 0, 5);
    NavigationModel nav(c, p, 0.0, StreamSeed(42, 7, static_cast<std::uint64_t>(run)));
    std::size_t next = 0;
    for (int s = 1; s <= 700; ++s) {
      // Lanes of 100 m north and south joined by 20 m legs east; at
      // 400..440 s the vehicle is at the surface.
      const int lane = (s / 120) % 2;
      Vector3 step = (s % 120) < 100 ? Vector3(lane ? -1.0 : 1.0, 0, 0) : Vector3(0, 1, 0);
      p += step;
      p.z() = (s >= 400 && s < 440) ? 0.1 : 5.0;
      nav.Advance(p, s);
      if (next < checkpoints.size() && s == checkpoints[next]) {
        const NavFix f = nav.Estimate();
        const Vector3 e = f.p_W - p;
        const double nees = e.dot(f.p_cov.ldlt().solve(e));
        nees_sum[next] += nees;
        inside95 += nees <= 7.8147 ? 1 : 0;  // chi2(3) 95% quantile
        ++total;
        ++next;
      }
    }
    EXPECT_GT(nav.gnss_fixes(), 30u);
    EXPECT_EQ(nav.acoustic_fixes(), 5u);
  }
  const double k = 3.0 * kRuns;
  for (std::size_t i = 0; i < checkpoints.size(); ++i) {
    // Two-sided 99.9% bounds (z = 3.29) per checkpoint.
    EXPECT_GT(nees_sum[i], ChiSquareQuantile(k, -3.29)) << "t = " << checkpoints[i];
    EXPECT_LT(nees_sum[i], ChiSquareQuantile(k, 3.29)) << "t = " << checkpoints[i];
  }
  const double share = static_cast<double>(inside95) / total;
  EXPECT_NEAR(share, 0.95, 0.025);
}

TEST(Navigation, ConfigRulesNameTheField) {
  NavigationConfig c;
  c.scale_fraction = 0.5;
  try {
    c.ValidateOrThrow("vehicles[1].navigation");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "vehicles[1].navigation.scale_fraction = 0.5: must be in [0, 0.2] (20% of distance)");
  }
  c = NavigationConfig{};
  c.drift_correlation_m = 0.0;
  EXPECT_THROW(c.ValidateOrThrow(), InputError);
  c = NavigationConfig{};
  c.gnss_max_depth_m = 9.0;
  EXPECT_THROW(c.ValidateOrThrow(), InputError);
}

TEST(Sensor, SamplesFallAtTheRate) {
  SensorConfig c;
  c.rate_hz = 4.0;
  SensorModel s(c, 2.0, 1);
  int taken = 0;
  for (int i = 0; i <= 500; ++i) {  // 10 s of 0.02 s steps from t = 2
    const double t = 2.0 + 0.02 * i;
    while (s.Due(t)) {
      s.Sample(0.0);
      ++taken;
    }
  }
  EXPECT_EQ(taken, 41);  // t = 2, 2.25, ..., 12
  EXPECT_FALSE(s.Due(1.99));
}

TEST(Sensor, NoiseHasTheConfiguredVariance) {
  SensorConfig c;
  c.noise_variance = 0.04;
  SensorModel s(c, 0.0, 3);
  constexpr int kN = 40000;
  double sum = 0.0, sq = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double v = s.Sample(12.0) - 12.0;
    sum += v;
    sq += v * v;
  }
  const double mean = sum / kN, var = sq / kN - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4.0 * std::sqrt(0.04 / kN));
  EXPECT_NEAR(var / 0.04, 1.0, 4.0 * std::sqrt(2.0 / kN));  // 4 sigma of the sample variance
  EXPECT_EQ(s.count(), static_cast<std::uint64_t>(kN));
}

// The backseat's covariance for a frontseat's navigation follows the
// model's filter exactly over the same track and fixes.
TEST(Navigation, DeadReckoningCovarianceIsTheModelsFiltersCovariance) {
  for (const double acoustic_s : {0.0, 2.0}) {
    NavigationConfig c;
    c.acoustic_fix_interval_s = acoustic_s;
    c.acoustic_sigma_m = 0.2;
    NavigationModel model(c, Vector3(0, 0, 0.2), 0.0, 11);
    DeadReckoningCovariance backseat(c, Vector3(0, 0, 0.2), 0.0);
    double next_fix = 0.0;
    for (int k = 1; k <= 600; ++k) {
      const double t = k;
      const Vector3 p(1.5 * t * std::cos(0.01 * t), 40 * std::sin(0.005 * t), k < 300 ? 5.0 : 0.2);
      model.Advance(p, t);
      backseat.Advance(p, t);
      if (p.z() <= c.gnss_max_depth_m && t + 1e-9 >= next_fix) {  // the model's GNSS schedule
        backseat.Fix(c.gnss_sigma_m);
        next_fix = t + 1.0;
      }
      ASSERT_LT((model.covariance() - backseat.state_covariance()).cwiseAbs().maxCoeff(), 1e-9) << "t = " << t;
    }
    EXPECT_GT(model.gnss_fixes(), 0u);
    EXPECT_EQ(model.acoustic_fixes(), acoustic_s > 0.0 ? 300u : 0u);
    EXPECT_EQ(backseat.Covariance()(2, 2), c.depth_sigma_m * c.depth_sigma_m);
  }
}

}  // namespace
}  // namespace auvmap
