#include "launch.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/http_options.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::tools {
namespace fs = std::filesystem;
using nlohmann::json;
using SteadyClock = std::chrono::steady_clock;

namespace {

std::atomic<int> g_stop{0};

void OnSignal(int s) { g_stop.store(s); }

struct Child {
  std::string name;
  std::vector<std::string> argv;  // as started (again after a kill fault)
  pid_t pid = -1;
  bool running = false;
  bool faulted = false;  // ended by a fault: not a crash
  int restarts = 0;
  int status = 0;  // waitpid status once ended
  long peak_rss_kb = 0;  // its resident memory at most, over every start, from wait4
  double started = 0.0, ended = 0.0;
  std::vector<std::pair<double, double>> rss_mb;  // [sim s, MB]
};

// VmRSS of a running process, in kB (0 when it cannot be read).
long ResidentKb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

std::string Describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                                  strsignal(WTERMSIG(status)) + ")";
  return "ended";
}

bool EndedWell(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// Starts argv[0] with stdout and stderr into the log file, in a process
// group of its own (a terminal's Ctrl-C reaches the launcher, which stops
// the children in order), and ended by SIGTERM if the launcher dies.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& log_path, bool append = false) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot start %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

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
  try {
    return json::parse(f);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::string Clock(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const auto t = static_cast<long long>(std::llround(s));
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%lld:%02lld", t / 60, t % 60);
  return b;
}

// Share of the best attainable information at time t, interpolated in the
// series [[t, I], ...].
std::optional<double> ShareAt(const json& summary, double t) {
  const json& info = summary["information"];
  if (!info.contains("series") || !info["best_attainable"].is_number()) return std::nullopt;
  const double best = info["best_attainable"].get<double>();
  const json& s = info["series"];
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double ti = s[i][0].get<double>();
    if (ti < t) continue;
    if (i == 0 || ti == t) return s[i][1].get<double>() / best;
    const double t0 = s[i - 1][0].get<double>(), i0 = s[i - 1][1].get<double>(), i1 = s[i][1].get<double>();
    return (i0 + (t - t0) / (ti - t0) * (i1 - i0)) / best;
  }
  return std::nullopt;
}

std::string Num(const json& v, int digits) {
  if (!v.is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v.get<double>());
  return b;
}

std::string Cell(const std::optional<double>& v, int digits, const std::string& missing = "-") {
  return v ? Num(json(*v), digits) : missing;
}

// One metric of a mission's summary as a number; nullopt when it was not
// reached or not measured. The side-by-side table and the comparison over
// seeds show the same list.
struct SummaryMetric {
  std::string name;
  int digits;
  std::function<std::optional<double>(const json&)> get;
  std::string missing = "-";
};

// summary[a] (or summary[a][b]) times scale, when it is a number.
std::function<std::optional<double>(const json&)> Field(const char* a, const char* b, double scale = 1.0) {
  return [a, b, scale](const json& r) -> std::optional<double> {
    if (!r.contains(a)) return std::nullopt;
    const json& v = b ? (r[a].contains(b) ? r[a][b] : json(nullptr)) : r[a];
    if (!v.is_number()) return std::nullopt;
    return scale * v.get<double>();
  };
}

std::vector<SummaryMetric> SummaryMetrics(const std::vector<double>& times) {
  std::vector<SummaryMetric> m = {{"time to 90% information, s", 0, Field("time_to_90pct_s", nullptr), "never"}};
  for (double t : times)
    m.push_back({"information at " + std::to_string(static_cast<int>(t)) + " s, %", 1,
                 [t](const json& r) -> std::optional<double> {
                   const auto v = ShareAt(r, t);
                   if (!v) return std::nullopt;
                   return 100.0 * *v;
                 }});
  m.push_back({"final information, %", 1, Field("information", "final_share", 100.0)});
  const struct {
    const char* share;
    const char* key;
  } removed[] = {{"50", "time_to_50pct_s"}, {"80", "time_to_80pct_s"}, {"90", "time_to_90pct_s"}};
  for (const auto& r : removed)
    m.push_back({std::string("time to ") + r.share + "% of the variance removed, s", 0,
                 Field("variance_removed", r.key), "never"});
  m.push_back({"final variance removed, %", 1, Field("variance_removed", "final_share", 100.0)});
  m.push_back({"final RMSE", 4, Field("rmse", "final")});
  m.push_back({"final consistency", 2, Field("consistency", "final")});
  m.push_back({"coverage, %", 1, Field("coverage_final", nullptr, 100.0)});
  m.push_back({"mission time, s", 0, Field("sim_time_s", nullptr)});
  m.push_back({"real-time factor", 1, Field("realtime_factor", nullptr)});
  return m;
}

const std::vector<double> kReportTimes = {60.0, 120.0, 300.0};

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

std::vector<long long> ParseSeeds(const std::string& text) {
  std::vector<long long> out;
  std::stringstream in(text);
  std::string part;
  auto bad = [&] { return InputError("--seeds = " + text + ": must be seeds like 1-5 or 1,3,7 (each >= 0)"); };
  while (std::getline(in, part, ',')) {
    const auto dash = part.find('-');
    try {
      std::size_t used = 0;
      if (dash == std::string::npos) {
        const long long s = std::stoll(part, &used);
        if (used != part.size() || s < 0) throw bad();
        out.push_back(s);
      } else {
        const std::string a = part.substr(0, dash), b = part.substr(dash + 1);
        std::size_t ua = 0, ub = 0;
        const long long lo = std::stoll(a, &ua), hi = std::stoll(b, &ub);
        if (ua != a.size() || ub != b.size() || lo < 0 || hi < lo || hi - lo > 1000) throw bad();
        for (long long s = lo; s <= hi; ++s) out.push_back(s);
      }
    } catch (const std::logic_error&) {
      throw bad();
    }
  }
  if (out.empty()) throw bad();
  return out;
}

std::optional<FaultProblem> CheckProcessFault(const ProcessFault& f) {
  if (f.kind != "kill" && f.kind != "stop" && f.kind != "pause") return FaultProblem{"kind", "must be kill, stop or pause"};
  if (!(std::isfinite(f.at_s) && f.at_s >= 0.0)) return FaultProblem{"at_s", "must be a simulated time >= 0"};
  if (f.kind == "pause" && !(std::isfinite(f.after_wall_s) && f.after_wall_s > 0.0))
    return FaultProblem{"after_wall_s", "a pause must end: must be > 0 wall seconds"};
  return std::nullopt;
}

int RunMission(const RunOptions& o, std::ostream& log, json* summary_out) {
  // Everything that can be wrong with the input is found before anything
  // starts.
  Scenario s = LoadScenario(o.scenario);
  KeepFirstVehicles(s, o.agents);
  if (o.seed >= 0) s.seed = static_cast<std::uint64_t>(o.seed);
  if (o.duration_s < 0.0 || !std::isfinite(o.duration_s))
    throw InputError("--duration = " + std::to_string(o.duration_s) + ": must be finite and >= 0");
  if (o.duration_s > 0.0) s.duration_s = o.duration_s;
  s.ValidateOrThrow();
  const std::string planner = ToString(o.planner.empty() ? s.planner.kind : ParsePlannerKind("--planner", o.planner));
  if (!(o.realtime >= 0.0 && o.realtime <= 10000.0))
    throw InputError("--realtime = " + std::to_string(o.realtime) + ": must be in [0, 10000] (0: lockstep)");
  if (!(o.pace >= 0.0 && o.pace <= 10000.0))
    throw InputError("--pace = " + std::to_string(o.pace) + ": must be in [0, 10000] (0: as fast as the agents)");
  if (o.pace > 0.0 && o.realtime > 0.0)
    throw InputError("--pace = " + std::to_string(o.pace) + ": paces a lockstep run; it cannot go with --realtime");
  const std::optional<HttpOptions> http = ParseHttp(o.http, o.http_token_file);
  if (o.domain != -1) process::CheckDomain(o.domain);
  if (o.transport != "default" && o.transport != "localhost")
    throw InputError("--transport = " + o.transport + ": must be default or localhost");
  if (!(o.link_loss >= 0.0 && o.link_loss < 1.0))
    throw InputError("--link-loss = " + std::to_string(o.link_loss) + ": must be in [0, 1)");
  if (o.link_loss > 0.0 && o.transport != "localhost")
    throw InputError("--link-loss = " + std::to_string(o.link_loss) +
                     ": needs --transport localhost (on several hosts, a fleet file's faults inject loss)");
  if (!o.security.empty()) {
    if (o.link_loss > 0.0)
      throw InputError("--link-loss = " + std::to_string(o.link_loss) +
                       ": needs security off (the loss gate reads the RTPS submessages, which security encrypts)");
    std::vector<std::string> files = {"ca.pem", "governance.p7s"};
    std::vector<std::string> who = {"sim", "fieldserver"};
    for (const auto& v : s.vehicles) who.push_back("agent-" + std::to_string(v.id));
    for (const auto& w : who)
      for (const char* ext : {".pem", ".key", ".permissions.p7s"}) files.push_back(w + ext);
    for (const auto& v : s.vehicles)
      for (const char* ext : {".sign.key", ".sign.pub"}) files.push_back("agent-" + std::to_string(v.id) + ext);
    for (const auto& f : files)
      if (!fs::exists(fs::path(o.security) / f))
        throw InputError("--security = " + o.security + ": " + f +
                         " is missing (make the fleet's files with `auvmap certs`; every vehicle needs its identity)");
  }
  for (std::size_t i = 0; i < o.process_faults.size(); ++i) {
    const ProcessFault& f = o.process_faults[i];
    const std::string where = "process fault " + std::to_string(i + 1) + ": ";
    if (const auto bad = CheckProcessFault(f)) {
      const std::string value = bad->field == "kind" ? f.kind : std::to_string(bad->field == "at_s" ? f.at_s : f.after_wall_s);
      throw InputError(where + bad->field + " = " + value + ": " + bad->rule);
    }
    bool known = f.process == "auvmap-fieldserver";
    for (const auto& v : s.vehicles) known = known || f.process == "auvmap-agent-" + std::to_string(v.id);
    if (!known)
      throw InputError(where + "process = " + f.process + ": must be the field server or an agent of the fleet");
  }
  const std::string vdir = fs::absolute(o.vehicles_dir.empty() ? process::VehiclesDir(s, "") : o.vehicles_dir).string();
  for (const auto& v : s.vehicles) FindVehicle(v.model, vdir);  // every vehicle file readable
  // The flow once here: a flow file is read and checked before anything
  // starts, and a lid-driven cavity is solved into the disk cache, which
  // the children then read instead of each solving it at the same time.
  (void)MakeFlow(s);
  const std::string sim_bin = FindBinary("auvmap-sim", o.bin_dir);
  const std::string agent_bin = FindBinary("auvmap-agent", o.bin_dir);
  const std::string fs_bin = FindBinary("auvmap-fieldserver", o.bin_dir);
  const std::string out =
      o.out.empty() ? "results/" + s.name + "-" + planner + "-" + std::to_string(s.seed) : o.out;
  if (!o.dry_run && (fs::exists(out + "/measurements.sqlite") || fs::exists(out + "/summary.json"))) {
    if (!o.overwrite)
      throw InputError("--out = " + out + ": holds an earlier run's results; choose another directory or pass --overwrite");
    for (const char* f : {"measurements.sqlite", "measurements.sqlite-wal", "measurements.sqlite-shm", "map.nc", "links.json",
                          "metrics.json", "progress.json", "summary.json", "events.jsonl", "information.png",
                          "map_slices.png"})
      fs::remove(out + "/" + f);
    fs::remove_all(out + "/journals");
    fs::remove_all(out + "/logs");
  }
  if (!o.dry_run) {
    fs::create_directories(out + "/logs");
    fs::create_directories(out + "/journals");
    fs::copy_file(o.scenario, out + "/scenario.yaml", fs::copy_options::overwrite_existing);
  }
  const int domain = o.domain >= 0 ? o.domain : FindFreeDomain();
  const std::string scenario_abs = fs::absolute(o.scenario).string();

  std::vector<std::string> common = {"--scenario", scenario_abs, "--domain", std::to_string(domain), "--transport",
                                     o.transport, "--vehicles", std::to_string(s.vehicles.size())};
  if (o.duration_s > 0.0) {
    common.push_back("--duration");
    common.push_back(std::to_string(o.duration_s));
  }
  if (!o.security.empty()) common.insert(common.end(), {"--security", fs::absolute(o.security).string()});
  auto with = [&](std::vector<std::string> head, const std::vector<std::string>& tail) {
    head.insert(head.end(), common.begin(), common.end());
    head.insert(head.end(), tail.begin(), tail.end());
    return head;
  };

  std::vector<int> ids;
  for (const auto& v : s.vehicles) ids.push_back(v.id);
  log << o.title << ": " << s.name << ", " << ids.size() << " agents (" << planner << "), seed " << s.seed << ", "
      << (o.realtime > 0  ? "real time x" + Num(o.realtime, 1)
          : o.pace > 0    ? "lockstep at most x" + Num(o.pace, 1)
                          : std::string("lockstep"))
      << ", DDS domain "
      << domain << ", results in " << out << "\n";

  g_stop.store(0);
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  const auto t0 = SteadyClock::now();
  auto wall = [&] { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); };
  std::vector<Child> children;
  auto start = [&](const std::string& name, const std::vector<std::string>& here) {
    const std::vector<std::string> argv = o.place ? o.place(name, here) : here;
    if (o.dry_run) {
      std::string line;
      for (const auto& a : argv) {
        std::string shown = a;
        if (a.find('\'') != std::string::npos) {
          shown = "\"";
          for (char ch : a) shown += (ch == '"' || ch == '$' || ch == '\\' || ch == '`') ? std::string("\\") + ch : std::string(1, ch);
          shown += "\"";
        } else if (a.find_first_of(" \"<>;&|*?") != std::string::npos) {
          shown = "'" + a + "'";
        }
        line += (line.empty() ? "" : " ") + shown;
      }
      log << name << ": " << line << "\n";
      return;
    }
    Child c;
    c.name = name;
    c.argv = argv;
    c.pid = Spawn(argv, out + "/logs/" + name + ".log");
    c.running = true;
    c.started = wall();
    children.push_back(c);
  };
  // How agents and field server treat the links between vehicles and to
  // shore.
  std::vector<std::string> links;
  if (o.link_loss > 0.0) links = {"--link-loss", std::to_string(o.link_loss)};
  if (o.comms_in_network) links.insert(links.end(), {"--comms-gate", "off"});
  std::vector<std::string> fs_extra = {"--out", out, "--http", o.http};
  if (!o.http_token_file.empty())
    fs_extra.insert(fs_extra.end(), {"--http-token-file", fs::absolute(o.http_token_file).string()});
  fs_extra.insert(fs_extra.end(), links.begin(), links.end());
  start("auvmap-fieldserver", with({fs_bin}, fs_extra));
  for (int id : ids) {
    std::vector<std::string> extra = {"--id", std::to_string(id), "--planner", planner, "--journal",
                                      out + "/journals/agent-" + std::to_string(id) + ".db", "--vehicles-dir", vdir};
    extra.insert(extra.end(), links.begin(), links.end());
    if (o.time_budget_ms > 0.0) {
      extra.push_back("--time-budget-ms");
      extra.push_back(std::to_string(o.time_budget_ms));
    }
    start("auvmap-agent-" + std::to_string(id), with({agent_bin}, extra));
  }
  std::vector<std::string> sim_extra = {"--vehicles-dir", vdir, "--seed", std::to_string(s.seed), "--events",
                                        out + "/events.jsonl"};
  if (o.comms_in_network) sim_extra.insert(sim_extra.end(), {"--links", out + "/links.json"});
  if (o.realtime > 0.0) {
    sim_extra.insert(sim_extra.end(), {"--mode", "realtime", "--realtime-factor", std::to_string(o.realtime)});
  } else {
    sim_extra.insert(sim_extra.end(), {"--mode", "lockstep"});
    if (o.pace > 0.0) sim_extra.insert(sim_extra.end(), {"--pace", std::to_string(o.pace)});
  }
  start("auvmap-sim", with({sim_bin}, sim_extra));
  if (o.dry_run) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    return 0;
  }
  const std::size_t sim_index = children.size() - 1;
  auto sim_child = [&]() -> Child& { return children[sim_index]; };

  std::vector<json> crashes;
  // Collects a child that ended (blocking: waits for it); false if it runs on.
  auto collect = [&](Child& c, bool blocking) {
    struct rusage ru {};
    if (wait4(c.pid, &c.status, blocking ? 0 : WNOHANG, &ru) != c.pid) return false;
    c.peak_rss_kb = std::max(c.peak_rss_kb, ru.ru_maxrss);
    c.running = false;
    c.ended = wall();
    return true;
  };
  auto running = [&](const std::string& prefix) {
    for (const auto& c : children)
      if (c.running && c.name.rfind(prefix, 0) == 0) return true;
    return false;
  };
  auto reap = [&] {
    for (auto& c : children) {
      if (!c.running || !collect(c, false) || EndedWell(c.status) || c.faulted) continue;
      log << (o.progress ? "\n" : "") << o.title << ": " << c.name << " " << Describe(c.status) << " (log: " << out
          << "/logs/" << c.name << ".log)\n";
      crashes.push_back({{"kind", "crash"}, {"process", c.name}, {"t_wall_s", c.ended}, {"status", Describe(c.status)}});
    }
  };
  auto stop = [&](const std::string& prefix, double grace_s) {
    for (auto& c : children)
      if (c.running && c.name.rfind(prefix, 0) == 0) {
        kill(c.pid, SIGTERM);
        kill(c.pid, SIGCONT);  // a paused one too
      }
    const double until = wall() + grace_s;
    while (running(prefix) && wall() < until) {
      reap();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (auto& c : children)
      if (c.running && c.name.rfind(prefix, 0) == 0) {
        log << o.title << ": " << c.name << " did not stop within " << grace_s << " s: killing it\n";
        kill(c.pid, SIGKILL);
        collect(c, true);
      }
  };

  const bool tty = o.progress && isatty(2);
  // The field server's clock and information share as last read from its
  // progress.json: the progress bar and the process faults follow them.
  double next_line = 0.0, last_share = 0.0, clock_s = 0.0;
  std::string http_url;  // the live view's address, printed once the field server has it
  auto track = [&](const std::optional<json>& p) {
    if (!p || !p->is_object()) return;
    clock_s = std::max(clock_s, p->value("clock_step", 0.0) * s.time_step_s);
    if (http_url.empty() && p->contains("http_url") && (*p)["http_url"].is_string()) {
      http_url = (*p)["http_url"].get<std::string>();
      log << (tty ? "\n" : "") << o.title << ": live view " << http_url << "\n";
    }
    last_share = p->value("information_share", last_share);
  };
  auto show = [&](bool final_line) {
    if (!o.progress) return;
    const double frac = std::clamp(clock_s / s.duration_s, 0.0, 1.0);
    const double eta = frac > 0.0 ? wall() * (1.0 - frac) / frac : NAN;
    const std::size_t width = 30, filled = static_cast<std::size_t>(std::lround(frac * static_cast<double>(width)));
    char line[256];
    std::snprintf(line, sizeof line, "[%s%s] %s / %s sim  information %5.1f%%  left %s", std::string(filled, '#').c_str(),
                  std::string(width - filled, '.').c_str(), Clock(clock_s).c_str(), Clock(s.duration_s).c_str(),
                  100.0 * last_share, Clock(eta).c_str());
    if (tty) {
      log << "\r" << line << (final_line ? "\n" : "") << std::flush;
    } else if (final_line || wall() >= next_line) {
      next_line = wall() + 10.0;
      log << o.title << ": " << line << "\n";
    }
  };

  // The mission: until the simulator ends (or Ctrl-C).
  bool interrupted = false;
  // Process faults, on the simulated clock of the field server's progress.
  struct FaultRun {
    bool fired = false, done = false;
    double due_wall = -1.0;
    std::size_t entry = 0;  // in fault_log
  };
  std::vector<FaultRun> fault_runs(o.process_faults.size());
  json fault_log = json::array();
  auto child_named = [&](const std::string& name) -> Child* {
    for (auto& c : children)
      if (c.name == name) return &c;
    return nullptr;
  };
  auto apply_faults = [&](double t) {
    for (std::size_t i = 0; i < o.process_faults.size(); ++i) {
      const ProcessFault& f = o.process_faults[i];
      FaultRun& r = fault_runs[i];
      Child* c = child_named(f.process);
      if (c == nullptr || r.done) continue;
      if (!r.fired && t >= f.at_s) {
        r.fired = true;
        r.entry = fault_log.size();
        fault_log.push_back({{"kind", f.kind}, {"process", f.process}, {"at_s", t}, {"at_wall_s", wall()}});
        log << (tty ? "\n" : "") << o.title << ": t = " << t << " s: " << f.kind << " " << f.process << "\n";
        if (!c->running) {
          fault_log[r.entry]["note"] = "was not running";
          r.done = true;
          continue;
        }
        if (f.kind == "kill") {
          c->faulted = true;
          kill(c->pid, SIGKILL);
          collect(*c, true);
        } else if (f.kind == "stop") {
          c->faulted = true;
          kill(c->pid, SIGTERM);
        } else {
          kill(c->pid, SIGSTOP);
        }
        r.due_wall = f.kind != "stop" && f.after_wall_s >= 0.0 ? wall() + f.after_wall_s : -1.0;
        r.done = r.due_wall < 0.0;
      } else if (r.fired && wall() >= r.due_wall) {
        r.done = true;
        if (f.kind == "kill") {
          c->pid = Spawn(c->argv, out + "/logs/" + c->name + ".log", true);
          c->running = true;
          c->faulted = false;
          ++c->restarts;
          fault_log[r.entry]["restarted_wall_s"] = wall();
          log << (tty ? "\n" : "") << o.title << ": " << c->name << " started again\n";
        } else {
          kill(c->pid, SIGCONT);
          fault_log[r.entry]["resumed_wall_s"] = wall();
          log << (tty ? "\n" : "") << o.title << ": " << c->name << " resumed\n";
        }
      }
    }
  };
  double next_rss = 0.0;
  // The field server's progress, read once a round for the bar, the
  // faults, the memory samples and the caller's tick.
  auto poll = [&] {
    const auto p = ReadJson(out + "/progress.json");
    track(p);
    apply_faults(clock_s);
    if (o.rss_every_wall_s > 0.0 && wall() >= next_rss) {
      next_rss = wall() + o.rss_every_wall_s;
      for (auto& c : children)
        if (c.running) c.rss_mb.emplace_back(clock_s, static_cast<double>(ResidentKb(c.pid)) / 1024.0);
    }
    show(false);
    if (o.on_tick) o.on_tick(p ? *p : json(nullptr));
  };
  while (sim_child().running) {
    if (g_stop.load() != 0) {
      interrupted = true;
      break;
    }
    reap();
    poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const double sim_wall = (sim_child().running ? wall() : sim_child().ended) - sim_child().started;
  if (interrupted) {
    log << (tty ? "\n" : "") << o.title << ": stopping on signal " << g_stop.load() << "\n";
    stop("auvmap-sim", 10.0);
    stop("auvmap-agent", 10.0);
  } else {
    // The agents gossip a few seconds more, then end by themselves (at
    // once when the simulator failed: no clock will come).
    const double until = wall() + (EndedWell(sim_child().status) ? 60.0 : 0.0);
    while (running("auvmap-agent") && wall() < until && g_stop.load() == 0) {
      reap();
      poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    interrupted = g_stop.load() != 0;
    stop("auvmap-agent", 10.0);
  }
  stop("auvmap-fieldserver", 30.0);
  reap();
  track(ReadJson(out + "/progress.json"));
  show(true);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  // summary.json: the launcher's view plus the field server's metrics.
  json summary = {{"scenario", s.name},
                  {"scenario_file", fs::absolute(o.scenario).string()},
                  {"planner", planner},
                  {"seed", s.seed},
                  {"agents", ids},
                  {"dds_domain", domain},
                  {"mode", o.realtime > 0 ? "realtime" : "lockstep"},
                  {"pace", o.pace},
                  {"http", http ? json(o.http) : json("off")},
                  {"duration_s", s.duration_s},
                  {"link_loss", o.link_loss},
                  {"security", !o.security.empty()},
                  {"wall_time_s", wall()},
                  {"interrupted", interrupted}};
  const auto metrics = ReadJson(out + "/metrics.json");
  if (metrics) {
    for (const auto& [k, v] : metrics->items())
      if (k != "scenario" && k != "dds_domain") summary[k] = v;
  } else {
    log << o.title << ": the field server left no metrics.json; the summary has the launcher's part only\n";
  }
  const double sim_t = summary.contains("sim_time_s") ? summary["sim_time_s"].get<double>() : 0.0;
  summary["sim_wall_time_s"] = sim_wall;
  summary["realtime_factor"] = sim_wall > 0 ? sim_t / sim_wall : 0.0;
  json events = crashes;
  if (std::ifstream ev(out + "/events.jsonl"); ev) {
    std::string line;
    while (std::getline(ev, line))
      if (!line.empty()) {
        try {
          events.push_back(json::parse(line));
        } catch (const json::exception&) {
        }
      }
  }
  if (metrics && metrics->contains("rejects"))
    for (const auto& [who, n] : (*metrics)["rejects"].items())
      if (n.get<std::uint64_t>() > 0) events.push_back({{"kind", "rejects"}, {"process", who}, {"count", n}});
  summary["events"] = events;
  json procs = json::array();
  for (const auto& c : children)
    procs.push_back({{"name", c.name}, {"status", Describe(c.status)}, {"ok", EndedWell(c.status)},
                     {"restarts", c.restarts}, {"peak_rss_mb", static_cast<double>(c.peak_rss_kb) / 1024.0},
                     {"rss_mb", c.rss_mb}});
  summary["processes"] = procs;
  if (!o.process_faults.empty()) summary["process_faults"] = fault_log;
  if (o.annotate) o.annotate(summary);
  {
    std::ofstream f(out + "/summary.json");
    f << summary.dump(1) << "\n";
  }
  std::string plot_script = o.plot_script;
  if (plot_script.empty()) {  // an install keeps it in share/auvmap
    std::error_code ec;
    const fs::path installed = fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "share/auvmap/auvmap_plot.py";
    if (fs::exists(installed)) plot_script = installed.string();
  }
  if (!plot_script.empty() && metrics) {
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = python + " '" + plot_script + "' '" + out + "' > '" + out + "/logs/plot.log' 2>&1";
    if (std::system(cmd.c_str()) != 0) log << o.title << ": plotting failed (see " << out << "/logs/plot.log)\n";
  }
  log << o.title << ": " << (interrupted ? "stopped" : "done") << " in " << Clock(wall()) << " wall, "
      << Num(summary["realtime_factor"], 1) << "x real time; information "
      << (summary.contains("information") ? Num(summary["information"]["final_share"].is_number()
                                                     ? json(100.0 * summary["information"]["final_share"].get<double>())
                                                     : json(nullptr),
                                                 1)
                                          : "-")
      << "% of the best attainable, RMSE " << (summary.contains("rmse") ? Num(summary["rmse"]["final"], 4) : "-")
      << "; " << out << "/summary.json\n";
  if (summary_out) *summary_out = summary;
  if (interrupted) return 130;
  for (const auto& c : children)
    if (!EndedWell(c.status)) return 1;
  return metrics ? 0 : 1;
}

std::string SummaryTable(const std::vector<json>& rows) {
  std::ostringstream t;
  t << "| |";
  for (const auto& r : rows) t << " " << r["planner"].get<std::string>() << " (seed " << r["seed"] << ") |";
  t << "\n|---|";
  for (std::size_t i = 0; i < rows.size(); ++i) t << "---:|";
  t << "\n";
  auto row = [&](const std::string& name, const std::function<std::string(const json&)>& cell) {
    t << "| " << name << " |";
    for (const auto& r : rows) t << " " << cell(r) << " |";
    t << "\n";
  };
  for (const SummaryMetric& m : SummaryMetrics(kReportTimes))
    row(m.name, [&](const json& r) { return Cell(m.get(r), m.digits, m.missing); });
  row("wall time, s", [&](const json& r) { return Cell(Field("wall_time_s", nullptr)(r), 1); });
  row("measurements taken", [&](const json& r) { return Cell(Field("measurements", "taken_total")(r), 0); });
  row("planner solve median / p99, ms", [&](const json& r) {
    if (!r.contains("planner_solve_ms") || r["planner_solve_ms"].value("per_agent", json::object()).empty())
      return std::string("-");  // no solver (the lawnmower)
    return Num(r["planner_solve_ms"]["median"], 1) + " / " + Num(r["planner_solve_ms"]["p99"], 1);
  });
  return t.str();
}

int RunCompare(const CompareOptions& o, std::ostream& log) {
  if (o.planners.empty()) throw InputError("--planners: must name at least one of nmpc, lawnmower");
  for (const auto& p : o.planners)
    ParsePlannerKind("--planners", p);
  const Scenario s = LoadScenario(o.base.scenario);  // fails before any run
  const std::string out = o.base.out.empty() ? "results/compare-" + s.name : o.base.out;
  fs::create_directories(out);
  std::map<std::string, std::vector<json>> by_planner;
  int worst = 0;
  for (const auto& planner : o.planners)
    for (long long seed : o.seeds) {
      RunOptions r = o.base;
      r.planner = planner;
      r.seed = seed;
      r.out = out + "/" + s.name + "-" + planner + "-" + std::to_string(seed);
      r.overwrite = true;
      json summary;
      const int rc = RunMission(r, log, &summary);
      if (rc == 130) return rc;
      worst = std::max(worst, rc);
      by_planner[planner].push_back(summary);
    }
  // Mean and standard deviation over the seeds (sample sd, n - 1).
  auto stats = [](const std::vector<double>& v) -> json {
    if (v.empty()) return {{"mean", nullptr}, {"sd", nullptr}, {"n", 0}};
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double q = 0;
    for (double x : v) q += (x - m) * (x - m);
    const double sd = v.size() > 1 ? std::sqrt(q / static_cast<double>(v.size() - 1)) : 0.0;
    return {{"mean", m}, {"sd", sd}, {"n", v.size()}};
  };
  json table = json::object();
  std::ostringstream md;
  md << "| metric (mean +- sd over seeds " << o.seeds.front() << ".." << o.seeds.back() << ") |";
  for (const auto& p : o.planners) md << " " << p << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < o.planners.size(); ++i) md << "---:|";
  md << "\n";
  for (const SummaryMetric& metric : SummaryMetrics(o.fixed_times_s.empty() ? kReportTimes : o.fixed_times_s)) {
    md << "| " << metric.name << " |";
    for (const auto& p : o.planners) {
      std::vector<double> v;
      for (const auto& r : by_planner[p])
        if (auto x = metric.get(r)) v.push_back(*x);
      const json st = stats(v);
      table[p][metric.name] = st;
      if (st["n"].get<std::size_t>() == 0) {
        md << " never |";
        continue;
      }
      char b[96];
      std::snprintf(b, sizeof b, " %.3g +- %.2g", st["mean"].get<double>(), st["sd"].get<double>());
      md << b;
      if (st["n"].get<std::size_t>() < o.seeds.size()) md << " (" << st["n"].get<std::size_t>() << " of " << o.seeds.size() << ")";
      md << " |";
    }
    md << "\n";
  }
  json doc = {{"scenario", s.name}, {"planners", o.planners}, {"seeds", o.seeds}, {"metrics", table}};
  std::ofstream(out + "/compare.json") << doc.dump(1) << "\n";
  std::ofstream(out + "/compare.md") << md.str();
  log << "\n" << md.str() << "\nauvmap compare: " << out << "/compare.md, " << out << "/compare.json\n";
  return worst;
}

}  // namespace auvmap::tools
