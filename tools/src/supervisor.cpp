#include "supervisor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace auvmap::tools {
namespace {

std::atomic<int> g_stop{0};
struct sigaction g_old_int {}, g_old_term {};

void OnSignal(int s) { g_stop.store(s); }

// VmRSS of a running process, in kB (0 when it cannot be read).
long ResidentKb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

// Starts argv[0] with stdout and stderr into the log file, in a process
// group of its own (a terminal's Ctrl-C reaches the launcher, which stops
// the children in order), and ended by SIGTERM if the launcher dies.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& log_path, bool append) {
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

}  // namespace

StopOnSignal::StopOnSignal() {
  g_stop.store(0);
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopOnSignal::~StopOnSignal() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int StopOnSignal::signal() { return g_stop.load(); }

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "ended";
}

bool EndedWell(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

Supervisor::Supervisor(std::string logs_dir, std::ostream& log, std::string title, bool tty)
    : logs_dir_(std::move(logs_dir)), log_(log), title_(std::move(title)), tty_(tty), t0_(std::chrono::steady_clock::now()) {}

double Supervisor::wall() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void Supervisor::Start(const std::string& name, const std::vector<std::string>& argv) {
  Child c;
  c.name = name;
  c.argv = argv;
  c.pid = Spawn(argv, logs_dir_ + "/" + name + ".log", false);
  c.running = true;
  c.started = wall();
  children_.push_back(c);
}

Child* Supervisor::Find(const std::string& name) {
  for (auto& c : children_)
    if (c.name == name) return &c;
  return nullptr;
}

bool Supervisor::Running(const std::string& prefix) const {
  for (const auto& c : children_)
    if (c.running && c.name.rfind(prefix, 0) == 0) return true;
  return false;
}

bool Supervisor::Collect(Child& c, bool blocking) {
  struct rusage ru {};
  if (wait4(c.pid, &c.status, blocking ? 0 : WNOHANG, &ru) != c.pid) return false;
  c.peak_rss_kb = std::max(c.peak_rss_kb, ru.ru_maxrss);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  c.cpu_s += seconds(ru.ru_utime) + seconds(ru.ru_stime);
  c.running = false;
  c.ended = wall();
  return true;
}

nlohmann::json Supervisor::Reap() {
  nlohmann::json crashes = nlohmann::json::array();
  for (auto& c : children_) {
    if (!c.running || !Collect(c, false) || EndedWell(c.status) || c.faulted) continue;
    log_ << (tty_ ? "\n" : "") << title_ << ": " << c.name << " " << DescribeStatus(c.status) << " (log: " << logs_dir_
         << "/" << c.name << ".log)\n";
    crashes.push_back({{"kind", "crash"}, {"process", c.name}, {"t_wall_s", c.ended}, {"status", DescribeStatus(c.status)}});
  }
  return crashes;
}

nlohmann::json Supervisor::Stop(const std::string& prefix, double grace_s) {
  nlohmann::json crashes = nlohmann::json::array();
  for (auto& c : children_)
    if (c.running && c.name.rfind(prefix, 0) == 0) {
      kill(c.pid, SIGTERM);
      kill(c.pid, SIGCONT);  // a paused one too
    }
  const double until = wall() + grace_s;
  while (Running(prefix) && wall() < until) {
    for (auto& e : Reap()) crashes.push_back(e);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& c : children_)
    if (c.running && c.name.rfind(prefix, 0) == 0) {
      log_ << title_ << ": " << c.name << " did not stop within " << grace_s << " s: killing it\n";
      kill(c.pid, SIGKILL);
      Collect(c, true);
    }
  return crashes;
}

void Supervisor::Apply(const FaultAction& a) {
  Child* c = Find(a.process);
  if (c == nullptr) return;
  switch (a.kind) {
    case FaultAction::Kind::kKill:
      c->faulted = true;
      kill(c->pid, SIGKILL);
      Collect(*c, true);
      break;
    case FaultAction::Kind::kStop:
      c->faulted = true;
      kill(c->pid, SIGTERM);
      break;
    case FaultAction::Kind::kPause:
      kill(c->pid, SIGSTOP);
      break;
    case FaultAction::Kind::kRestart:
      c->pid = Spawn(c->argv, logs_dir_ + "/" + c->name + ".log", true);
      c->running = true;
      c->faulted = false;
      ++c->restarts;
      log_ << (tty_ ? "\n" : "") << title_ << ": " << c->name << " started again\n";
      break;
    case FaultAction::Kind::kResume:
      kill(c->pid, SIGCONT);
      log_ << (tty_ ? "\n" : "") << title_ << ": " << c->name << " resumed\n";
      break;
  }
}

void Supervisor::SampleMemory(double clock_s) {
  for (auto& c : children_)
    if (c.running) c.rss_mb.emplace_back(clock_s, static_cast<double>(ResidentKb(c.pid)) / 1024.0);
}

std::vector<ProcessReport> Supervisor::Reports() const {
  std::vector<ProcessReport> out;
  for (const auto& c : children_)
    out.push_back({c.name, DescribeStatus(c.status), EndedWell(c.status), c.restarts,
                   static_cast<double>(c.peak_rss_kb) / 1024.0, c.rss_mb, c.cpu_s});
  return out;
}

}  // namespace auvmap::tools
