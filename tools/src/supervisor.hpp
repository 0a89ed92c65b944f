#pragma once
/// \file
/// The launcher's OS side: the mission's child processes started (each in
/// a process group of its own, its output to a log file, ended by SIGTERM
/// if the launcher dies), reaped, stopped in order, faulted (SIGKILL,
/// SIGTERM, SIGSTOP and SIGCONT, a restart with the same command line) and
/// measured (resident memory); and Ctrl-C turned into a stop request.
///
/// Thread safety: none; the launcher's loop owns it.

#include <sys/types.h>

#include <chrono>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mission_plan.hpp"

namespace auvmap::tools {

/// SIGINT and SIGTERM as a stop request while it lives; the handlers
/// before it are put back when it goes.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  /// The signal that asked to stop, or 0.
  static int signal();
};

struct Child {
  std::string name;
  std::vector<std::string> argv;  ///< as started (again after a kill fault)
  pid_t pid = -1;
  bool running = false;
  bool faulted = false;  ///< ended by a fault: not a crash
  int restarts = 0;
  int status = 0;        ///< waitpid status once ended
  double cpu_s = 0.0;    ///< user and system CPU time, over every start (wait4)
  long peak_rss_kb = 0;  ///< resident memory at most, over every start (wait4)
  double started = 0.0, ended = 0.0;
  std::vector<std::pair<double, double>> rss_mb;  ///< [sim s, MB]
};

/// "exited with status 3", "killed by signal 9 (Killed)".
std::string DescribeStatus(int status);
bool EndedWell(int status);

class Supervisor {
 public:
  /// Logs go to logs_dir/<name>.log; what happens is told on `log`.
  Supervisor(std::string logs_dir, std::ostream& log, std::string title, bool tty);

  /// Wall seconds since the supervisor began.
  double wall() const;
  void Start(const std::string& name, const std::vector<std::string>& argv);
  /// The child of that name, or nullptr.
  Child* Find(const std::string& name);
  /// Whether a child whose name begins with prefix runs.
  bool Running(const std::string& prefix) const;
  /// Collects every child that ended; each that ended badly (not by a
  /// fault) is logged and returned as a crash event.
  nlohmann::json Reap();
  /// SIGTERM (and SIGCONT) to the children of that prefix; SIGKILL to those
  /// still running after grace_s. Returns the crashes seen meanwhile.
  nlohmann::json Stop(const std::string& prefix, double grace_s);
  /// Carries out a fault's action.
  void Apply(const FaultAction& a);
  /// Samples each running child's resident memory at mission time clock_s.
  void SampleMemory(double clock_s);
  /// How each child ended.
  std::vector<ProcessReport> Reports() const;
  const std::vector<Child>& children() const { return children_; }

 private:
  bool Collect(Child& c, bool blocking);
  std::string logs_dir_;
  std::ostream& log_;
  std::string title_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
  std::vector<Child> children_;
};

}  // namespace auvmap::tools
