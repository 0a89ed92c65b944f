// The vortex mission in one process, to compare planner settings: the
// simulator's world, one AgentStep (the agent process's core) per vehicle
// with its planner, and ideal
// gossip (every measurement reaches every agent at once). Prints, per
// setting, when the fleet's map has removed 50%, 80% and 90% of the prior
// variance (mean over cells), the final stage (80% to 90%), and at the end
// that share, the region information (eq. 12, capped at the sensor
// accuracy) as a share of the best attainable and when it first reached
// 80% and 90% of it (the paper's measure), the map's RMSE and
// consistency against the truth, and how often the NMPC's flat-gain
// attraction was on (over all solves, and over the final stage's).
//
//   mission_benchmark [--scenario FILE] [--duration S] [--only LABEL]
//                     [--alpha-attract W] [--flat-gain G] [--flat-horizon N] [--flat-for N] [--seed N]
//                     [--process-noise Q] [--gain information|variance] [--variance-csv FILE]
//                     [--transport-error] [--setpoints] [--trace]
//                     [--flow-error F] [--flow-error-length L] [--flow-error-seed N]
//                     [--flow-uncertainty U|match] [--uncertainty-time T|match]
//                     [--solve-limit iterations|wall]
//
// --only runs one setting (its label as printed); --alpha-attract,
// --flat-gain, --flat-horizon and --flat-for set the variable horizon's
// attraction weight, its threshold, its horizon while the gain is flat and
// the solves in a row it must be flat for (the two
// NMPC settings are the fixed horizon, flat gain 0, and the variable one,
// --flat-gain, 0.1 by default, whatever the scenario's planner.flat_gain);
// --process-noise replaces the scenario's map.process_noise (degC^2/s; 0
// is the paper's setting: the known flow carries the map without model
// error, so knowledge is only gained); --gain replaces the scenario's
// planner.gain (what the NMPC counts a sample as worth); --variance-csv writes the last
// setting's final map (x,y,z,variance,estimate,truth per cell, metres NED)
// to FILE.
// --flow-error gives the agents a forecast that is not the truth: the true
// flow plus a random error whose RMS speed is F times the flow's
// (forecast.error, with --flow-error-length and --flow-error-seed);
// --flow-uncertainty and --uncertainty-time set the map's stated flow
// uncertainty (forecast.uncertainty_m_s, uncertainty_time_s; `match`: the
// error's own RMS speed, and its length scale over the flow's RMS speed); --solve-limit: what ends an NMPC solve besides
// its 30 iterations (iterations, the default: nothing, so the figures do
// not depend on the machine's load; wall: the agents' 50 ms budget);
// --transport-error runs no mission: it starts a map from the true field
// (every cell known, variance 1e-6), carries it with the flow for the
// duration without process noise and prints every 60 s the mean squared
// error against the simulator's truth, and that over the elapsed time: the
// error growth the scenario's map.process_noise stands for.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/config_files.hpp"
#include "auvmap/agent/agent_step.hpp"
#include "auvmap/agent/lawnmower.hpp"
#include "auvmap/agent/nmpc.hpp"
#include "auvmap/simulator/true_ocean.hpp"
#include "auvmap/simulator/world.hpp"
#include "auvmap/common/flow_error.hpp"
#include "auvmap/common/flow_stepper.hpp"
#include "auvmap/common/source_dir.hpp"
#include "auvmap/fieldserver/metrics.hpp"

