// Prediction and update costs of the field map (numbers in the README).
#include <benchmark/benchmark.h>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"

namespace auvmap {
namespace {

void BM_Predict(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = static_cast<int>(state.range(1)),
            nz = static_cast<int>(state.range(2));
  const Grid3 g({nx, ny, nz}, Vector3(1, 1, 1), Vector3::Zero());
  const SolidBodyRotation flow(nx / 2.0, ny / 2.0, 0.3 / (nx / 2.0));  // ~0.3 m/s at the rim
  const FaceVelocities faces = flow.OnFaces(g, 0.0);
  FieldMapConfig cfg;
  cfg.process_noise = 1e-4;
  FieldMap map(g, cfg);
  for (std::size_t n = 0; n < g.size(); n += 7) map.SetCell(n, 1.0, 0.01);
  int substeps = 0;
  for (auto _ : state) {
    substeps = map.Predict(faces, 1.0).substeps;
    benchmark::ClobberMemory();
  }
  state.counters["cells"] = static_cast<double>(g.size());
  state.counters["substeps"] = substeps;
  state.counters["ns_per_cell"] =
      benchmark::Counter(static_cast<double>(g.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Predict)->Args({65, 43, 16})->Args({100, 100, 100})->Unit(benchmark::kMillisecond);

void BM_Update(benchmark::State& state) {
  const Grid3 g({65, 43, 16}, Vector3(1, 1, 1), Vector3::Zero());
  FieldMap map(g, FieldMapConfig{});
  PointMeasurement m;
  m.p_W = Vector3(30.3, 20.6, 8.2);
  // A DVL/INS-class position error after a few hundred metres: 0.8 m
  // horizontal, correlated along track, 0.1 m in depth.
  m.p_cov << 0.64, 0.2, 0.0, 0.2, 0.5, 0.0, 0.0, 0.0, 0.01;
  m.noise_variance = 0.01;
  std::size_t touched = 0;
  for (auto _ : state) {
    m.value = 10.0 + 0.001 * static_cast<double>(m.seq++ % 100);
    touched = map.Update(m).cells_touched;
  }
  state.counters["cells_touched"] = static_cast<double>(touched);
}
BENCHMARK(BM_Update)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace auvmap

BENCHMARK_MAIN();
