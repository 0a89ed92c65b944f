// Prediction and update costs of the field map (figures in docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "auvmap/common/channel_flow.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/host.hpp"

namespace auvmap {
namespace {

// One step of 1 s on 1 m cells. range(3) picks the flow: 0 = horizontal
// solid-body rotation, 0.2 m/s at the rim (Courant 0.4 in the corners; the
// vertical sweep is skipped as nothing moves vertically); 1 = a uniform 3D
// current (0.15, 0.1, 0.05) m/s through an open box (all three sweeps, inflow
// faces); 2 = the open channel's mean flow north with its turbulence, which
// differs at every depth (Courant numbers on every face streamed with the
// map). All take one sub-step. 100 x 100 x 4 is the rotation case on a
// grid whose map fits in the caches: the cost of the arithmetic alone;
// 100 x 25 x 16 the same for the 3D current and the channel. range(4): 0
// the portable kernels, 1 the AVX-512 ones; range(5): rows per slab of the
// vertical transport, 0 as sized from the L2 cache; 100 makes the
// 1,000,000-cell grid one slab.
void BM_Predict(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = static_cast<int>(state.range(1)),
            nz = static_cast<int>(state.range(2));
  const Grid3 g({nx, ny, nz}, Vector3(1, 1, 1), Vector3::Zero());
  const SolidBodyRotation rotation(nx / 2.0, ny / 2.0, 0.2 / (nx / 2.0));
  const UniformFlow current(Vector3(0.15, 0.1, 0.05));
  ChannelFlowConfig channel_config;
  channel_config.mean_speed_m_s = 0.2;
  channel_config.box_size_m = Vector3(nx, ny, nz);
  const ChannelFlow channel(channel_config);
  const FlowField* flows[] = {&rotation, &current, &channel};
  const FlowField& flow = *flows[state.range(3)];
  const FaceVelocities faces = flow.OnFaces(g, 0.0);
  FieldMapConfig cfg;
  cfg.process_noise = 1e-4;
  cfg.transport = HostTransportTuning();
  cfg.transport.kernels = state.range(4) ? TransportKernels::kWide : TransportKernels::kPortable;
  cfg.transport.slab_rows = static_cast<int>(state.range(5));
  FieldMap map(g, cfg);
  if (map.kernels() != cfg.transport.kernels) {
    state.SkipWithError("this CPU has no AVX-512");
    return;
  }
  for (std::size_t n = 0; n < g.size(); n += 7) map.SetCell(n, 1.0, 0.01);
  const FlowStep step(faces, 1.0, cfg);  // a steady flow: prepared once
  int substeps = 0;
  for (auto _ : state) {
    substeps = map.Predict(step).substeps;
    benchmark::ClobberMemory();
  }
  state.counters["cells"] = static_cast<double>(g.size());
  state.counters["substeps"] = substeps;
  state.counters["ns_per_cell"] =
      benchmark::Counter(static_cast<double>(g.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
// The fastest repetition next to the median: this machine's neighbours
// slow single runs by up to 40%, the minimum shows what the code can do.
double Fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_Predict)
    ->ComputeStatistics("min", Fastest)
    ->Args({65, 43, 16, 0, 0, 0})
    ->Args({65, 43, 16, 0, 1, 0})
    ->Args({65, 43, 16, 1, 0, 0})
    ->Args({65, 43, 16, 1, 1, 0})
    ->Args({100, 100, 100, 0, 0, 0})
    ->Args({100, 100, 100, 0, 1, 0})
    ->Args({100, 100, 100, 1, 0, 0})
    ->Args({100, 100, 100, 1, 1, 0})
    ->Args({100, 100, 100, 2, 0, 0})
    ->Args({100, 100, 100, 2, 1, 0})
    ->Args({100, 100, 100, 1, 1, 100})
    ->Args({100, 100, 100, 2, 1, 100})
    ->Args({100, 100, 4, 0, 0, 0})
    ->Args({100, 100, 4, 0, 1, 0})
    ->Args({100, 25, 16, 1, 0, 0})
    ->Args({100, 25, 16, 1, 1, 0})
    ->Args({100, 25, 16, 2, 0, 0})
    ->Args({100, 25, 16, 2, 1, 0})
    ->Unit(benchmark::kMillisecond);

// The same step (the rotation, the default kernels) with a stated flow
// uncertainty of 0.02 m/s persisting 500 s, on knowledge 300 s old: the
// age carried with the water and the variance grown over a span of 4
// cells either side. Each repetition starts from the same state.
void BM_PredictFlowUncertainty(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = static_cast<int>(state.range(1)),
            nz = static_cast<int>(state.range(2));
  const Grid3 g({nx, ny, nz}, Vector3(1, 1, 1), Vector3::Zero());
  const SolidBodyRotation rotation(nx / 2.0, ny / 2.0, 0.2 / (nx / 2.0));
  FieldMapConfig cfg;
  cfg.process_noise = 1e-4;
  cfg.transport = HostTransportTuning();
  cfg.flow_uncertainty_m_s = 0.02;
  cfg.flow_error_time_s = 500.0;
  FieldMap map(g, cfg);
  for (std::size_t n = 0; n < g.size(); n += 7) map.SetCell(n, 1.0 + 1e-3 * static_cast<double>(n % 13), 0.01);
  const FlowStep step(rotation.OnFaces(g, 0.0), 1.0, cfg);
  for (int s = 0; s < 300; ++s) map.Predict(step);
  const FieldMap::State aged = map.SaveState();
  for (auto _ : state) {
    state.PauseTiming();
    map.RestoreState(aged);
    state.ResumeTiming();
    map.Predict(step);
    benchmark::ClobberMemory();
  }
  state.counters["cells"] = static_cast<double>(g.size());
}
BENCHMARK(BM_PredictFlowUncertainty)
    ->ComputeStatistics("min", Fastest)
    ->Args({65, 43, 16})
    ->Args({100, 100, 100})
    ->Unit(benchmark::kMillisecond);

// Preparing a step (reads every face): paid once for a steady flow.
void BM_PrepareFlowStep(benchmark::State& state) {
  const Grid3 g({100, 100, 100}, Vector3(1, 1, 1), Vector3::Zero());
  const SolidBodyRotation flow(50.0, 50.0, 0.2 / 50.0);
  const FaceVelocities faces = flow.OnFaces(g, 0.0);
  const FieldMapConfig cfg;
  for (auto _ : state) benchmark::DoNotOptimize(FlowStep(faces, 1.0, cfg).substeps());
}
BENCHMARK(BM_PrepareFlowStep)->Unit(benchmark::kMillisecond);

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
