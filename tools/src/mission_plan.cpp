#include "mission_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"
#include "auvmap/common/host_port.hpp"
#include "auvmap/common/process.hpp"

namespace auvmap::tools {
namespace {

using nlohmann::json;
using internal::FormatNumber;

void Require(bool ok, const std::string& option, double value, const std::string& rule) {
  if (!ok) throw InputError(option + " = " + FormatNumber(value) + ": " + rule);
}

void CheckFaults(const RunOptions& o, const Scenario& s) {
  for (std::size_t i = 0; i < o.process_faults.size(); ++i) {
    const ProcessFault& f = o.process_faults[i];
    const std::string where = "process fault " + std::to_string(i + 1) + ": ";
    if (const auto bad = CheckProcessFault(f)) {
      const std::string value =
          bad->field == "kind" ? f.kind : FormatNumber(bad->field == "at_s" ? f.at_s : f.after_wall_s);
      throw InputError(where + bad->field + " = " + value + ": " + bad->rule);
    }
    bool known = f.process == "auvmap-fieldserver" && f.kind != "leave";
    for (const auto& v : s.vehicles) known = known || f.process == "auvmap-agent-" + std::to_string(v.id);
    if (!known)
      throw InputError(where + "process = " + f.process +
                       (f.kind == "leave" ? ": must be an agent of the fleet (a vehicle leaves)"
                                          : ": must be the field server or an agent of the fleet"));
  }
}

/// What every process of the mission is told alike.
std::vector<std::string> CommonArgs(const RunOptions& o, const Scenario& s, const MissionPaths& p) {
  std::vector<std::string> a = {"--scenario", p.scenario, "--domain", std::to_string(p.domain), "--transport",
                                o.transport, "--vehicles", std::to_string(s.vehicles.size())};
  if (o.duration_s > 0.0) a.insert(a.end(), {"--duration", std::to_string(o.duration_s)});
  if (!p.security.empty()) a.insert(a.end(), {"--security", p.security});
  return a;
}

/// How agents and field server treat the links between vehicles and to shore.
std::vector<std::string> LinkArgs(const RunOptions& o) {
  std::vector<std::string> a;
  if (o.link_loss > 0.0) a = {"--link-loss", std::to_string(o.link_loss)};
  if (o.comms_in_network) a.insert(a.end(), {"--comms-gate", "off"});
  return a;
}

/// --frontseat's port, vehicle i's frontseat on it + i: its own (nullopt
/// when not a port), else 20000 + 64 x domain.
std::optional<int> FrontseatBasePort(const RunOptions& o, int domain) {
  const std::size_t colon = o.frontseat.find(':');
  if (colon == std::string::npos) return 20000 + 64 * domain;
  return ParsePortNumber(o.frontseat.substr(colon + 1));
}

/// The vehicle link's rules: the command mode, the frontseat emulator.
void CheckVehicleLink(const RunOptions& o, const Scenario& s) {
  if (!o.command_mode.empty() && o.command_mode != "actuators" && o.command_mode != "setpoints")
    throw InputError("--command-mode = " + o.command_mode + ": must be actuators or setpoints");
  if (o.frontseat.empty()) {
    if (!o.frontseat_faults.empty())
      throw InputError("--frontseat-faults = " + o.frontseat_faults.front() + ": needs --frontseat huxley");
    return;
  }
  const std::optional<int> port = FrontseatBasePort(o, 0);
  const bool port_ok = port && *port + static_cast<int>(s.vehicles.size()) <= 65536;
  if (o.frontseat.substr(0, o.frontseat.find(':')) != "huxley" || !port_ok)
    throw InputError("--frontseat = " + o.frontseat + ": must be huxley or huxley:PORT (vehicle i on PORT + i, within 65535)");
  if (o.command_mode == "actuators")
    throw InputError("--command-mode = actuators: a frontseat takes setpoints only (--frontseat " + o.frontseat + ")");
  Require(o.realtime > 0.0, "--realtime", o.realtime, "must be > 0 with --frontseat (a frontseat keeps its own time)");
  if (!s.geodetic_origin)
    throw InputError("--frontseat = " + o.frontseat + ": scenario " + s.name +
                     " has no geodetic_origin (latitude and longitude go on the wire)");
}

std::vector<std::string> Join(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// In lockstep a solve ends by its iterations alone unless asked otherwise,
// so the mission's outcome depends on its seed, not on the machine's load.
std::string SolveLimitOf(const RunOptions& o) {
  if (!o.solve_limit.empty()) return o.solve_limit;
  return o.realtime > 0.0 ? "wall" : "iterations";
}

}  // namespace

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

ProcessFault ParseLeave(const std::string& text) {
  const auto at = text.find('@');
  std::size_t used_id = 0, used_t = 0;
  try {
    if (at == std::string::npos) throw std::invalid_argument(text);
    const std::string id = text.substr(0, at), t = text.substr(at + 1);
    const int vehicle = std::stoi(id, &used_id);
    const double at_s = std::stod(t, &used_t);
    if (used_id != id.size() || used_t != t.size() || vehicle < 1 || !(at_s >= 0.0) || !std::isfinite(at_s))
      throw std::invalid_argument(text);
    return ProcessFault{"leave", "auvmap-agent-" + std::to_string(vehicle), at_s, -1.0};
  } catch (const std::logic_error&) {
    throw InputError("--leave = " + text + ": must be VEHICLE@SECONDS, e.g. 3@40 (vehicle 3 leaves at 40 s of mission time)");
  }
}

std::optional<FaultProblem> CheckProcessFault(const ProcessFault& f) {
  if (f.kind != "kill" && f.kind != "stop" && f.kind != "pause" && f.kind != "leave")
    return FaultProblem{"kind", "must be kill, stop, pause or leave"};
  if (!(std::isfinite(f.at_s) && f.at_s >= 0.0)) return FaultProblem{"at_s", "must be a simulated time >= 0"};
  if (f.kind == "pause" && !(std::isfinite(f.after_wall_s) && f.after_wall_s > 0.0))
    return FaultProblem{"after_wall_s", "a pause must end: must be > 0 wall seconds"};
  return std::nullopt;
}

Scenario MissionScenario(Scenario s, const RunOptions& o) {
  KeepFirstVehicles(s, o.agents);
  if (o.seed >= 0) s.seed = static_cast<std::uint64_t>(o.seed);
  Require(o.duration_s >= 0.0 && std::isfinite(o.duration_s), "--duration", o.duration_s, "must be finite and >= 0");
  if (o.duration_s > 0.0) s.duration_s = o.duration_s;
  s.ValidateOrThrow();
  return s;
}

void CheckRunOptions(const RunOptions& o, const Scenario& s) {
  MissionPlanner(o, s);
  Require(o.realtime >= 0.0 && o.realtime <= 10000.0, "--realtime", o.realtime, "must be in [0, 10000] (0: lockstep)");
  Require(o.pace >= 0.0 && o.pace <= 10000.0, "--pace", o.pace, "must be in [0, 10000] (0: as fast as the agents)");
  Require(!(o.pace > 0.0 && o.realtime > 0.0), "--pace", o.pace, "paces a lockstep run; it cannot go with --realtime");
  if (!o.solve_limit.empty() && o.solve_limit != "wall" && o.solve_limit != "iterations")
    throw InputError("--solve-limit = " + o.solve_limit + ": must be wall or iterations");
  if (o.domain != -1) process::CheckDomain(o.domain);
  if (o.transport != "default" && o.transport != "localhost")
    throw InputError("--transport = " + o.transport + ": must be default or localhost");
  Require(o.link_loss >= 0.0 && o.link_loss < 1.0, "--link-loss", o.link_loss, "must be in [0, 1)");
  Require(!(o.link_loss > 0.0 && o.transport != "localhost"), "--link-loss", o.link_loss,
          "needs --transport localhost (on several hosts, a fleet file's faults inject loss)");
  Require(!(o.link_loss > 0.0 && !o.security.empty()), "--link-loss", o.link_loss,
          "needs security off (the loss gate reads the RTPS submessages, which security encrypts)");
  CheckFaults(o, s);
  CheckVehicleLink(o, s);
}

PlannerKind MissionPlanner(const RunOptions& o, const Scenario& s) {
  return o.planner.empty() ? s.planner.kind : ParsePlannerKind("--planner", o.planner);
}

std::string ResultsDir(const RunOptions& o, const Scenario& s, PlannerKind planner) {
  return o.out.empty() ? "results/" + s.name + "-" + ToString(planner) + "-" + std::to_string(s.seed) : o.out;
}

std::vector<ProcessLine> MissionProcesses(const RunOptions& o, const Scenario& s, PlannerKind planner,
                                          const MissionPaths& p) {
  const std::vector<std::string> common = CommonArgs(o, s, p), links = LinkArgs(o);
  std::vector<ProcessLine> out;
  std::vector<std::string> fs = {"--out", p.out, "--http", o.http};
  for (const auto& [flag, file] : {std::pair<const char*, const std::string&>{"--http-token-file", p.http.token},
                                   {"--http-viewer-token-file", p.http.viewer_token},
                                   {"--http-cert", p.http.cert},
                                   {"--http-key", p.http.key}})
    if (!file.empty()) fs.insert(fs.end(), {flag, file});
  out.push_back({"auvmap-fieldserver", Join({{p.fieldserver_bin}, common, fs, links})});
  for (const auto& v : s.vehicles) {
    const std::string id = std::to_string(v.id);
    std::vector<std::string> agent = {"--id", id, "--planner", ToString(planner), "--journal",
                                      p.out + "/journals/agent-" + id + ".db", "--vehicles-dir", p.vehicles_dir};
    agent.insert(agent.end(), links.begin(), links.end());
    if (o.time_budget_ms > 0.0) agent.insert(agent.end(), {"--time-budget-ms", std::to_string(o.time_budget_ms)});
    agent.insert(agent.end(), {"--solve-limit", SolveLimitOf(o)});
    if (o.realtime <= 0.0) agent.push_back("--lockstep");
    if (!o.command_mode.empty()) agent.insert(agent.end(), {"--command-mode", o.command_mode});
    if (!o.frontseat.empty()) {
      const int port = *FrontseatBasePort(o, p.domain) + static_cast<int>(&v - s.vehicles.data());
      agent.insert(agent.end(), {"--vehicle-driver", "huxley", "--huxley", "127.0.0.1:" + std::to_string(port)});
    }
    for (const auto& f : o.process_faults)  // the vehicle leaves by itself, on the simulated clock
      if (f.kind == "leave" && f.process == "auvmap-agent-" + id)
        agent.insert(agent.end(), {"--leave-at-s", internal::FormatNumber(f.at_s)});
    out.push_back({"auvmap-agent-" + id, Join({{p.agent_bin}, common, agent})});
  }
  std::vector<std::string> sim = {"--vehicles-dir", p.vehicles_dir, "--seed", std::to_string(s.seed), "--events",
                                  p.out + "/events.jsonl"};
  if (o.comms_in_network) sim.insert(sim.end(), {"--links", p.out + "/links.json"});
  if (!o.ip_vehicles.empty()) sim.insert(sim.end(), {"--ip-vehicles", o.ip_vehicles});
  if (!o.frontseat.empty()) {
    sim.insert(sim.end(), {"--frontseat", "huxley:" + std::to_string(*FrontseatBasePort(o, p.domain))});
    for (const auto& f : o.frontseat_faults) sim.insert(sim.end(), {"--frontseat-faults", f});
  }
  if (o.realtime > 0.0) {
    sim.insert(sim.end(), {"--mode", "realtime", "--realtime-factor", std::to_string(o.realtime)});
  } else {
    sim.insert(sim.end(), {"--mode", "lockstep"});
    if (o.pace > 0.0) sim.insert(sim.end(), {"--pace", std::to_string(o.pace)});
    // The agents' vehicles and the field server take the clock.
    sim.insert(sim.end(), {"--wait-readers", std::to_string(s.vehicles.size() + 1)});
    // Each agent's plan waits for the fleet's step before (up to its 3 s
    // lease for a silent peer): the simulator waits longer than that for a
    // step's commands before it holds a vehicle's last one.
    sim.insert(sim.end(), {"--step-timeout-ms", "5000"});
  }
  out.push_back({"auvmap-sim", Join({{p.sim_bin}, common, sim})});
  return out;
}

std::string ShellLine(const std::vector<std::string>& argv) {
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
  return line;
}

FaultSchedule::FaultSchedule(std::vector<ProcessFault> faults) {
  for (auto& f : faults) {
    if (f.kind == "leave") {  // carried by the agent itself (--leave-at-s), exact to the step
      log_.push_back({{"kind", f.kind}, {"process", f.process}, {"at_s", f.at_s}, {"note", "the agent leaves by itself"}});
      continue;
    }
    faults_.push_back(std::move(f));
  }
  state_.resize(faults_.size());
}

std::vector<FaultAction> FaultSchedule::Step(std::size_t i, double clock_s, double wall_s, bool is_running) {
  const ProcessFault& f = faults_[i];
  State& r = state_[i];
  if (r.done) return {};
  if (!r.fired) {
    if (clock_s < f.at_s) return {};
    r.fired = true;
    r.entry = log_.size();
    log_.push_back({{"kind", f.kind}, {"process", f.process}, {"at_s", clock_s}, {"at_wall_s", wall_s}});
    if (!is_running) {
      log_[r.entry]["note"] = "was not running";
      r.done = true;
      return {};
    }
    r.due_wall_s = f.kind != "stop" && f.after_wall_s >= 0.0 ? wall_s + f.after_wall_s : -1.0;
    r.done = r.due_wall_s < 0.0;
    const auto kind = f.kind == "kill"   ? FaultAction::Kind::kKill
                      : f.kind == "stop" ? FaultAction::Kind::kStop
                                         : FaultAction::Kind::kPause;
    return {FaultAction{kind, f.process}};
  }
  if (wall_s < r.due_wall_s) return {};
  r.done = true;
  const bool restart = f.kind == "kill";
  log_[r.entry][restart ? "restarted_wall_s" : "resumed_wall_s"] = wall_s;
  return {FaultAction{restart ? FaultAction::Kind::kRestart : FaultAction::Kind::kResume, f.process}};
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

std::string Num(const json& v, int digits) {
  if (!v.is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v.get<double>());
  return b;
}

std::string ProgressLine(double clock_s, double duration_s, double share, double wall_s) {
  const double frac = std::clamp(clock_s / duration_s, 0.0, 1.0);
  const double eta = frac > 0.0 ? wall_s * (1.0 - frac) / frac : NAN;
  const std::size_t width = 30, filled = static_cast<std::size_t>(std::lround(frac * static_cast<double>(width)));
  char line[256];
  std::snprintf(line, sizeof line, "[%s%s] %s / %s sim  information %5.1f%%  left %s", std::string(filled, '#').c_str(),
                std::string(width - filled, '.').c_str(), Clock(clock_s).c_str(), Clock(duration_s).c_str(),
                100.0 * share, Clock(eta).c_str());
  return line;
}

json AssembleSummary(const SummaryParts& p) {
  const RunOptions& o = *p.options;
  const Scenario& s = *p.scenario;
  json summary = {{"scenario", s.name},
                  {"scenario_file", p.scenario_file},
                  {"planner", p.planner},
                  {"seed", s.seed},
                  {"agents", p.agents},
                  {"dds_domain", p.domain},
                  {"mode", o.realtime > 0 ? "realtime" : "lockstep"},
                  {"pace", o.pace},
                  {"solve_limit", SolveLimitOf(o)},
                  {"http", p.http ? json(o.http) : json("off")},
                  {"duration_s", s.duration_s},
                  {"link_loss", o.link_loss},
                  {"command_mode", o.command_mode.empty() ? (o.frontseat.empty() ? "scenario" : "setpoints") : o.command_mode},
                  {"frontseat", o.frontseat.empty() ? "off" : o.frontseat},
                  {"security", !o.security.empty()},
                  {"wall_time_s", p.wall_s},
                  {"interrupted", p.interrupted}};
  if (p.metrics)
    for (const auto& [k, v] : p.metrics->items())
      if (k != "scenario" && k != "dds_domain") summary[k] = v;
  const double sim_t = summary.contains("sim_time_s") ? summary["sim_time_s"].get<double>() : 0.0;
  summary["sim_wall_time_s"] = p.sim_wall_s;
  summary["realtime_factor"] = p.sim_wall_s > 0 ? sim_t / p.sim_wall_s : 0.0;
  json events = p.crashes;
  for (const auto& line : p.event_lines) {
    if (line.empty()) continue;
    const json e = json::parse(line, nullptr, false);
    if (!e.is_discarded()) events.push_back(e);
  }
  if (p.metrics && p.metrics->contains("rejects"))
    for (const auto& [who, n] : (*p.metrics)["rejects"].items())
      if (n.is_number() && n.get<double>() > 0)
        events.push_back({{"kind", "rejects"}, {"process", who}, {"count", n}});
  summary["events"] = events;
  json procs = json::array();
  for (const auto& c : p.processes)
    procs.push_back({{"name", c.name}, {"status", c.status}, {"ok", c.ok}, {"restarts", c.restarts},
                     {"peak_rss_mb", c.peak_rss_mb}, {"rss_mb", c.rss_mb}, {"cpu_s", c.cpu_s}});
  summary["processes"] = procs;
  if (p.fault_log) summary["process_faults"] = *p.fault_log;
  return summary;
}

}  // namespace auvmap::tools
