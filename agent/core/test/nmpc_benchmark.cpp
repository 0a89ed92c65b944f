// NMPC solve time on the paper's timing grid (numbers in the README).
//
// The scene: scenarios/paper65.yaml (65 x 43 x 16 cells, the open channel),
// Hp = 15, a mid-mission map (eight vehicles' worth of survey tracks
// measured), the planning vehicle at a seeded place and heading, and four
// peers' plans around it. `--report` (what `./auvmap bench planner` runs)
// makes N solves with the agent's time budget and the same solves to
// convergence, and prints the median and 99th percentile of the solve
// time, the iterations, and the variance each plan's path would remove
// against the converged plan's. Without it, Google Benchmark times one
// solve.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <numeric>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "auvmap/common/config_files.hpp"
#include "auvmap/agent/nmpc.hpp"
#include "auvmap/common/percentile.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::agent {
namespace {

struct Scene {
  Scenario s = LoadScenario(SourceDir() + "/scenarios/paper65.yaml");
  std::unique_ptr<FlowField> flow = MakeFlow(s);
  VehicleModel model{ReferenceVehicle()};
  FieldMap map{s.grid.ToGrid(), s.map};
  std::mt19937 rng{65};

  Scene() {
    // Mid-mission: eight survey tracks at several depths, measured.
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int track = 0; track < 8; ++track) {
      Vector3 p(10 + 300 * u(rng), 10 + 195 * u(rng), 4 + 28 * u(rng));
      const double heading = 6.28 * u(rng);
      for (int k = 0; k < 300; ++k) {
        p += Vector3(std::cos(heading + 0.01 * k), std::sin(heading + 0.01 * k), 0.0);
        PointMeasurement m;
        m.origin = static_cast<std::uint16_t>(track + 1);
        m.seq = static_cast<std::uint64_t>(k + 1);
        m.p_W = p;
        m.p_cov = Matrix3::Identity() * 1.0;
        m.value = 12.0;
        m.noise_variance = 0.01;
        map.Update(m);
      }
    }
  }

  NmpcInput Input() {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    NmpcInput in;
    in.p_W = Vector3(40 + 245 * u(rng), 30 + 155 * u(rng), 6 + 20 * u(rng));
    in.psi = 6.28 * u(rng);
    in.last_command = {0.0, 0.0, 600.0};
    in.position_sigma_m = 1.0;
    for (int j = 0; j < 4; ++j) {
      PeerPath peer;
      peer.id = static_cast<std::uint16_t>(j + 2);
      peer.t0_s = 1.0;
      const double a = 1.57 * j;
      Vector3 q = in.p_W + Vector3(12 * std::cos(a), 12 * std::sin(a), 0.0);
      for (int k = 0; k < 15; ++k) {
        q += Vector3(std::cos(a + 1.0), std::sin(a + 1.0), 0.0);
        peer.points.push_back(q);
      }
      in.peers.push_back(peer);
    }
    return in;
  }
};

NmpcConfig Budgeted(const Scenario& s) {
  NmpcConfig c = NmpcConfig::From(s.planner);
  c.time_budget_s = 0.05;  // the agent's default
  return c;
}

void BM_NmpcSolve(benchmark::State& state) {
  Scene scene;
  NmpcPlanner planner(scene.s, scene.model, *scene.flow, Budgeted(scene.s));
  const NmpcInput in = scene.Input();
  int iterations = 0;
  for (auto _ : state) iterations = planner.Plan(in, scene.map).iterations;
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_NmpcSolve)->Unit(benchmark::kMillisecond);

int Report(int solves) {
  Scene scene;
  NmpcPlanner fast(scene.s, scene.model, *scene.flow, Budgeted(scene.s));
  NmpcConfig full_c = Budgeted(scene.s);
  full_c.time_budget_s = 30.0;
  full_c.max_iterations = 500;
  NmpcPlanner full(scene.s, scene.model, *scene.flow, full_c);
  std::vector<double> ms, iters, ratio, info_ratio;
  int fallbacks = 0;
  for (int n = 0; n < solves; ++n) {
    const NmpcInput in = scene.Input();
    const NmpcResult a = fast.Plan(in, scene.map);
    const NmpcResult b = full.Plan(in, scene.map);
    ms.push_back(a.solve_ms);
    iters.push_back(a.iterations);
    fallbacks += a.fallback ? 1 : 0;
    const double ga = NmpcPlanner::PathVarianceReduction(scene.map, a.path, 0.01, 5.0);
    const double gb = NmpcPlanner::PathVarianceReduction(scene.map, b.path, 0.01, 5.0);
    ratio.push_back(gb > 0 ? ga / gb : 1.0);
    const double ia = NmpcPlanner::PathInformationGain(scene.map, a.path, 0.01, 5.0);
    const double ib = NmpcPlanner::PathInformationGain(scene.map, b.path, 0.01, 5.0);
    info_ratio.push_back(ib > 0 ? ia / ib : 1.0);
  }
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); };
  std::printf("nmpc on paper65 (65 x 43 x 16 cells), Hp = 15, four peers, %d solves, budget 50 ms:\n", solves);
  std::printf("  solve time  median %.1f ms, p99 %.1f ms, max %.1f ms\n", Percentile(ms, 0.5), Percentile(ms, 0.99),
              *std::max_element(ms.begin(), ms.end()));
  std::printf("  iterations  median %.0f, max %.0f; fallbacks %d\n", Percentile(iters, 0.5),
              *std::max_element(iters.begin(), iters.end()), fallbacks);
  std::printf("  gain        variance removed by the budgeted plan / by the converged plan: mean %.3f, min %.3f\n",
              mean(ratio), *std::min_element(ratio.begin(), ratio.end()));
  std::printf("  gain        information added by the budgeted plan / by the converged plan: mean %.3f, min %.3f\n",
              mean(info_ratio), *std::min_element(info_ratio.begin(), info_ratio.end()));
  return 0;
}

}  // namespace
}  // namespace auvmap::agent

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--report") == 0) {
      const int solves = i + 1 < argc ? std::max(1, std::atoi(argv[i + 1])) : 100;
      return auvmap::agent::Report(solves);
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
