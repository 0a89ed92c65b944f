#pragma once
/// \file
/// The launcher's decisions, as a pure core (no process, file or clock of
/// its own): the run options checked rule by rule against the scenario,
/// the command line of every process of the mission, the process faults'
/// schedule on the simulated clock, the progress line and the summary's
/// assembly. launch.cpp carries them out with the supervisor
/// (supervisor.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "auvmap/common/scenario.hpp"
#include "launch.hpp"

namespace auvmap::tools {

/// The mission's scenario as every process sees it: the first --agents
/// vehicles, the seed and the duration overridden. \throws InputError.
Scenario MissionScenario(Scenario s, const RunOptions& o);

/// Every rule of the run options that needs no file: the duration, real
/// time and pace, the transport, the link loss and its limits, security
/// with loss, and each process fault (its own rules, and a process of the
/// fleet). \throws InputError naming the option, the value and the rule.
void CheckRunOptions(const RunOptions& o, const Scenario& s);

/// The planner every agent flies: --planner, else the scenario's.
/// \throws InputError naming --planner.
PlannerKind MissionPlanner(const RunOptions& o, const Scenario& s);

/// The results directory: --out, else results/<scenario>-<planner>-<seed>.
std::string ResultsDir(const RunOptions& o, const Scenario& s, PlannerKind planner);

/// Where the mission's processes find what they need (absolute paths).
struct MissionPaths {
  std::string sim_bin, agent_bin, fieldserver_bin;
  std::string scenario, vehicles_dir, out;
  std::string security;    ///< empty: off
  HttpFiles http;          ///< the live view's files (each empty: none)
  int domain = 0;
};

/// One process of the mission: its name (auvmap-sim, auvmap-fieldserver,
/// auvmap-agent-<id>) and its command line on this host.
struct ProcessLine {
  std::string name;
  std::vector<std::string> argv;
};

/// The field server, each agent and the simulator, in the order they are
/// started (the simulator last: its clock starts the mission).
std::vector<ProcessLine> MissionProcesses(const RunOptions& o, const Scenario& s, PlannerKind planner,
                                          const MissionPaths& p);

/// A command line as a shell would read it back (for --dry-run).
std::string ShellLine(const std::vector<std::string>& argv);

/// What a fault asks of the supervisor now.
struct FaultAction {
  enum class Kind { kKill, kStop, kPause, kRestart, kResume };
  Kind kind = Kind::kKill;
  std::string process;
};

/// The process faults on the simulated clock: each fires once the clock
/// reaches its at_s (a process not running then is noted and skipped); a
/// kill is followed by a restart and a pause by a resume after_wall_s wall
/// seconds later (a kill with after_wall_s < 0 and a stop never are). The
/// log is what summary.json's process_faults shows.
class FaultSchedule {
 public:
  explicit FaultSchedule(std::vector<ProcessFault> faults);
  /// The actions due at mission time clock_s and wall time wall_s, in the
  /// faults' order; `running(name)` tells whether a process runs.
  template <typename Running>
  std::vector<FaultAction> Due(double clock_s, double wall_s, Running running);
  const nlohmann::json& log() const { return log_; }
  bool empty() const { return faults_.empty(); }

 private:
  struct State {
    bool fired = false, done = false;
    double due_wall_s = -1.0;
    std::size_t entry = 0;  // in log_
  };
  std::vector<FaultAction> Step(std::size_t i, double clock_s, double wall_s, bool is_running);
  std::vector<ProcessFault> faults_;
  std::vector<State> state_;
  nlohmann::json log_ = nlohmann::json::array();
};

template <typename Running>
std::vector<FaultAction> FaultSchedule::Due(double clock_s, double wall_s, Running running) {
  std::vector<FaultAction> out;
  for (std::size_t i = 0; i < faults_.size(); ++i)
    for (auto& a : Step(i, clock_s, wall_s, running(faults_[i].process))) out.push_back(std::move(a));
  return out;
}

/// m:ss or h:mm:ss; "--:--" for a negative or unknown time.
std::string Clock(double s);
/// A number with `digits` decimals, "-" when v is not a number.
std::string Num(const nlohmann::json& v, int digits);

/// The progress bar: "[####....] 1:00 / 5:00 sim  information  42.0%  left 0:40".
std::string ProgressLine(double clock_s, double duration_s, double share, double wall_s);

/// How one process of the mission ended.
struct ProcessReport {
  std::string name, status;
  bool ok = false;
  int restarts = 0;
  double peak_rss_mb = 0.0;
  std::vector<std::pair<double, double>> rss_mb;  ///< [sim s, MB]
  double cpu_s = 0.0;  ///< user and system CPU time, over every start
};

/// What summary.json is made of.
struct SummaryParts {
  const RunOptions* options = nullptr;
  const Scenario* scenario = nullptr;
  std::string scenario_file;  ///< absolute
  std::string planner;
  std::vector<int> agents;
  int domain = 0;
  bool http = false;
  double wall_s = 0.0, sim_wall_s = 0.0;
  bool interrupted = false;
  const nlohmann::json* metrics = nullptr;   ///< the field server's metrics.json, when it left one
  nlohmann::json crashes = nlohmann::json::array();
  std::vector<std::string> event_lines;      ///< events.jsonl, one JSON object a line
  std::vector<ProcessReport> processes;
  const nlohmann::json* fault_log = nullptr; ///< when the run had process faults
};

/// summary.json: the launcher's view, the field server's metrics (but its
/// scenario and domain), the simulated real-time factor, the events
/// (crashes, the simulator's, each process's rejects), the processes and
/// the faults. A malformed event line is skipped.
nlohmann::json AssembleSummary(const SummaryParts& p);

}  // namespace auvmap::tools
