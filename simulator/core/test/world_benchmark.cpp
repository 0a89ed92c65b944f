// Simulator speed: simulated seconds per wall second for the vortex
// scenario with its truth evolving (numbers in the README). One iteration is
// one control step of 1 s: 50 physics steps of every vehicle (RK4), the
// truth's own step on the refined grid, sensors and navigation.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/simulator/world.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::simulator {
namespace {

// range(0): vehicles; range(1): 1 = the truth evolves, 0 = it is frozen
// (shows the vehicles' share).
void BM_WorldStep(benchmark::State& state) {
  Scenario s = LoadScenario(SourceDir() + "/scenarios/vortex.yaml");
  const auto n = static_cast<std::size_t>(state.range(0));
  if (state.range(1) == 0) s.field.time_step_s = 1e9;
  s.duration_s = 1e9;
  const VehicleConfig proto = s.vehicles[0];
  s.vehicles.clear();
  for (std::size_t i = 0; i < n; ++i) {
    VehicleConfig v = proto;
    v.id = static_cast<int>(i) + 1;
    const double a = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n);
    v.start_m = Vector3(20.0 + 12.0 * std::cos(a), 20.0 + 12.0 * std::sin(a), 3.0);
    v.heading_deg = 90.0 + a * 180.0 / M_PI;  // circling the centre
    v.start_delay_s = 0.0;
    s.vehicles.push_back(v);
  }
  const auto flow = MakeFlow(s);
  const VehicleParams remus = ReferenceVehicle();
  World world(s, std::vector<VehicleParams>(n, remus), *flow);
  const std::vector<ActuatorState> cmds(n, ActuatorState{0.15, 0.0, 1200});
  std::size_t samples = 0;
  for (auto _ : state) {
    const StepReport r = world.Step(cmds);
    samples += r.samples.size();
    benchmark::DoNotOptimize(samples);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(world.dt(), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["truth_cells"] = static_cast<double>(world.ocean().grid().size());
}
BENCHMARK(BM_WorldStep)->Args({5, 1})->Args({32, 1})->Args({5, 0})->Args({32, 0})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace auvmap::simulator

BENCHMARK_MAIN();
