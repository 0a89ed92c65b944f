// The cost of a partition's catch-up in the map history (figures in
// docs/benchmarks.md): a history at step `range(1)` holding two vehicles'
// measurements on time takes the third vehicle's whole stretch of them at
// once (deferred, then settled: one replay from the earliest step), as
// after a partition that long. range(0): 0 the vortex grid (40 x 40 x 2 of
// 1 m), 1 the paper's 65 x 43 x 16 grid.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/map_history.hpp"

namespace auvmap {
namespace {

// One vehicle's samples along a lawnmower of lanes across the grid.
std::vector<PointMeasurement> Track(const Grid3& g, std::uint16_t origin, std::uint64_t steps) {
  std::vector<PointMeasurement> out;
  const Vector3 size = g.spacing().cwiseProduct(Vector3(g.nx(), g.ny(), g.nz()));
  for (std::uint64_t k = 1; k <= steps; ++k) {
    const double t = static_cast<double>(k);
    const double along = std::fmod(t, size.x() - 2.0) + 1.0;
    const double lane = std::fmod(3.0 * origin + 4.0 * std::floor(t / (size.x() - 2.0)), size.y() - 2.0) + 1.0;
    PointMeasurement m;
    m.origin = origin;
    m.seq = k;
    m.t_s = t - 0.5;
    m.p_W = g.origin() + Vector3(along, lane, 0.5 * size.z());
    m.p_cov = Matrix3::Identity() * 0.25;
    m.value = 10.0 + 0.3 * std::sin(0.1 * along) * std::cos(0.07 * lane);
    m.noise_variance = 0.01;
    out.push_back(m);
  }
  return out;
}

void BM_CatchUpAfterPartition(benchmark::State& state) {
  const Grid3 g = state.range(0) == 0 ? Grid3({40, 40, 2}, Vector3(1, 1, 1), Vector3::Zero())
                                      : Grid3({65, 43, 16}, Vector3(5, 5, 2), Vector3::Zero());
  const auto steps = static_cast<std::uint64_t>(state.range(1));
  const Vector3 centre = g.spacing().cwiseProduct(Vector3(g.nx(), g.ny(), g.nz())) / 2.0;
  const SolidBodyRotation flow(centre.x(), centre.y(), 0.2 / centre.x());
  FieldMapConfig cfg;
  cfg.prior_mean = 10.0;
  cfg.prior_variance = 0.25;
  cfg.process_noise = 1e-5;
  const std::vector<PointMeasurement> late = Track(g, 1, steps);
  std::uint64_t replayed = 0;
  std::size_t checkpoints = 0, bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    MapHistory h(g, cfg, flow, 1.0);
    const std::vector<PointMeasurement> a = Track(g, 2, steps), b = Track(g, 3, steps);
    for (std::uint64_t k = 0; k <= steps; ++k) {
      if (k > 0) h.Advance();
      if (k > 0) {
        h.Add(a[k - 1]);
        h.Add(b[k - 1]);
      }
    }
    const std::uint64_t before = h.replays();
    state.ResumeTiming();
    h.Defer();
    for (const PointMeasurement& m : late) h.Add(m);
    h.Settle();
    benchmark::DoNotOptimize(h.map().Checksum());
    state.PauseTiming();
    replayed = h.replays() - before;
    checkpoints = h.checkpoints();
    bytes = h.checkpoint_bytes();
    state.ResumeTiming();
  }
  state.counters["cells"] = static_cast<double>(g.size());
  state.counters["late"] = static_cast<double>(late.size());
  state.counters["replays"] = static_cast<double>(replayed);
  state.counters["checkpoints"] = static_cast<double>(checkpoints);
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_CatchUpAfterPartition)
    ->ArgsProduct({{0, 1}, {600, 3600}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
}  // namespace auvmap

BENCHMARK_MAIN();
