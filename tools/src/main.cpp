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
#include "sim_vehicle.hpp"

namespace {

int WriteFlowCsv(const auvmap::Scenario& s, const std::string& path) {
  const auvmap::Grid3 g = s.grid.ToGrid();
  const auto flow = auvmap::MakeFlow(s);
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap: missions, fleets, certificates and the tools around them"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  app.require_subcommand(1);

  std::string scenario_path, out_path;
  auto* flow_cmd = app.add_subcommand("flow", "write the scenario's flow at the map-grid cell centres as CSV (x,y,z,u,v,w; SI, NED)");
  flow_cmd->add_option("scenario", scenario_path, "scenario YAML file")->required();
  flow_cmd->add_option("--out", out_path, "output CSV file")->required();

  auvmap::tools::FieldDemoOptions demo_options;
  std::string demo_scenario;
  auto* demo_cmd = app.add_subcommand("demo", "field-estimation demo: survey tracks, map predicted and updated, metrics");
  demo_cmd->add_option("--scenario", demo_scenario, "scenario YAML file")->required();
  demo_cmd->add_option("--duration", demo_options.duration_s, "simulated seconds (default: the scenario's)");
  demo_cmd->add_option("--report-every", demo_options.report_every_s, "seconds between table rows");

  auvmap::tools::SimVehicleOptions sim;
  auto* sim_cmd = app.add_subcommand("sim", "simulator tools");
  sim_cmd->require_subcommand(1);
  auto* sim_vehicle = sim_cmd->add_subcommand("vehicle", "one vehicle open-loop from rest in still water (CSV in, CSV out)");
  sim_vehicle->add_option("--vehicle", sim.vehicle, "vehicle name in --vehicles-dir, or a YAML path")->capture_default_str();
  sim_vehicle->add_option("--vehicles-dir", sim.vehicles_dir, "directory of vehicle files")->required();
  sim_vehicle->add_option("--inputs", sim.inputs_path, "CSV with header t,rudder_rad,stern_rad,rpm")->required();
  sim_vehicle->add_option("--out", sim.out_path, "output CSV: t,x,y,z,phi,theta,psi,u,v,w,p,q,r")->required();
  sim_vehicle->add_option("--dt", sim.dt_s, "integration step, s")->capture_default_str();
  sim_vehicle->add_option("--sample", sim.sample_s, "output interval, s (a multiple of --dt)")->capture_default_str();
  sim_vehicle->add_option("--z0", sim.z0_m, "initial depth, m")->capture_default_str();
  sim_vehicle->add_option("--duration", sim.duration_s, "simulated seconds (default: the last input row's t)");
  sim_vehicle->add_option("--integrator", sim.integrator, "rk4 or euler (semi-implicit)")->capture_default_str();

  auvmap::tools::RunOptions run;
  auto add_run_options = [&](CLI::App* c) {
    c->add_option("--agents", run.agents, "agents (the scenario's first N vehicles; default: all)");
    c->add_option("--out", run.out, "results directory");
    c->add_option("--realtime", run.realtime, "real-time mode at this speed factor (default: lockstep)");
    c->add_option("--pace", run.pace, "lockstep, but no faster than this speed factor (default: as fast as the agents)");
    c->add_option("--http", run.http, "the field server's live web view: HOST:PORT, PORT or off (default 127.0.0.1:0, a free port)");
    c->add_option("--http-token-file", run.http_token_file, "the live view's access token (needed beyond localhost)");
    c->add_option("--domain", run.domain, "DDS domain id (default: a free one)");
    c->add_option("--duration", run.duration_s, "overrides the scenario's duration_s");
    c->add_option("--transport", run.transport, "localhost (default: every packet stays on this host) | default");
    c->add_option("--vehicles-dir", run.vehicles_dir, "directory of the vehicle files");
    c->add_option("--bin-dir", run.bin_dir, "directory of auvmap-sim, auvmap-agent, auvmap-fieldserver");
    c->add_option("--plot-script", run.plot_script, "draw the plots with this script after the run");
    c->add_option("--time-budget-ms", run.time_budget_ms, "nmpc: wall time per solve");
    c->add_option("--link-loss", run.link_loss,
                  "drop this share [0, 1) of the gossip datagrams agents and field server send (Fast DDS test transport)");
    c->add_option("--security", run.security,
                  "DDS Security on, with the files `auvmap certs` wrote in this directory (a fleet file: its security key)");
    c->add_flag("--overwrite", run.overwrite, "replace an earlier run's results in --out");
    c->add_flag("!--no-progress", run.progress, "no progress bar");
  };
  auto* run_cmd = app.add_subcommand("run", "one mission: simulator, field server and agents as separate processes");
  run_cmd->add_option("scenario", run.scenario, "scenario YAML file")->required();
  run_cmd->add_option("--planner", run.planner, "nmpc | lawnmower (default: the scenario's)");
  run_cmd->add_option("--seed", run.seed, "overrides the scenario's seed");
  std::vector<std::string> leaves;
  run_cmd->add_option("--leave", leaves, "VEHICLE@SECONDS: that vehicle leaves the mission at that mission time (repeatable)");
  add_run_options(run_cmd);
  std::string planners = "nmpc,lawnmower", seeds = "1-5";
  auto* cmp_cmd = app.add_subcommand("compare", "planners against each other over several seeds");
  cmp_cmd->add_option("scenario", run.scenario, "scenario YAML file")->required();
  cmp_cmd->add_option("--planners", planners, "comma-separated")->capture_default_str();
  cmp_cmd->add_option("--seeds", seeds, "like 1-5 or 1,3,7")->capture_default_str();
  std::vector<double> report_times;
  cmp_cmd->add_option("--times", report_times, "report the information at these simulated seconds (default 60,120,300)")
      ->delimiter(',');
  add_run_options(cmp_cmd);

  auvmap::tools::FleetOptions fleet;
  auto* fleet_cmd = app.add_subcommand("fleet", "one mission with its processes on the hosts a fleet file names");
  fleet_cmd->add_option("fleet", fleet.fleet, "fleet YAML file")->required();
  fleet_cmd->add_option("--planner", run.planner, "nmpc | lawnmower (default: the scenario's)");
  fleet_cmd->add_option("--seed", run.seed, "overrides the scenario's seed");
  fleet_cmd->add_option("--deploy-dir", fleet.deploy_dir, "directory of the DDS profiles (dds-multicast.xml, dds-unicast.xml)");
  fleet_cmd->add_flag("--dry-run", run.dry_run, "print the command lines, start nothing");
  add_run_options(fleet_cmd);

  auvmap::tools::CertsOptions certs;
  auto* certs_cmd = app.add_subcommand("certs", "DDS Security files for a fleet: CA, identities, signed governance and permissions");
  certs_cmd->add_option("fleet", certs.fleet, "fleet YAML file")->required();
  certs_cmd->add_option("--out", certs.out, "directory to write")->required();
  certs_cmd->add_option("--valid-days", certs.valid_days, "validity of the certificates and permissions");
  certs_cmd->add_flag("--overwrite", certs.overwrite, "replace the files of an earlier run");

  std::vector<std::string> table_dirs;
  auto* table_cmd = app.add_subcommand("table", "the side-by-side table of results directories");
  table_cmd->add_option("dirs", table_dirs, "results directories (each with summary.json)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (*sim_vehicle) return auvmap::tools::RunSimVehicle(sim, std::cerr);
    if (*run_cmd) {
      for (const auto& l : leaves) run.process_faults.push_back(auvmap::tools::ParseLeave(l));
      return auvmap::tools::RunMission(run, std::cerr);
    }
    if (*certs_cmd) return auvmap::tools::RunCerts(certs, std::cerr);
    if (*fleet_cmd) {
      fleet.run = run;
      return auvmap::tools::RunFleet(fleet, std::cerr);
    }
    if (*table_cmd) {
      std::vector<nlohmann::json> rows;
      for (const auto& d : table_dirs) {
        std::ifstream f(d + "/summary.json");
        if (!f) throw auvmap::InputError(d + ": no summary.json (not a results directory)");
        try {
          rows.push_back(nlohmann::json::parse(f));
        } catch (const nlohmann::json::exception& e) {
          throw auvmap::InputError(d + "/summary.json: not JSON: " + e.what());
        }
      }
      std::cout << auvmap::tools::SummaryTable(rows) << "\n";
      for (const auto& d : table_dirs) std::cout << "results: " << d << "/ (summary.json, map.nc, measurements.sqlite, information.png, map_slices.png)\n";
      return 0;
    }
    if (*cmp_cmd) {
      auvmap::tools::CompareOptions c;
      c.base = run;
      std::stringstream in(planners);
      for (std::string p; std::getline(in, p, ',');) c.planners.push_back(p);
      c.seeds = auvmap::tools::ParseSeeds(seeds);
      for (double t : report_times)
        if (!(t >= 0.0)) {
          std::ostringstream bad;
          bad << "--times: " << t << ": every time must be >= 0 s";
          throw auvmap::InputError(bad.str());
        }
      c.fixed_times_s = report_times;
      return auvmap::tools::RunCompare(c, std::cerr);
    }
    if (*flow_cmd) return WriteFlowCsv(auvmap::LoadScenario(scenario_path), out_path);
    if (*demo_cmd) {
      if (!(demo_options.report_every_s > 0)) throw auvmap::InputError("--report-every: must be > 0");
      if (!(demo_options.duration_s >= 0)) throw auvmap::InputError("--duration: must be >= 0");
      return auvmap::tools::RunFieldDemo(auvmap::LoadScenario(demo_scenario), demo_options, std::cout);
    }
  } catch (const auvmap::InputError& e) {
    std::cerr << "auvmap: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
