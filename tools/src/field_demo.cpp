#include "field_demo.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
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

namespace {

// Survey tracks: one per vehicle, straight north-south lines spread evenly
// across the grid's width, run back and forth at 1 m/s, each at its
// vehicle's start depth. Dead-reckoning error grows with distance.
struct Track {
  double east, depth, north, dir, travelled;
};

// The map's RMSE against the carried truth and, for comparison, that of the
// prior alone.
struct Errors {
  double map = 0.0, prior = 0.0;
};

class SurveyDemo {
 public:
  SurveyDemo(const Scenario& s, const FieldDemoOptions& options, std::ostream& out)
      : s_(s), out_(out), grid_(s.grid.ToGrid()), flow_(MakeFlow(s)), map_(grid_, s.map),
        duration_(options.duration_s > 0 ? options.duration_s : s.duration_s), dt_(s.time_step_s),
        stepper_(*flow_, grid_, dt_, map_.config()), r_ref_(s.sensor.noise_variance),
        best_(static_cast<double>(grid_.size()) / r_ref_), rng_(StreamSeed(s.seed, 0, 0)),
        report_every_s_(options.report_every_s) {
    const Vector3 lo = grid_.origin(), hi = grid_.max_corner();
    const std::size_t nv = s.vehicles.size();
    for (std::size_t v = 0; v < nv; ++v) {
      const double east = lo[1] + (hi[1] - lo[1]) * (static_cast<double>(v) + 0.5) / static_cast<double>(nv);
      tracks_.push_back(Track{east, s.vehicles[v].start_m[2], lo[0] + 0.5, 1.0, 0.0});
    }
    for (std::size_t v = 0; v < nv; ++v)
      navs_.emplace_back(s.vehicles[v].navigation, Vector3(tracks_[v].north, tracks_[v].east, tracks_[v].depth), 0.0,
                         StreamSeed(s.seed, 1, v));
  }

  int Run() {
    const auto wall0 = std::chrono::steady_clock::now();
    Header();
    Errors last = Report(0.0);
    const int steps = static_cast<int>(std::round(duration_ / dt_));
    for (int k = 1; k <= steps; ++k) {
      const double t = k * dt_;
      stepper_.Advance(map_, t - dt_);
      for (const UpdateResult& r : map_.UpdateBatch(Measure(k, t))) (r.ok() ? applied_ : rejected_) += 1;
      if (std::fmod(t + 1e-9, report_every_s_) < dt_ - 1e-9 || k == steps) last = Report(t);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    char line[256];
    std::snprintf(line, sizeof line,
                  "\nfinal RMSE %.4f %s against the carried truth (prior alone: %.4f); %zu measurements applied, %zu "
                  "rejected; %.1f s wall time\n",
                  last.map, s_.field.units.c_str(), last.prior, applied_, rejected_, wall);
    out_ << line;
    return 0;
  }

 private:
  void Header() {
    out_ << "field demo: " << s_.name << ", " << grid_.nx() << " x " << grid_.ny() << " x " << grid_.nz() << " cells, "
         << flow_->Describe() << "\n";
    out_ << "  " << tracks_.size() << " straight survey tracks at 1 m/s, sensor noise variance " << r_ref_ << ", "
         << duration_ << " s simulated\n\n";
    char line[256];
    std::snprintf(line, sizeof line, "%8s %12s %10s %12s %10s %12s\n", "t [s]", "information", "share", "mean var",
                  "RMSE", "measurements");
    out_ << line;
  }

  /// One row of the table: one pass over the carried truth.
  Errors Report(double t) {
    double se = 0.0, prior_se = 0.0;
    for (std::size_t n = 0; n < grid_.size(); ++n) {
      const double truth = TruthAt(s_, *flow_, grid_.CellCenter(n), t);
      se += (map_.Estimate(n) - truth) * (map_.Estimate(n) - truth);
      prior_se += (s_.map.prior_mean - truth) * (s_.map.prior_mean - truth);
    }
    const double cells = static_cast<double>(grid_.size());
    const Errors e{std::sqrt(se / cells), std::sqrt(prior_se / cells)};
    const double info = map_.RegionInformation(r_ref_);
    char line[256];
    std::snprintf(line, sizeof line, "%8.0f %12.1f %9.1f%% %12.4f %10.4f %12zu\n", t, info, 100.0 * info / best_,
                  map_.MeanVariance(), e.map, applied_);
    out_ << line << std::flush;
    return e;
  }

  /// Step k's measurements: each launched vehicle one step along its track.
  std::vector<PointMeasurement> Measure(int k, double t) {
    const Vector3 lo = grid_.origin(), hi = grid_.max_corner();
    std::vector<PointMeasurement> batch;
    for (std::size_t v = 0; v < tracks_.size(); ++v) {
      Track& tr = tracks_[v];
      if (t < s_.vehicles[v].start_delay_s) continue;
      tr.north += tr.dir * dt_;
      tr.travelled += dt_;
      if (tr.north > hi[0] - 0.5 || tr.north < lo[0] + 0.5) {
        tr.dir = -tr.dir;
        tr.north = std::clamp(tr.north, lo[0] + 0.5, hi[0] - 0.5);
      }
      const Vector3 truth_p(tr.north, tr.east, tr.depth);
      navs_[v].Advance(truth_p, t);
      const NavFix fix = navs_[v].Estimate();
      PointMeasurement m;
      m.origin = static_cast<std::uint16_t>(s_.vehicles[v].id);
      m.seq = static_cast<std::uint64_t>(k);
      m.t_s = t;
      m.p_W = fix.p_W;
      m.p_cov = fix.p_cov;
      const double rv = s_.vehicles[v].sensor.noise_variance;
      m.value = TruthAt(s_, *flow_, truth_p, t) + std::sqrt(rv) * rng_.Normal();
      m.noise_variance = rv;
      batch.push_back(m);
    }
    return batch;
  }

  const Scenario& s_;
  std::ostream& out_;
  Grid3 grid_;
  std::unique_ptr<FlowField> flow_;
  FieldMap map_;
  double duration_, dt_;
  FlowStepper stepper_;
  double r_ref_, best_;
  Rng rng_;
  double report_every_s_;
  std::vector<Track> tracks_;
  std::vector<NavigationModel> navs_;
  std::size_t applied_ = 0, rejected_ = 0;
};

}  // namespace

int RunFieldDemo(const Scenario& s, const FieldDemoOptions& options, std::ostream& out) {
  return SurveyDemo(s, options, out).Run();
}

}  // namespace auvmap::tools
