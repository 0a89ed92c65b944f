#pragma once
/// \file
/// The mission launcher behind `./auvmap run` and `./auvmap compare`: starts
/// auvmap-fieldserver, N auvmap-agents and auvmap-sim as separate OS
/// processes (each its own DDS participant) on one DDS domain, shows
/// progress, supervises the children, stops them cleanly on Ctrl-C, and
/// folds the field server's metrics into summary.json.

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "auvmap/common/http_options.hpp"

namespace auvmap::tools {

/// A fault of one process, at a time of the simulated clock (as the field
/// server's progress shows it):
/// - kill: SIGKILL (a crash, a power loss); started again with the same
///   command line after `after_wall_s` wall seconds, never when < 0;
/// - stop: SIGTERM, never started again (a vehicle leaves the mission);
/// - pause: SIGSTOP, SIGCONT after `after_wall_s` wall seconds;
/// - leave: the agent itself leaves at the first clock step past at_s (its
///   --leave-at-s), so the moment is exact to the step, whatever the load.
struct ProcessFault {
  std::string kind;     ///< kill | stop | pause
  std::string process;  ///< auvmap-agent-<id> | auvmap-fieldserver
  double at_s = 0.0;
  double after_wall_s = -1.0;
};

/// The first rule of its own a process fault breaks: the field (kind, at_s
/// or after_wall_s) and the rule; nothing when it is well formed. Whether
/// the process is one of the mission's is the launcher's to check.
struct FaultProblem {
  std::string field, rule;
};
std::optional<FaultProblem> CheckProcessFault(const ProcessFault& f);

/// `--leave 3@40`: vehicle 3 leaves the mission at 40 s of mission time.
/// \throws InputError naming the option and the form.
ProcessFault ParseLeave(const std::string& text);

struct RunOptions {
  std::string scenario;
  std::string planner;       ///< empty: the scenario's
  int agents = 0;            ///< 0: every vehicle of the scenario
  long long seed = -1;       ///< -1: the scenario's
  std::string out;           ///< empty: results/<scenario>-<planner>-<seed>
  double realtime = 0.0;     ///< 0: lockstep, else simulated seconds per wall second
  double pace = 0.0;         ///< lockstep no faster than this (simulated s per wall s); 0: no limit
  std::string http = "127.0.0.1:0";  ///< the field server's live view (--http); "off": none
  HttpFiles http_files;              ///< its tokens and HTTPS certificate (needed beyond localhost)
  int domain = -1;           ///< -1: a free one
  double duration_s = 0.0;   ///< 0: the scenario's
  std::string transport = "localhost";
  std::string vehicles_dir;  ///< empty: beside the scenario
  std::string bin_dir;       ///< where the process binaries are (empty: found beside this one)
  std::string plot_script;   ///< empty: share/auvmap/auvmap_plot.py of an install, else no plots
  bool overwrite = false;    ///< replace an earlier run's results in `out`
  bool progress = true;
  double time_budget_ms = 0.0;  ///< 0: the agents' default
  /// What ends the agents' NMPC solves besides their iterations: "wall"
  /// (the time budget) or "iterations" (nothing: plans independent of the
  /// machine's load). Empty: iterations in lockstep, wall in real time.
  std::string solve_limit;
  /// The agents' command mode: actuators or setpoints (empty: each vehicle's
  /// scenario entry).
  std::string command_mode;
  /// "huxley" or "huxley:PORT": every vehicle is a frontseat of auvmap-sim
  /// behind Bluefin's payload interface (vehicle i on PORT + i, by default
  /// 20000 + 64 x domain) and every agent on the huxley driver; needs
  /// real time. Empty: the sim driver.
  std::string frontseat;
  std::vector<std::string> frontseat_faults;  ///< ID:FAULTS each, for auvmap-sim
  /// > 0: agents and field server drop this share of their gossip
  /// datagrams (Fast DDS's test transport; localhost transport only).
  double link_loss = 0.0;
  /// DDS Security on, with the files `auvmap certs` wrote in this directory
  /// (each process its own identity: sim, fieldserver, agent-<id>); empty:
  /// off.
  std::string security;
  /// Where a process runs: given its name (auvmap-sim, auvmap-fieldserver,
  /// auvmap-agent-<id>) and its command line here, the command line to
  /// start (a network namespace's `ip netns exec`, an ssh command). Empty:
  /// every process on this host as it is.
  std::function<std::vector<std::string>(const std::string& name, const std::vector<std::string>& argv)> place;
  bool dry_run = false;  ///< print the command lines, start nothing
  /// Called about five times a second while the mission runs, with the
  /// field server's progress.json (or null before it has one).
  std::function<void(const nlohmann::json& progress)> on_tick;
  /// Adds to the summary before it is written.
  std::function<void(nlohmann::json& summary)> annotate;
  std::vector<ProcessFault> process_faults;
  /// The scenario's comms model applied by the network (netns hosts): the
  /// simulator writes its link table to <out>/links.json and the agents and
  /// field server do not gate what they receive.
  bool comms_in_network = false;
  /// The simulator's --ip-vehicles (with modems: the vehicles on IP links;
  /// empty: the scenario's).
  std::string ip_vehicles;
  /// Every this many wall seconds, each process's resident memory is
  /// sampled into summary.json (processes[].rss_mb: [[sim s, MB], ...]).
  double rss_every_wall_s = 5.0;
  std::string title = "auvmap run";
};

/// Runs one mission; returns the process status (0 when every child ended
/// well, 1 when one crashed or the mission was cut short, 2 for bad input,
/// 130 after Ctrl-C). The summary is written to <out>/summary.json and
/// returned through `summary` when given.
int RunMission(const RunOptions& o, std::ostream& log, nlohmann::json* summary = nullptr);

struct CompareOptions {
  RunOptions base;
  std::vector<std::string> planners;
  std::vector<long long> seeds;
  std::vector<double> fixed_times_s;  ///< information reported at these times
};

/// Runs every planner over every seed, then prints and writes
/// <out>/compare.json and compare.md: each metric as mean and standard
/// deviation over the seeds.
int RunCompare(const CompareOptions& o, std::ostream& log);

/// Parses "1-5" or "1,3,7" (or a mix). \throws InputError naming the option.
std::vector<long long> ParseSeeds(const std::string& text);

/// A DDS domain that looks unused on this host: its participants' unicast
/// discovery ports can still be bound. Starts at a point that depends on
/// the process id so that concurrent launchers rarely collide.
int FindFreeDomain();

/// The side-by-side table of several summaries (the columns), in Markdown.
std::string SummaryTable(const std::vector<nlohmann::json>& summaries);

/// Makes the directory and its parents. \throws InputError naming
/// `option`, the path and the system's reason when it cannot.
void MakeDirectories(const std::string& path, const std::string& option);

}  // namespace auvmap::tools
