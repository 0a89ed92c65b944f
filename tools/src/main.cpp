// auvmap-tool: the subcommands behind ./auvmap that need native code.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"
#include "certs.hpp"
#include "field_demo.hpp"
#include "fleet.hpp"
#include "launch.hpp"
#include "replay.hpp"
#include "sim_vehicle.hpp"

namespace {

int WriteFlowCsv(const auvmap::Scenario& s, const std::string& path, bool forecast) {
  const auvmap::Grid3 g = s.grid.ToGrid();
  const auto flow = forecast ? auvmap::MakeForecastFlow(s) : auvmap::MakeFlow(s);
  std::ofstream out(path);
  if (!out) {
    std::cerr << "auvmap flow: --out " << path << ": cannot be written\n";
    return 2;
  }
  out << "x,y,z,u,v,w\n";
  out.precision(10);
  for (std::size_t n = 0; n < g.size(); ++n) {
    const auvmap::Vector3 p = g.CellCenter(n);
    const auvmap::Vector3 u = flow->Velocity(p, 0.0);
    out << p[0] << ',' << p[1] << ',' << p[2] << ',' << u[0] << ',' << u[1] << ',' << u[2] << '\n';
  }
  std::cerr << "auvmap flow: " << g.size() << " cells of " << flow->Describe() << " written to " << path << "\n";
  return out ? 0 : 1;
}

/// Every subcommand's options and the subcommand objects, so the parse
/// and the dispatch are steps of their own.
struct Cli {
  CLI::App app{"auvmap: missions, fleets, certificates and the tools around them"};
  std::string scenario_path, out_path;
  bool forecast = false;
  auvmap::tools::FieldDemoOptions demo_options;
  std::string demo_scenario;
  auvmap::tools::SimVehicleOptions sim;
  auvmap::tools::RunOptions run;
  std::vector<std::string> leaves;
  std::string planners = "nmpc,lawnmower", seeds = "1-5";
  std::vector<double> report_times;
  auvmap::tools::FleetOptions fleet;
  auvmap::tools::CertsOptions certs;
  auvmap::tools::WithdrawOptions withdraw;
  std::vector<std::string> table_dirs;
  auvmap::tools::ReplayOptions replay;
  CLI::App *flow_cmd = nullptr, *demo_cmd = nullptr, *sim_vehicle = nullptr, *run_cmd = nullptr, *cmp_cmd = nullptr,
           *fleet_cmd = nullptr, *certs_cmd = nullptr, *withdraw_cmd = nullptr, *table_cmd = nullptr, *replay_cmd = nullptr;
};

void AddFlowAndDemo(Cli& c) {
  c.flow_cmd = c.app.add_subcommand("flow", "write the scenario's flow at the map-grid cell centres as CSV (x,y,z,u,v,w; SI, NED)");
  c.flow_cmd->add_option("scenario", c.scenario_path, "scenario YAML file")->required();
  c.flow_cmd->add_option("--out", c.out_path, "output CSV file")->required();
  c.flow_cmd->add_flag("--forecast", c.forecast, "the agents' flow (the scenario's forecast) instead of the truth");
  c.demo_cmd = c.app.add_subcommand("demo", "field-estimation demo: survey tracks, map predicted and updated, metrics");
  c.demo_cmd->add_option("--scenario", c.demo_scenario, "scenario YAML file")->required();
  c.demo_cmd->add_option("--duration", c.demo_options.duration_s, "simulated seconds (default: the scenario's)");
  c.demo_cmd->add_option("--report-every", c.demo_options.report_every_s, "seconds between table rows");
}

void AddSim(Cli& c) {
  auto& sim = c.sim;
  auto* sim_cmd = c.app.add_subcommand("sim", "simulator tools");
  sim_cmd->require_subcommand(1);
  auto* sim_vehicle = sim_cmd->add_subcommand("vehicle", "one vehicle open-loop from rest in still water (CSV in, CSV out)");
  c.sim_vehicle = sim_vehicle;
  sim_vehicle->add_option("--vehicle", sim.vehicle, "vehicle name in --vehicles-dir, or a YAML path")->capture_default_str();
  sim_vehicle->add_option("--vehicles-dir", sim.vehicles_dir, "directory of vehicle files")->required();
  sim_vehicle->add_option("--inputs", sim.inputs_path, "CSV with header t,rudder_rad,stern_rad,rpm")->required();
  sim_vehicle->add_option("--out", sim.out_path, "output CSV: t,x,y,z,phi,theta,psi,u,v,w,p,q,r")->required();
  sim_vehicle->add_option("--dt", sim.dt_s, "integration step, s")->capture_default_str();
  sim_vehicle->add_option("--sample", sim.sample_s, "output interval, s (a multiple of --dt)")->capture_default_str();
  sim_vehicle->add_option("--z0", sim.z0_m, "initial depth, m")->capture_default_str();
  sim_vehicle->add_option("--duration", sim.duration_s, "simulated seconds (default: the last input row's t)");
  sim_vehicle->add_option("--integrator", sim.integrator, "rk4 or euler (semi-implicit)")->capture_default_str();

}

void AddRunOptions(CLI::App* c, auvmap::tools::RunOptions& run) {
  c->add_option("--agents", run.agents, "agents (the scenario's first N vehicles; default: all)");
  c->add_option("--out", run.out, "results directory");
  c->add_option("--realtime", run.realtime, "real-time mode at this speed factor (default: lockstep)");
  c->add_option("--pace", run.pace, "lockstep, but no faster than this speed factor (default: as fast as the agents)");
  c->add_option("--http", run.http, "the field server's live web view: HOST:PORT, PORT or off (default 127.0.0.1:0, a free port)");
  c->add_option("--http-token-file", run.http_files.token, "the live view's operator token (needed beyond localhost)");
  c->add_option("--http-viewer-token-file", run.http_files.viewer_token, "the live view's read-only token");
  c->add_option("--http-cert", run.http_files.cert, "HTTPS: the live view's certificate (needed beyond localhost)");
  c->add_option("--http-key", run.http_files.key, "HTTPS: the live view's private key");
  c->add_option("--domain", run.domain, "DDS domain id (default: a free one)");
  c->add_option("--duration", run.duration_s, "overrides the scenario's duration_s");
  c->add_option("--transport", run.transport, "localhost (default: every packet stays on this host) | default");
  c->add_option("--vehicles-dir", run.vehicles_dir, "directory of the vehicle files");
  c->add_option("--bin-dir", run.bin_dir, "directory of auvmap-sim, auvmap-agent, auvmap-fieldserver");
  c->add_option("--plot-script", run.plot_script, "draw the plots with this script after the run");
  c->add_option("--time-budget-ms", run.time_budget_ms, "nmpc: wall time per solve");
  c->add_option("--solve-limit", run.solve_limit,
                "nmpc: wall | iterations (default: iterations in lockstep, so the outcome depends on the seed alone; "
                "wall in real time)");
  c->add_option("--link-loss", run.link_loss,
                "drop this share [0, 1) of the gossip datagrams agents and field server send (Fast DDS test transport)");
  c->add_option("--security", run.security,
                "DDS Security on, with the files `auvmap certs` wrote in this directory (a fleet file: its security key)");
  c->add_option("--command-mode", run.command_mode,
                 "actuators | setpoints: what the agents command (default: each vehicle's scenario entry)");
  c->add_option("--frontseat", run.frontseat,
                "huxley[:PORT]: every vehicle behind a frontseat of auvmap-sim on Bluefin's payload interface (TCP, "
                "vehicle i on PORT + i; default PORT 20000 + 64 x domain), every agent on the huxley driver; needs --realtime");
  c->add_option("--frontseat-faults", run.frontseat_faults,
                "ID:FAULTS: vehicle ID's frontseat injects refuse@T+D, takeback@T+D, drop@T, malformed@T, stale@T (repeatable)");
  c->add_flag("--overwrite", run.overwrite, "replace an earlier run's results in --out");
  c->add_flag("!--no-progress", run.progress, "no progress bar");
}

void AddMissions(Cli& c) {
  c.run_cmd = c.app.add_subcommand("run", "one mission: simulator, field server and agents as separate processes");
  c.run_cmd->add_option("scenario", c.run.scenario, "scenario YAML file")->required();
  c.run_cmd->add_option("--planner", c.run.planner, "nmpc | lawnmower (default: the scenario's)");
  c.run_cmd->add_option("--seed", c.run.seed, "overrides the scenario's seed");
  c.run_cmd->add_option("--leave", c.leaves, "VEHICLE@SECONDS: that vehicle leaves the mission at that mission time (repeatable)");
  AddRunOptions(c.run_cmd, c.run);
  c.cmp_cmd = c.app.add_subcommand("compare", "planners against each other over several seeds");
  c.cmp_cmd->add_option("scenario", c.run.scenario, "scenario YAML file")->required();
  c.cmp_cmd->add_option("--planners", c.planners, "comma-separated")->capture_default_str();
  c.cmp_cmd->add_option("--seeds", c.seeds, "like 1-5 or 1,3,7")->capture_default_str();
  c.cmp_cmd->add_option("--times", c.report_times, "report the information at these simulated seconds (default 60,120,300)")
      ->delimiter(',');
  AddRunOptions(c.cmp_cmd, c.run);

  c.fleet_cmd = c.app.add_subcommand("fleet", "one mission with its processes on the hosts a fleet file names");
  c.fleet_cmd->add_option("fleet", c.fleet.fleet, "fleet YAML file")->required();
  c.fleet_cmd->add_option("--planner", c.run.planner, "nmpc | lawnmower (default: the scenario's)");
  c.fleet_cmd->add_option("--seed", c.run.seed, "overrides the scenario's seed");
  c.fleet_cmd->add_option("--deploy-dir", c.fleet.deploy_dir, "directory of the DDS profiles (dds-multicast.xml, dds-unicast.xml)");
  c.fleet_cmd->add_flag("--dry-run", c.run.dry_run, "print the command lines, start nothing");
  AddRunOptions(c.fleet_cmd, c.run);
}

void AddCertsAndTable(Cli& c) {
  c.certs_cmd = c.app.add_subcommand("certs", "DDS Security files for a fleet: CA, identities, signed governance and permissions");
  c.certs_cmd->add_option("fleet", c.certs.fleet, "fleet YAML file")->required();
  c.certs_cmd->add_option("--out", c.certs.out, "directory to write")->required();
  c.certs_cmd->add_option("--valid-days", c.certs.valid_days, "validity of the certificates and permissions");
  c.certs_cmd->add_flag("--overwrite", c.certs.overwrite, "replace the files of an earlier run");
  c.withdraw_cmd = c.app.add_subcommand(
      "withdraw", "withdraw a vehicle's identity and signing key: the signed list withdrawn.p7s and the revocation list crl.pem");
  c.withdraw_cmd->add_option("dir", c.withdraw.dir, "the fleet's certificates (with ca.key)")->required();
  c.withdraw_cmd->add_option("identity", c.withdraw.identity, "the vehicle's identity, agent-<id>")->required();
  c.withdraw_cmd->add_option("--from-t", c.withdraw.from_t_s,
                             "mission time (s) from which its measurements are refused (default 0: all)");
  c.withdraw_cmd->add_option("--crl-days", c.withdraw.crl_days, "validity of the revocation list (days)");
  c.withdraw_cmd->add_option("--send", c.withdraw.send,
                             "during a mission: the live view's address (https://HOST:PORT/), which publishes them");
  c.withdraw_cmd->add_option("--token-file", c.withdraw.token_file, "with --send: the operator's token file");
  c.certs_cmd->add_option("--http-name", c.certs.http_names,
                          "a name or address the live view is reached by beyond localhost (repeatable)");

  c.replay_cmd = c.app.add_subcommand("replay", "rebuild a finished mission's map from its record; or what if (another flow or process noise)");
  c.replay_cmd->add_option("dir", c.replay.dir, "the mission's results directory")->required();
  c.replay_cmd->add_option("--journal", c.replay.journal, "an agent's journal instead of the store (measurements.sqlite)");
  c.replay_cmd->add_option("--process-noise", c.replay.process_noise, "what if: the map's process noise (units^2 per s)");
  c.replay_cmd->add_option("--flow", c.replay.flow, "what if: the maps carried with another flow, a NetCDF file (the truth stays the scenario's)");
  c.replay_cmd->add_option("--flow-uncertainty", c.replay.flow_uncertainty, "what if: the flow's stated 1-sigma error (m/s), the map's process noise from it");
  c.replay_cmd->add_option("--out", c.replay.out, "what if: where map.nc and metrics.json go (default: DIR/replay)");

  c.table_cmd = c.app.add_subcommand("table", "the side-by-side table of results directories");
  c.table_cmd->add_option("dirs", c.table_dirs, "results directories (each with summary.json)")->required();
}

/// The side-by-side table of results directories.
int PrintTable(const std::vector<std::string>& dirs) {
  std::vector<nlohmann::json> rows;
  for (const auto& d : dirs) {
    std::ifstream f(d + "/summary.json");
    if (!f) throw auvmap::InputError(d + ": no summary.json (not a results directory)");
    try {
      rows.push_back(nlohmann::json::parse(f));
    } catch (const nlohmann::json::exception& e) {
      throw auvmap::InputError(d + "/summary.json: not JSON: " + e.what());
    }
  }
  std::cout << auvmap::tools::SummaryTable(rows) << "\n";
  for (const auto& d : dirs) std::cout << "results: " << d << "/ (summary.json, map.nc, measurements.sqlite, information.png, map_slices.png)\n";
  return 0;
}

int Compare(const Cli& c) {
  auvmap::tools::CompareOptions o;
  o.base = c.run;
  std::stringstream in(c.planners);
  for (std::string p; std::getline(in, p, ',');) o.planners.push_back(p);
  o.seeds = auvmap::tools::ParseSeeds(c.seeds);
  for (double t : c.report_times)
    if (!(t >= 0.0)) {
      std::ostringstream bad;
      bad << "--times: " << t << ": every time must be >= 0 s";
      throw auvmap::InputError(bad.str());
    }
  o.fixed_times_s = c.report_times;
  return auvmap::tools::RunCompare(o, std::cerr);
}

/// Runs the subcommand that was given.
int Dispatch(Cli& c) {
  if (*c.sim_vehicle) return auvmap::tools::RunSimVehicle(c.sim, std::cerr);
  if (*c.run_cmd) {
    for (const auto& l : c.leaves) c.run.process_faults.push_back(auvmap::tools::ParseLeave(l));
    return auvmap::tools::RunMission(c.run, std::cerr);
  }
  if (*c.certs_cmd) return auvmap::tools::RunCerts(c.certs, std::cerr);
  if (*c.withdraw_cmd) return auvmap::tools::RunWithdraw(c.withdraw, std::cerr);
  if (*c.fleet_cmd) {
    c.fleet.run = c.run;
    return auvmap::tools::RunFleet(c.fleet, std::cerr);
  }
  if (*c.table_cmd) return PrintTable(c.table_dirs);
  if (*c.replay_cmd) return auvmap::tools::RunReplay(c.replay, std::cerr);
  if (*c.cmp_cmd) return Compare(c);
  if (*c.flow_cmd) return WriteFlowCsv(auvmap::LoadScenario(c.scenario_path), c.out_path, c.forecast);
  if (*c.demo_cmd) {
    if (!(c.demo_options.report_every_s > 0)) throw auvmap::InputError("--report-every: must be > 0");
    if (!(c.demo_options.duration_s >= 0)) throw auvmap::InputError("--duration: must be >= 0");
    return auvmap::tools::RunFieldDemo(auvmap::LoadScenario(c.demo_scenario), c.demo_options, std::cout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Cli c;
  c.app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  c.app.require_subcommand(1);
  AddFlowAndDemo(c);
  AddSim(c);
  AddMissions(c);
  AddCertsAndTable(c);
  try {
    c.app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = c.app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    return Dispatch(c);
  } catch (const auvmap::InputError& e) {
    std::cerr << "auvmap: " << e.what() << "\n";
    return 2;
  }
}
