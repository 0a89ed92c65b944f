#include "field_demo.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_stepper.hpp"
#include "auvmap/common/navigation.hpp"
#include "auvmap/common/random.hpp"

namespace auvmap::tools {
namespace {

// The true field at p and time t: the initial field at the point the water
// came from (RK4 back-trace through the known, steady flow).
double TruthAt(const Scenario& s, const FlowField& flow, Vector3 p, double t) {
  const double h = 0.5;
  int steps = static_cast<int>(std::ceil(t / h));
  const double dt = steps > 0 ? -t / steps : 0.0;
  for (int k = 0; k < steps; ++k) {
    const double tk = t + k * dt;
    const Vector3 k1 = flow.Velocity(p, tk), k2 = flow.Velocity(p + 0.5 * dt * k1, tk + 0.5 * dt);
    const Vector3 k3 = flow.Velocity(p + 0.5 * dt * k2, tk + 0.5 * dt), k4 = flow.Velocity(p + dt * k3, tk + dt);
    p += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return s.field.Evaluate(p, s.grid.origin_m);
}

}  // namespace

int RunFieldDemo(const Scenario& s, const FieldDemoOptions& options, std::ostream& out) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Grid3 grid = s.grid.ToGrid();
  const auto flow = MakeFlow(s);
  FieldMap map(grid, s.map);
  const double duration = options.duration_s > 0 ? options.duration_s : s.duration_s;
  const double dt = s.time_step_s;
  const FlowStepper stepper(*flow, grid, dt, map.config());
  const double r_ref = s.sensor.noise_variance;
  const double best = static_cast<double>(grid.size()) / r_ref;
  Rng rng(StreamSeed(s.seed, 0, 0));

  // Survey tracks: one per vehicle, straight north-south lines spread evenly
  // across the grid's width, run back and forth at 1 m/s, each at its
  // vehicle's start depth. Dead-reckoning error grows with distance.
  const Vector3 lo = grid.origin(), hi = grid.max_corner();
  const std::size_t nv = s.vehicles.size();
  struct Track {
    double east, depth, north, dir, travelled;
  };
  std::vector<Track> tracks;
  for (std::size_t v = 0; v < nv; ++v) {
    const double east = lo[1] + (hi[1] - lo[1]) * (static_cast<double>(v) + 0.5) / static_cast<double>(nv);
    tracks.push_back(Track{east, s.vehicles[v].start_m[2], lo[0] + 0.5, 1.0, 0.0});
  }
  std::vector<NavigationModel> navs;
  for (std::size_t v = 0; v < nv; ++v)
    navs.emplace_back(s.vehicles[v].navigation, Vector3(tracks[v].north, tracks[v].east, tracks[v].depth), 0.0,
                      StreamSeed(s.seed, 1, v));
  out << "field demo: " << s.name << ", " << grid.nx() << " x " << grid.ny() << " x " << grid.nz() << " cells, "
      << flow->Describe() << "\n";
  out << "  " << nv << " straight survey tracks at 1 m/s, sensor noise variance " << r_ref << ", "
      << duration << " s simulated\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "%8s %12s %10s %12s %10s %12s\n", "t [s]", "information", "share", "mean var",
                "RMSE", "measurements");
  out << line;
  std::size_t applied = 0, rejected = 0;
  // One pass over the carried truth per report: the map's RMSE and, for
  // comparison, that of the prior alone.
  struct Errors {
    double map = 0.0, prior = 0.0;
  };
  auto report = [&](double t) {
    double se = 0.0, prior_se = 0.0;
    for (std::size_t n = 0; n < grid.size(); ++n) {
      const double truth = TruthAt(s, *flow, grid.CellCenter(n), t);
      se += (map.Estimate(n) - truth) * (map.Estimate(n) - truth);
      prior_se += (s.map.prior_mean - truth) * (s.map.prior_mean - truth);
    }
    const double cells = static_cast<double>(grid.size());
    const Errors e{std::sqrt(se / cells), std::sqrt(prior_se / cells)};
    const double info = map.RegionInformation(r_ref);
    std::snprintf(line, sizeof line, "%8.0f %12.1f %9.1f%% %12.4f %10.4f %12zu\n", t, info, 100.0 * info / best,
                  map.MeanVariance(), e.map, applied);
    out << line << std::flush;
    return e;
  };
  Errors last = report(0.0);
  const int steps = static_cast<int>(std::round(duration / dt));
  for (int k = 1; k <= steps; ++k) {
    const double t = k * dt;
    stepper.Advance(map, t - dt);
    std::vector<PointMeasurement> batch;
    for (std::size_t v = 0; v < nv; ++v) {
      Track& tr = tracks[v];
      if (t < s.vehicles[v].start_delay_s) continue;
      tr.north += tr.dir * dt;
      tr.travelled += dt;
      if (tr.north > hi[0] - 0.5 || tr.north < lo[0] + 0.5) {
        tr.dir = -tr.dir;
        tr.north = std::clamp(tr.north, lo[0] + 0.5, hi[0] - 0.5);
      }
      const Vector3 truth_p(tr.north, tr.east, tr.depth);
      navs[v].Advance(truth_p, t);
      const NavFix fix = navs[v].Estimate();
      PointMeasurement m;
      m.origin = static_cast<std::uint16_t>(s.vehicles[v].id);
      m.seq = static_cast<std::uint64_t>(k);
      m.t_s = t;
      m.p_W = fix.p_W;
      m.p_cov = fix.p_cov;
      const double rv = s.vehicles[v].sensor.noise_variance;
      m.value = TruthAt(s, *flow, truth_p, t) + std::sqrt(rv) * rng.Normal();
      m.noise_variance = rv;
      batch.push_back(m);
    }
    for (const UpdateResult& r : map.UpdateBatch(batch)) (r.ok() ? applied : rejected) += 1;
    if (std::fmod(t + 1e-9, options.report_every_s) < dt - 1e-9 || k == steps) last = report(t);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::snprintf(line, sizeof line,
                "\nfinal RMSE %.4f %s against the carried truth (prior alone: %.4f); %zu measurements applied, %zu "
                "rejected; %.1f s wall time\n",
                last.map, s.field.units.c_str(), last.prior, applied, rejected,
                wall);
  out << line;
  return 0;
}

}  // namespace auvmap::tools
