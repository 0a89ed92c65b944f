#include "launch.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/http_options.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/security_files.hpp"
#include "auvmap/common/vehicle_model.hpp"
#include "mission_plan.hpp"
#include "supervisor.hpp"

// RunMission as named steps: Prepare (every input checked before anything
// starts), the processes started, Supervise (until the simulator ends or
// Ctrl-C), Wind down (the agents' linger, then the field server), and the
// summary. What is decided is mission_plan's; what touches the OS is the
// supervisor's.
namespace auvmap::tools {
namespace fs = std::filesystem;

void MakeDirectories(const std::string& path, const std::string& option) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw InputError(option + " = " + path + ": cannot be made (" + ec.message() + ")");
}

using nlohmann::json;

namespace {

std::string FindBinary(const std::string& name, const std::string& bin_dir) {
  std::vector<fs::path> dirs;
  if (!bin_dir.empty()) dirs.emplace_back(bin_dir);
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec).parent_path();
  dirs.push_back(self);
  // The build tree: tools/ beside simulator/app, agent/app, fieldserver/app.
  for (const char* sub : {"simulator/app", "agent/app", "fieldserver/app"}) dirs.push_back(self.parent_path() / sub);
  for (const auto& d : dirs)
    if (fs::exists(d / name)) return (d / name).string();
  throw InputError("cannot find the " + name + " binary (looked beside the launcher and in the build tree)");
}