namespace {

using namespace auvmap;
using namespace auvmap::agent;

struct Outcome {
  double t50 = -1, t80 = -1, t90 = -1, final_share = 0, final_info = 0;
  // When the region information first reached each share of the best
  // attainable in kInfoShares (the paper's measure); after 90% it nears
  // saturation, the paper's final stage.
  std::array<double, 4> t_info{-1, -1, -1, -1};
  double solve_ms = 0;
  // Share of the NMPC's solves with the flat-gain attraction on, over the
  // mission and over its final stage (80% to 90% of the variance removed).
  double attracted = 0, attracted_final = 0;
  double attracted_saturating = 0;  // the same after 90% of the best attainable information
  double rmse = 0;                     // against the world's truth at the end
  std::optional<double> consistency;  // none while no cell counts as measured
};

constexpr std::array<double, 4> kInfoShares{0.8, 0.9, 0.95, 0.98};
constexpr std::size_t kInfo90 = 1;  // kInfoShares[kInfo90] = 0.9

double g_alpha_attract = -1.0;
double g_flat_gain = NmpcConfig{}.flat_gain;  // --flat-gain: the variable horizon's threshold
int g_flat_horizon = -1;       // --flat-horizon: its horizon while flat (default: the planner's)
int g_flat_for = -1;           // --flat-for: solves in a row the gain must be flat (default: the scenario's)
std::string g_variance_csv;    // --variance-csv FILE
std::string g_gain;            // --gain information|variance (default: the scenario's)
SolveLimit g_solve_limit = SolveLimit::kIterations;  // --solve-limit
bool g_setpoints = false;      // --setpoints: the agents command heading, depth and speed (the frontseat autopilot)
bool g_trace = false;          // --trace: vehicle 1's track and setpoints every 5 s on stderr

// The vehicles' agents, each an AgentStep (the core auvmap-agent runs)
// with its own planner.
std::vector<std::unique_ptr<AgentStep>> MakeAgents(const Scenario& s, const VehicleModel& model, const FlowField& flow,
                                                   PlannerKind kind, double flat_gain) {
  NmpcConfig c = NmpcConfig::From(s.planner);
  c.flat_gain = flat_gain;
  if (g_alpha_attract >= 0.0) c.alpha_attract = g_alpha_attract;
  if (g_flat_horizon >= 0) c.flat_horizon_steps = g_flat_horizon;
  if (g_flat_for >= 0) c.flat_for_steps = g_flat_for;
  c.time_budget_s = 0.05;
  c.solve_limit = g_solve_limit;
  c.closed_loop = g_setpoints;
  std::vector<std::unique_ptr<AgentStep>> agents;
  for (const auto& v : s.vehicles) {
    std::unique_ptr<Planner> planner;
    if (kind == PlannerKind::kNmpc)
      planner = std::make_unique<NmpcPlanner>(s, model, flow, c);
    else
      planner = std::make_unique<Lawnmower>(s, static_cast<std::uint16_t>(v.id), model, GuidanceConfig{}, &flow);
    AgentStepConfig config;
    config.id = v.id;
    if (g_setpoints) {
      config.command_mode = CommandMode::kSetpoints;
      config.limits = model.params().autopilot;
    }
    agents.push_back(std::make_unique<AgentStep>(s, flow, config, std::move(planner)));
  }
  return agents;
}

// Vehicle i's navigation at step k, as the simulator publishes it: the
// estimate's position and covariance, the true attitude and velocities.
NavMessage NavOf(simulator::World& world, std::size_t i, int vehicle_id, std::uint64_t k) {
  const NavFix fix = world.Navigation(i);
  const VehicleState& st = world.truth(i);
  NavMessage n;
  n.vehicle_id = vehicle_id;
  n.step = k;
  n.t_s = world.t();
  n.p_W = fix.p_W;
  n.p_cov = fix.p_cov;
  n.euler_rad = st.eta.tail<3>();
  n.nu_B = st.nu;
  return n;
}

Outcome Run(const Scenario& s, const VehicleParams& remus, PlannerKind kind, double flat_gain) {
  const auto flow = MakeFlow(s);
  const auto forecast = MakeForecastFlow(s);  // the agents' (the truth's unless the scenario says otherwise)
  simulator::World world(s, std::vector<VehicleParams>(s.vehicles.size(), remus), *flow);
  const VehicleModel model(remus);
  const std::vector<std::unique_ptr<AgentStep>> agents = MakeAgents(s, model, *forecast, kind, flat_gain);
  const double r = s.sensor.noise_variance;
  const double best = static_cast<double>(s.grid.ToGrid().size()) / r;
  const auto steps = static_cast<int>(std::lround(s.duration_s / s.time_step_s));
  std::vector<PeerPlanMessage> plans;  // the plans of the step before
  Outcome out;
  double solve_sum = 0;
  int solves = 0, attracted = 0, final_solves = 0, final_attracted = 0, late_solves = 0, late_attracted = 0;
  for (int k = 0; k < steps; ++k) {
    // The clock and each launched vehicle's navigation of step k: every
    // agent plans and commands.
    std::vector<ActuatorState> cmds(s.vehicles.size());
    std::vector<PeerPlanMessage> next_plans;
    for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
      Arrivals in;
      in.now_s = world.t();
      in.clock_steps = {static_cast<std::uint64_t>(k)};
      const NavMessage nav = NavOf(world, i, s.vehicles[i].id, static_cast<std::uint64_t>(k));
      if (world.launched(i)) in.navs = {nav};
      in.plans = plans;
      const StepActions a = agents[i]->Step(in);
      if (a.command) cmds[i] = a.command->command;
      if (a.command && a.command->setpoints) world.SetSetpoints(i, a.command->setpoints);
      if (g_trace && i == 0 && k % 5 == 0 && a.command && a.plan)
        std::fprintf(stderr, "t %3d  p [%6.1f %6.1f %4.1f] psi %6.1f  sp psi %6.1f z %4.1f u %.2f rudder %5.2f rpm %4.0f  path[1] [%6.1f %6.1f] end [%6.1f %6.1f]\n",
                     k, nav.p_W.x(), nav.p_W.y(), nav.p_W.z(), nav.euler_rad[2] * 57.2958,
                     a.command->setpoints ? a.command->setpoints->heading_rad * 57.2958 : 0.0,
                     a.command->setpoints ? a.command->setpoints->depth_m : 0.0,
                     a.command->setpoints ? a.command->setpoints->speed_m_s : 0.0, a.command->command.rudder_rad,
                     a.command->command.rpm, a.plan->path.size() > 1 ? a.plan->path[1].x() : 0.0,
                     a.plan->path.size() > 1 ? a.plan->path[1].y() : 0.0, a.plan->path.back().x(), a.plan->path.back().y());
      if (!a.plan) continue;
      next_plans.push_back(PeerPlanMessage{static_cast<std::uint16_t>(s.vehicles[i].id), a.plan->step, a.plan->t0_s,
                                           a.plan->ts_s, a.plan->path});
      const PlanDecision& d = a.plan->decision;
      if (!d.solved) continue;
      solve_sum += d.solve_ms;
      ++solves;
      attracted += d.attracted ? 1 : 0;
      if (out.final_share >= 0.8 && out.final_share < 0.9) {  // the variance removed by the last step
        ++final_solves;
        final_attracted += d.attracted ? 1 : 0;
      }
      if (out.t_info[kInfo90] >= 0) {
        ++late_solves;
        late_attracted += d.attracted ? 1 : 0;
      }
    }
    plans = std::move(next_plans);
    const simulator::StepReport rep = world.Step(cmds);
    // Ideal gossip: each agent makes its own samples measurements, every
    // agent takes all of them, and the maps move to the next step.
    std::vector<std::vector<OwnSample>> samples(s.vehicles.size());
    for (const auto& smp : rep.samples)
      samples[*world.IndexOf(smp.vehicle_id)].push_back(
          OwnSample{smp.vehicle_id, smp.seq, smp.t_s, smp.nav.p_W, smp.nav.p_cov, smp.value, smp.noise_variance});
    std::vector<PointMeasurement> made;
    for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
      Arrivals in;
      in.now_s = world.t();
      in.samples = samples[i];
      for (const auto& own : agents[i]->Step(in).own) made.push_back(own.measurement);
    }
    for (const auto& agent : agents) {
      Arrivals in;
      in.now_s = world.t();
      in.clock_steps = {rep.step};
      in.live = made;
      agent->Step(in);
    }
    const FieldMap& map = agents[0]->knowledge().map();
    const double share = 1.0 - map.MeanVariance() / s.map.prior_variance;
    out.final_info = map.RegionInformation(r) / best;
    for (std::size_t n = 0; n < kInfoShares.size(); ++n)
      if (out.t_info[n] < 0 && out.final_info >= kInfoShares[n]) out.t_info[n] = world.t();
    const double t = world.t();
    if (out.t50 < 0 && share >= 0.5) out.t50 = t;
    if (out.t80 < 0 && share >= 0.8) out.t80 = t;
    if (out.t90 < 0 && share >= 0.9) out.t90 = t;
    out.final_share = share;
  }
  out.solve_ms = solves ? solve_sum / solves : 0.0;
  out.attracted = solves ? static_cast<double>(attracted) / solves : 0.0;
  out.attracted_final = final_solves ? static_cast<double>(final_attracted) / final_solves : 0.0;
  out.attracted_saturating = late_solves ? static_cast<double>(late_attracted) / late_solves : 0.0;
  // RMSE and consistency by the field server's own metrics, against the
  // truth on the map grid in the single precision of its snapshots.
  const std::vector<double> truth = world.ocean().OnMapGrid();
  const std::vector<float> truth_f(truth.begin(), truth.end());
  const FieldMap& map = agents[0]->knowledge().map();
  fieldserver::MetricsConfig mc;
  mc.r_ref = r;
  const fieldserver::MapMetrics final_metrics =
      fieldserver::Evaluate(map, mc, static_cast<std::uint64_t>(steps), world.t(), &truth_f);
  out.rmse = final_metrics.rmse.value_or(0.0);
  out.consistency = final_metrics.consistency;
  if (!g_variance_csv.empty()) {
    std::FILE* f = std::fopen(g_variance_csv.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "--variance-csv %s: cannot be written\n", g_variance_csv.c_str());
      std::exit(2);
    }
    std::fprintf(f, "x,y,z,variance,estimate,truth\n");
    for (std::size_t cell = 0; cell < truth.size(); ++cell) {
      const Vector3 at = map.grid().CellCenter(cell);
      std::fprintf(f, "%.3f,%.3f,%.3f,%.6g,%.6g,%.6g\n", at.x(), at.y(), at.z(), map.Variance(cell), map.Estimate(cell),
                   truth[cell]);
    }
    std::fclose(f);
  }
  return out;
}

