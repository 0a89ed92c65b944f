// How much knowledge survives being carried by the vortex flow, and whether
// the carried map stays honest about its errors (PAPER.md, Pitfalls).
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/lid_driven_cavity.hpp"

namespace auvmap {
namespace {

const Grid3 kVortexGrid({40, 40, 2}, Vector3(1, 1, 1), Vector3::Zero());

LidDrivenCavity VortexFlow() {
  LidDrivenCavityConfig cfg;
  cfg.side_m = 40.0;
  cfg.lid_speed_m_s = 1.0;
  cfg.reynolds = 100.0;
  return LidDrivenCavity(cfg);
}

// Back-traces p through the flow for `seconds` with RK4 at 0.05 s.
Vector3 BackTrace(const FlowField& flow, Vector3 p, double seconds) {
  const double h = -0.05;
  for (int s = 0; s < static_cast<int>(seconds / 0.05 + 0.5); ++s) {
    const Vector3 k1 = flow.Velocity(p, 0), k2 = flow.Velocity(p + 0.5 * h * k1, 0);
    const Vector3 k3 = flow.Velocity(p + 0.5 * h * k2, 0), k4 = flow.Velocity(p + h * k3, 0);
    p += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return p;
}

TEST(KnowledgeTransport, MeasuredDiscKeepsNinetyPercentOfItsInformationAfter60s) {
  const LidDrivenCavity flow = VortexFlow();
  const double r = 0.01;
  FieldMapConfig cfg;
  cfg.prior_mean = 10.0;
  cfg.prior_variance = 4.0;  // no diffusion, no process noise
  FieldMap map(kVortexGrid, cfg);
  const Vector3 center(28.0, 14.0, 0.0);  // in the fast upper part of the vortex
  int disc_cells = 0;
  for (std::size_t n = 0; n < kVortexGrid.size(); ++n) {
    const Vector3 d = kVortexGrid.CellCenter(n) - center;
    if (d.head<2>().norm() <= 6.0) {
      map.SetCell(n, 11.0, r);
      ++disc_cells;
    }
  }
  const double baseline = static_cast<double>(kVortexGrid.size()) / cfg.prior_variance;
  const double before = map.RegionInformation(r) - baseline;
  const FaceVelocities faces = flow.OnFaces(kVortexGrid, 0.0);
  int substeps = 0;
  for (int s = 0; s < 60; ++s) substeps += map.Predict(faces, 1.0).substeps;
  const double after = map.RegionInformation(r) - baseline;
  const double kept = after / before;
  std::printf("disc of %d cells: %.1f%% of its information kept after 60 s (%d sub-steps)\n", disc_cells, 100 * kept,
              substeps);
  EXPECT_GE(kept, 0.90);

  // The pitfall this scheme avoids: a bilinear semi-Lagrangian step applied
  // to the variance itself, from the same start.
  std::vector<double> b(kVortexGrid.size(), cfg.prior_variance), b_next(b.size());
  for (std::size_t n = 0; n < b.size(); ++n)
    if ((kVortexGrid.CellCenter(n) - center).head<2>().norm() <= 6.0) b[n] = r;
  auto sample = [&](const std::vector<double>& f, double x, double y, int k) {
    // Bilinear in the horizontal between cell centres, clamped at the walls.
    const double s = std::clamp(x - 0.5, 0.0, 39.0), t = std::clamp(y - 0.5, 0.0, 39.0);
    const int i = std::min(static_cast<int>(s), 38), j = std::min(static_cast<int>(t), 38);
    const double fs = s - i, ft = t - j;
    auto at = [&](int a, int c) { return f[kVortexGrid.Linear(CellIndex{a, c, k})]; };
    return (1 - fs) * (1 - ft) * at(i, j) + fs * (1 - ft) * at(i + 1, j) + (1 - fs) * ft * at(i, j + 1) +
           fs * ft * at(i + 1, j + 1);
  };
  for (int step = 0; step < 60; ++step) {
    for (std::size_t n = 0; n < b.size(); ++n) {
      const Vector3 p = kVortexGrid.CellCenter(n);
      const Vector3 mid = p - 0.5 * flow.Velocity(p, 0);
      const Vector3 from = p - flow.Velocity(mid, 0);
      b_next[n] = sample(b, from[0], from[1], kVortexGrid.Unlinear(n).k);
    }
    b.swap(b_next);
  }
  double smeared = 0.0;
  for (double v : b) smeared += std::min(1.0 / v, 1.0 / r);
  const double kept_bilinear = (smeared - baseline) / before;
  std::printf("the same disc carried by bilinear interpolation of B keeps %.1f%%\n", 100 * kept_bilinear);
  EXPECT_LT(kept_bilinear, 0.5);
  // The knowledge moved: the disc's centre is no longer the best-known spot.
  const std::size_t c0 = kVortexGrid.Linear(*kVortexGrid.CellOf(center));
  EXPECT_GT(map.Variance(c0), 2 * r);
}

TEST(KnowledgeTransport, CarriedMapStaysConsistentWithTheCarriedTruth) {
  // A smooth true field measured on a patch, carried 60 s with no process
  // noise: the normalised squared error (estimate - truth)^2 / variance over
  // the known cells, against the truth carried by RK4 back-tracing, must not
  // rise above 1 (overconfident) nor fall far below it (knowledge thrown away).
  const LidDrivenCavity flow = VortexFlow();
  auto truth0 = [](const Vector3& p) {
    return 10.0 + 1.5 * std::exp(-((p[0] - 26) * (p[0] - 26) + (p[1] - 16) * (p[1] - 16)) / (2 * 7.0 * 7.0));
  };
  const double r = 0.01;
  FieldMapConfig cfg;
  cfg.prior_mean = 10.0;
  cfg.prior_variance = 4.0;
  FieldMap map(kVortexGrid, cfg);
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, std::sqrt(r));
  for (std::size_t n = 0; n < kVortexGrid.size(); ++n) {
    const Vector3 p = kVortexGrid.CellCenter(n);
    if ((p - Vector3(26, 16, p[2])).norm() > 9.0) continue;
    PointMeasurement m;
    m.p_W = p;
    m.p_cov = Matrix3::Identity() * 1e-6;
    m.value = truth0(p) + noise(rng);
    m.noise_variance = r;
    ASSERT_TRUE(map.Update(m).ok());
  }
  // Mean NEES over the well-known cells (variance within 5 R) after t s.
  auto nees = [&](double t, int& known) {
    double sum = 0.0;
    known = 0;
    for (std::size_t n = 0; n < kVortexGrid.size(); ++n) {
      if (map.Variance(n) > 5.0 * r) continue;
      const double truth = truth0(BackTrace(flow, kVortexGrid.CellCenter(n), t));
      const double e = map.Estimate(n) - truth;
      sum += e * e / map.Variance(n);
      ++known;
    }
    return sum / known;
  };
  int known0 = 0, known60 = 0;
  const double nees0 = nees(0.0, known0);
  const FaceVelocities faces = flow.OnFaces(kVortexGrid, 0.0);
  for (int s = 0; s < 60; ++s) map.Predict(faces, 1.0);
  const double nees60 = nees(60.0, known60);
  std::printf("mean NEES: %.2f over %d cells when measured, %.2f over %d cells after 60 s\n", nees0, known0, nees60,
              known60);
  // Control: right after measuring, the errors are the sensor noise.
  EXPECT_GT(nees0, 0.8);
  EXPECT_LT(nees0, 1.25);
  // Carried: never overconfident. Measured 0.36: the transport averages
  // neighbouring cells' independent sensor noise while each cell keeps its
  // own information, so the map claims less than it knows, by about 2.7.
  EXPECT_GT(known60, 400);
  EXPECT_LT(nees60, 1.5);
  EXPECT_GT(nees60, 0.2);
}

}  // namespace
}  // namespace auvmap