std::optional<json> ReadJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) return std::nullopt;
  const json j = json::parse(f, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

/// A mission whose every input was checked.
struct Prepared {
  Scenario s;
  PlannerKind planner = PlannerKind::kNmpc;
  bool http = false;
  MissionPaths paths;
  std::vector<int> ids;
};

/// The files a mission reads, checked before anything starts: the security
/// directory's, the vehicle files, the flow (a flow file is read and
/// checked here, and a lid-driven cavity is solved into the disk cache,
/// which the children then read instead of each solving it at once).
void CheckFiles(const RunOptions& o, const Scenario& s, const std::vector<int>& ids, const std::string& vdir) {
  if (!o.security.empty())
    for (const auto& f : security::MissionFiles(ids))
      if (!fs::exists(fs::path(o.security) / f))
        throw InputError("--security = " + o.security + ": " + f +
                         " is missing (make the fleet's files with `auvmap certs`; every vehicle needs its identity)");
  for (const auto& v : s.vehicles) FindVehicle(v.model, vdir);  // every vehicle file readable
  (void)MakeFlow(s);
  if (s.forecast.DiffersFromTruth()) (void)MakeForecastFlow(s);
}

/// The results directory made (or an earlier run's results removed, with
/// --overwrite), the scenario copied into it.
void PrepareResults(const RunOptions& o, const std::string& out) {
  if (o.dry_run) return;
  if (fs::exists(out + "/measurements.sqlite") || fs::exists(out + "/summary.json")) {
    if (!o.overwrite)
      throw InputError("--out = " + out + ": holds an earlier run's results; choose another directory or pass --overwrite");
    for (const char* f : {"measurements.sqlite", "measurements.sqlite-wal", "measurements.sqlite-shm", "map.nc", "links.json",
                          "metrics.json", "progress.json", "summary.json", "events.jsonl", "information.png",
                          "map_slices.png"})
      fs::remove(out + "/" + f);
    fs::remove_all(out + "/journals");
    fs::remove_all(out + "/logs");
  }
  MakeDirectories(out + "/logs", "--out");
  MakeDirectories(out + "/journals", "--out");
  fs::copy_file(o.scenario, out + "/scenario.yaml", fs::copy_options::overwrite_existing);
}

Prepared Prepare(const RunOptions& o) {
  Prepared m;
  m.s = MissionScenario(LoadScenario(o.scenario), o);
  CheckRunOptions(o, m.s);
  m.planner = MissionPlanner(o, m.s);
  m.http = ParseHttp(o.http, o.http_files).has_value();
  for (const auto& v : m.s.vehicles) m.ids.push_back(v.id);
  MissionPaths& p = m.paths;
  p.vehicles_dir = fs::absolute(process::VehiclesDir(m.s, o.vehicles_dir)).string();
  CheckFiles(o, m.s, m.ids, p.vehicles_dir);
  p.sim_bin = FindBinary("auvmap-sim", o.bin_dir);
  p.agent_bin = FindBinary("auvmap-agent", o.bin_dir);
  p.fieldserver_bin = FindBinary("auvmap-fieldserver", o.bin_dir);
  p.out = ResultsDir(o, m.s, m.planner);
  PrepareResults(o, p.out);
  p.domain = o.domain >= 0 ? o.domain : FindFreeDomain();
  p.scenario = fs::absolute(o.scenario).string();
  if (!o.security.empty()) p.security = fs::absolute(o.security).string();
  for (auto [from, to] : {std::pair{&o.http_files.token, &p.http.token}, {&o.http_files.viewer_token, &p.http.viewer_token},
                          {&o.http_files.cert, &p.http.cert}, {&o.http_files.key, &p.http.key}})
    if (!from->empty()) *to = fs::absolute(*from).string();
  return m;
}

/// The field server's progress as the launcher follows it: the clock and
/// the information share for the bar and the faults, the live view's
/// address once it has one.
class Watch {
 public:
  Watch(const RunOptions& o, const Prepared& m, std::ostream& log, Supervisor& sup)
      : o_(o), m_(m), log_(log), sup_(sup), tty_(o.progress && isatty(2)), faults_(o.process_faults) {}

  /// Once a round: progress read, faults applied, memory sampled, the bar
  /// drawn, the caller's tick.
  void Poll() {
    const auto p = ReadJson(m_.paths.out + "/progress.json");
    Track(p);
    ApplyFaults();
    if (o_.rss_every_wall_s > 0.0 && sup_.wall() >= next_rss_) {
      next_rss_ = sup_.wall() + o_.rss_every_wall_s;
      sup_.SampleMemory(clock_s_);
    }
    Show(false);
    if (o_.on_tick) o_.on_tick(p ? *p : json(nullptr));
  }
  void Final() {
    Track(ReadJson(m_.paths.out + "/progress.json"));
    Show(true);
  }
  bool tty() const { return tty_; }
  const FaultSchedule& faults() const { return faults_; }

 private:
  void Track(const std::optional<json>& p) {
    if (!p || !p->is_object()) return;
    clock_s_ = std::max(clock_s_, p->value("clock_step", 0.0) * m_.s.time_step_s);
    if (http_url_.empty() && p->contains("http_url") && (*p)["http_url"].is_string()) {
      http_url_ = (*p)["http_url"].get<std::string>();
      log_ << (tty_ ? "\n" : "") << o_.title << ": live view " << http_url_ << "\n";
    }
    share_ = p->value("information_share", share_);
  }
  void ApplyFaults() {
    const auto running = [&](const std::string& name) {
      const Child* c = sup_.Find(name);
      return c != nullptr && c->running;
    };
    for (const FaultAction& a : faults_.Due(clock_s_, sup_.wall(), running)) {
      if (a.kind == FaultAction::Kind::kKill || a.kind == FaultAction::Kind::kStop || a.kind == FaultAction::Kind::kPause)
        log_ << (tty_ ? "\n" : "") << o_.title << ": t = " << clock_s_ << " s: "
             << (a.kind == FaultAction::Kind::kKill ? "kill" : a.kind == FaultAction::Kind::kStop ? "stop" : "pause")
             << " " << a.process << "\n";
      sup_.Apply(a);
    }
  }
  void Show(bool final_line) {
    if (!o_.progress) return;
    const std::string line = ProgressLine(clock_s_, m_.s.duration_s, share_, sup_.wall());
    if (tty_) {
      log_ << "\r" << line << (final_line ? "\n" : "") << std::flush;
    } else if (final_line || sup_.wall() >= next_line_) {
      next_line_ = sup_.wall() + 10.0;
      log_ << o_.title << ": " << line << "\n";
    }
  }

  const RunOptions& o_;
  const Prepared& m_;
  std::ostream& log_;
  Supervisor& sup_;
  bool tty_;
  FaultSchedule faults_;
  double clock_s_ = 0.0, share_ = 0.0, next_line_ = 0.0, next_rss_ = 0.0;
  std::string http_url_;
};

/// Until the simulator ends or a signal; then the agents' few seconds of
/// gossip (none when the simulator failed: no clock will come), and the
/// field server last. True when interrupted.
bool Supervise(Supervisor& sup, Watch& watch, json& crashes, double& sim_wall) {
  auto add = [&](const json& more) {
    for (const auto& c : more) crashes.push_back(c);
  };
  Child& sim = *sup.Find("auvmap-sim");
  bool interrupted = false;
  while (sim.running && !interrupted) {
    interrupted = StopOnSignal::signal() != 0;
    if (interrupted) break;
    add(sup.Reap());
    watch.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  sim_wall = (sim.running ? sup.wall() : sim.ended) - sim.started;
  if (interrupted) {
    add(sup.Stop("auvmap-sim", 10.0));
  } else {
    const double until = sup.wall() + (EndedWell(sim.status) ? 60.0 : 0.0);
    while (sup.Running("auvmap-agent") && sup.wall() < until && StopOnSignal::signal() == 0) {
      add(sup.Reap());
      watch.Poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    interrupted = StopOnSignal::signal() != 0;
  }
  add(sup.Stop("auvmap-agent", 10.0));
  add(sup.Stop("auvmap-fieldserver", 30.0));
  add(sup.Reap());
  return interrupted;
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) lines.push_back(line);
  return lines;
}

/// The plots, with the script beside the launcher's install or given.
void Plot(const RunOptions& o, const std::string& out, std::ostream& log) {
  std::string script = o.plot_script;
  if (script.empty()) {  // an install keeps it in share/auvmap
    std::error_code ec;
    const fs::path installed = fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "share/auvmap/auvmap_plot.py";
    if (fs::exists(installed)) script = installed.string();
  }
  if (script.empty()) return;
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = python + " '" + script + "' '" + out + "' > '" + out + "/logs/plot.log' 2>&1";
  if (std::system(cmd.c_str()) != 0) log << o.title << ": plotting failed (see " << out << "/logs/plot.log)\n";
}

void SayDone(const RunOptions& o, const json& summary, const std::string& out, bool interrupted, double wall,
             std::ostream& log) {
  const json& info = summary.contains("information") ? summary["information"]["final_share"] : json(nullptr);
  log << o.title << ": " << (interrupted ? "stopped" : "done") << " in " << Clock(wall) << " wall, "
      << Num(summary["realtime_factor"], 1) << "x real time; information "
      << Num(info.is_number() ? json(100.0 * info.get<double>()) : json(nullptr), 1) << "% of the best attainable, RMSE "
      << (summary.contains("rmse") ? Num(summary["rmse"]["final"], 4) : "-") << "; " << out << "/summary.json\n";
}

}  // namespace

int FindFreeDomain() {
  auto bindable = [](int port) {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return false;
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    close(fd);
    return ok;
  };
  // Fast DDS's default port mapping: participant p of domain d takes
  // discovery unicast port 7410 + 250 d + 2 p and user unicast 7411 + ...
  const int start = 20 + static_cast<int>(getpid() % 200);
  for (int n = 0; n < 232; ++n) {
    const int d = 1 + (start + n) % 232;
    const int base = 7400 + 250 * d;
    bool free = true;
    for (int p = 0; p < 4 && free; ++p) free = bindable(base + 10 + 2 * p) && bindable(base + 11 + 2 * p);
    if (free) return d;
  }
  throw std::runtime_error("no free DDS domain on this host (every one of 1..232 has participants)");
}

int RunMission(const RunOptions& o, std::ostream& log, json* summary_out) {
  const Prepared m = Prepare(o);
  const std::string& out = m.paths.out;
  log << o.title << ": " << m.s.name << ", " << m.ids.size() << " agents (" << ToString(m.planner) << "), seed "
      << m.s.seed << ", "
      << (o.realtime > 0 ? "real time x" + Num(o.realtime, 1)
          : o.pace > 0   ? "lockstep at most x" + Num(o.pace, 1)
                         : std::string("lockstep"))
      << ", DDS domain " << m.paths.domain << ", results in " << out << "\n";
  const std::vector<ProcessLine> lines = MissionProcesses(o, m.s, m.planner, m.paths);
  if (o.dry_run) {
    for (const auto& p : lines) log << p.name << ": " << ShellLine(o.place ? o.place(p.name, p.argv) : p.argv) << "\n";
    return 0;
  }
  const StopOnSignal signals;
  Supervisor sup(out + "/logs", log, o.title, o.progress && isatty(2));
  for (const auto& p : lines) sup.Start(p.name, o.place ? o.place(p.name, p.argv) : p.argv);
  Watch watch(o, m, log, sup);
  json crashes = json::array();
  double sim_wall = 0.0;
  bool interrupted = Supervise(sup, watch, crashes, sim_wall);
  if (interrupted) log << (watch.tty() ? "\n" : "") << o.title << ": stopping on signal " << StopOnSignal::signal() << "\n";
  watch.Final();

  const auto metrics = ReadJson(out + "/metrics.json");
  if (!metrics) log << o.title << ": the field server left no metrics.json; the summary has the launcher's part only\n";
  SummaryParts parts;
  parts.options = &o;
  parts.scenario = &m.s;
  parts.scenario_file = m.paths.scenario;
  parts.planner = ToString(m.planner);
  parts.agents = m.ids;
  parts.domain = m.paths.domain;
  parts.http = m.http;
  parts.wall_s = sup.wall();
  parts.sim_wall_s = sim_wall;
  parts.interrupted = interrupted;
  parts.metrics = metrics ? &*metrics : nullptr;
  parts.crashes = crashes;
  parts.event_lines = ReadLines(out + "/events.jsonl");
  parts.processes = sup.Reports();
  parts.fault_log = o.process_faults.empty() ? nullptr : &watch.faults().log();
  json summary = AssembleSummary(parts);
  if (o.annotate) o.annotate(summary);
  std::ofstream(out + "/summary.json") << summary.dump(1) << "\n";
  if (metrics) Plot(o, out, log);
  SayDone(o, summary, out, interrupted, sup.wall(), log);
  if (summary_out) *summary_out = summary;
  if (interrupted) return 130;
  for (const auto& c : sup.children())
    if (!EndedWell(c.status)) return 1;
  return metrics ? 0 : 1;
}

}  // namespace auvmap::tools