// --transport-error: the map's transport against the truth's, from a map
// that knows the true field exactly, carried with the agents' flow (the
// forecast, when the scenario or --flow-error gives one) and growing its
// variance by the stated flow uncertainty alone: the mean squared error
// against the mean variance and their ratio per cell show whether that
// uncertainty accounts for the forecast's error.
void TransportError(const Scenario& s) {
  const auto flow = MakeFlow(s);
  const auto forecast = MakeForecastFlow(s);
  const Grid3 grid = s.grid.ToGrid();
  simulator::TrueOcean ocean(grid, s.field, *flow);
  FieldMapConfig cfg = s.map;
  cfg.process_noise = 0.0;
  FieldMap map(grid, cfg);
  const std::vector<double> start = ocean.OnMapGrid();
  for (std::size_t c = 0; c < start.size(); ++c) map.SetCell(c, start[c], 1e-6);
  std::printf("transport error of %s's map against its truth (no measurements, no process noise)\n", s.name.c_str());
  std::printf("%8s %14s %20s %18s %14s %16s\n", "t", "mean sq error", "mse / t (degC^2/s)", "truth moved (rms)",
              "mean variance", "mean sq err / B");
  const FlowStepper stepper(*forecast, grid, s.time_step_s, cfg);
  const auto steps = static_cast<int>(std::lround(s.duration_s / s.time_step_s));
  for (int k = 1; k <= steps; ++k) {
    const double t = k * s.time_step_s;
    stepper.Advance(map, t - s.time_step_s);
    ocean.Advance(t);
    if (k % 60 != 0 && k != steps) continue;
    const std::vector<double> truth = ocean.OnMapGrid();
    double sq = 0.0, moved = 0.0, var = 0.0, nees = 0.0;
    for (std::size_t c = 0; c < truth.size(); ++c) {
      const double e = map.Estimate(c) - truth[c];
      sq += e * e;
      moved += (truth[c] - start[c]) * (truth[c] - start[c]);
      const double b = map.Variance(c);
      var += b;
      nees += e * e / b;
    }
    const double n = static_cast<double>(truth.size());
    std::printf("%6.0f s %14.3g %20.3g %18.3g %14.3g %16.3g\n", t, sq / n, sq / n / t, std::sqrt(moved / n), var / n,
                nees / n);
  }
}

std::string T(double t) { return t < 0 ? std::string("not reached") : std::to_string(static_cast<int>(t)) + " s"; }

}  // namespace

int Main(int argc, char** argv) {
  std::string scenario = SourceDir() + "/scenarios/vortex.yaml";
  double duration = 0;
  std::string only;  // --only LABEL: that setting alone
  unsigned long long seed = 0;  // --seed N: the scenario's seed (navigation errors, sensor noise)
  double process_noise = -1.0;  // --process-noise Q
  bool transport_error = false;  // --transport-error
  double flow_error = -1.0, flow_error_length = -1.0;  // --flow-error F, --flow-error-length L
  unsigned long long flow_error_seed = 0;              // --flow-error-seed N
  double flow_uncertainty = -1.0, uncertainty_time = -1.0;  // --flow-uncertainty U|match, --uncertainty-time T
  constexpr double kMatch = -2.0;  // --flow-uncertainty match: the error's own RMS speed
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--transport-error") == 0) transport_error = true;
    if (std::strcmp(argv[i], "--setpoints") == 0) g_setpoints = true;
    if (std::strcmp(argv[i], "--trace") == 0) g_trace = true;
  }
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--scenario") == 0) scenario = argv[i + 1];
    if (std::strcmp(argv[i], "--duration") == 0) duration = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--only") == 0) only = argv[i + 1];
    if (std::strcmp(argv[i], "--alpha-attract") == 0) g_alpha_attract = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--flat-gain") == 0) g_flat_gain = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--flat-horizon") == 0) g_flat_horizon = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--flat-for") == 0) g_flat_for = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--seed") == 0) seed = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--process-noise") == 0) process_noise = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--variance-csv") == 0) g_variance_csv = argv[i + 1];
    if (std::strcmp(argv[i], "--gain") == 0) g_gain = argv[i + 1];
    if (std::strcmp(argv[i], "--flow-error") == 0) flow_error = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--flow-error-length") == 0) flow_error_length = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--flow-error-seed") == 0) flow_error_seed = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--flow-uncertainty") == 0)
      flow_uncertainty = std::strcmp(argv[i + 1], "match") == 0 ? kMatch : std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--uncertainty-time") == 0)
      uncertainty_time = std::strcmp(argv[i + 1], "match") == 0 ? kMatch : std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--solve-limit") == 0) {
      try {
        g_solve_limit = ParseSolveLimit("--solve-limit", argv[i + 1]);
      } catch (const InputError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
      }
    }
  }
  if (!g_gain.empty() && g_gain != "information" && g_gain != "variance") {
    std::fprintf(stderr, "--gain %s: must be information or variance\n", g_gain.c_str());
    return 2;
  }
  Scenario s = LoadScenario(scenario);
  if (duration > 0) s.duration_s = duration;
  if (seed > 0) s.seed = seed;
  if (process_noise >= 0.0) s.map.process_noise = process_noise;
  if (!g_gain.empty()) s.planner.gain = g_gain;  // NmpcConfig::From reads it
  if (flow_error >= 0.0) s.forecast.error.fraction = flow_error;
  if (flow_error_length > 0.0) s.forecast.error.length_scale_m = flow_error_length;
  if (flow_error_seed > 0) s.forecast.error.seed = flow_error_seed;
  if (flow_uncertainty >= 0.0) s.map.flow_uncertainty_m_s = flow_uncertainty;
  if ((flow_uncertainty == kMatch || uncertainty_time == kMatch) && s.forecast.error.Any()) {
    const ErroneousFlow forecast(MakeFlow(s), s.forecast.error, s.grid.ToGrid());
    if (flow_uncertainty == kMatch)
      s.map.flow_uncertainty_m_s = std::hypot(forecast.random_rms_m_s(), s.forecast.error.bias_m_s.norm());
    // The error's Lagrangian time: its length scale over the flow's RMS
    // speed (the random error's RMS is `fraction` of that speed).
    if (uncertainty_time == kMatch && s.forecast.error.fraction > 0.0 && forecast.random_rms_m_s() > 0.0)
      s.map.flow_error_time_s =
          s.forecast.error.length_scale_m * s.forecast.error.fraction / forecast.random_rms_m_s();
  }
  if (uncertainty_time > 0.0) s.map.flow_error_time_s = uncertainty_time;
  s.ValidateOrThrow();
  if (transport_error) {
    TransportError(s);
    return 0;
  }
  const VehicleParams remus = ReferenceVehicle();
  std::printf("mission %s: %zu vehicles, %.0f s, one process, ideal gossip\n", s.name.c_str(), s.vehicles.size(),
              s.duration_s);
  if (s.forecast.DiffersFromTruth())
    std::printf("the agents' flow: %s; the map's flow uncertainty %g m/s over %g s\n",
                MakeForecastFlow(s)->Describe().c_str(), s.map.flow_uncertainty_m_s, s.map.flow_error_time_s);
  std::printf("%-26s %12s %12s %12s %12s %10s %10s %12s %12s %12s %12s %9s %7s %7s %8s %8s %8s\n", "planner", "50% removed",
              "80% removed", "90% removed", "final stage", "removed", "info", "80% info", "90% info", "95% info", "98% info",
              "solve", "rmse", "nees", "flat", "flat 80+", "flat i90+");
  const struct {
    const char* label;
    PlannerKind kind;
    double flat;
  } runs[] = {{"lawnmower", PlannerKind::kLawnmower, 0.0},
              {"nmpc, fixed horizon", PlannerKind::kNmpc, 0.0},
              {"nmpc, variable horizon", PlannerKind::kNmpc, g_flat_gain}};
  for (const auto& r : runs) {
    if (!only.empty() && only != r.label) continue;
    const Outcome o = Run(s, remus, r.kind, r.flat);
    const std::string stage = o.t80 >= 0 && o.t90 >= 0 ? std::to_string(static_cast<int>(o.t90 - o.t80)) + " s" : "-";
    char nees[16] = "-";
    if (o.consistency) std::snprintf(nees, sizeof nees, "%.2f", *o.consistency);
    std::printf("%-26s %12s %12s %12s %12s %9.2f%% %9.2f%% %12s %12s %12s %12s %6.1f ms %7.3f %7s %7.1f%% %7.1f%% %7.1f%%\n",
                r.label, T(o.t50).c_str(), T(o.t80).c_str(), T(o.t90).c_str(), stage.c_str(), 100.0 * o.final_share,
                100.0 * o.final_info, T(o.t_info[0]).c_str(), T(o.t_info[1]).c_str(), T(o.t_info[2]).c_str(),
                T(o.t_info[3]).c_str(), o.solve_ms, o.rmse, nees, 100.0 * o.attracted, 100.0 * o.attracted_final,
                100.0 * o.attracted_saturating);
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {  // a bad scenario, vehicle file or option
    std::fprintf(stderr, "mission_benchmark: %s\n", e.what());
    return 2;
  }
}
