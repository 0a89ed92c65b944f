#pragma once
/// \file
/// What every auvmap process's main() does the same way: a named stderr
/// logger at the requested level, SIGINT and SIGTERM turned into a stop
/// request the main loop polls, and exit statuses by kind of failure:
/// 2 for bad input (InputError: configuration, command line), 1 for any
/// other error, else the body's own status. Header-only; the processes
/// link spdlog.

#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::process {

/// The signal that asked the process to stop, or 0.
inline std::atomic<int>& StopSignal() {
  static std::atomic<int> signal{0};
  return signal;
}
inline bool StopRequested() { return StopSignal().load() != 0; }

/// \throws InputError unless 0 <= domain <= 232 (the DDS port mapping's range).
inline void CheckDomain(int domain) {
  if (domain < 0 || domain > 232) throw InputError("--domain = " + std::to_string(domain) + ": must be in [0, 232]");
}

/// The vehicle files' directory: the option, else vehicles/ beside the
/// scenario's folder (the layout of the repository and of an install).
inline std::string VehiclesDir(const Scenario& s, const std::string& option) {
  return option.empty() ? s.source_dir + "/../vehicles" : option;
}

/// The command-line options every process of a mission takes alike.
struct MissionOptions {
  std::string scenario, transport = "default", log_level = "info";
  int domain = 0;
  int vehicles = 0;         ///< the scenario's first N vehicles (0: all)
  double duration_s = 0.0;  ///< overrides the scenario's when > 0
  std::string security;     ///< DDS Security: the directory `auvmap certs` wrote (empty: off)

  /// The scenario as every process of the mission must see it: the file,
  /// its first `vehicles`, the duration overridden. \throws InputError.
  Scenario LoadScenario() const {
    Scenario s = auvmap::LoadScenario(scenario);
    KeepFirstVehicles(s, vehicles);
    if (duration_s > 0.0) s.duration_s = duration_s;
    s.ValidateOrThrow();
    return s;
  }
};

/// Declares the MissionOptions on a CLI11 app (a template, so this header
/// does not need CLI11 itself).
template <typename App>
void AddMissionOptions(App& app, MissionOptions& o) {
  app.add_option("--scenario", o.scenario, "scenario YAML file")->required();
  app.add_option("--vehicles", o.vehicles, "the fleet is the scenario's first N vehicles (0: all)");
  app.add_option("--duration", o.duration_s, "overrides the scenario's duration_s");
  app.add_option("--domain", o.domain, "DDS domain id");
  app.add_option("--transport", o.transport, "default | localhost (every packet stays on this host)");
  app.add_option("--log-level", o.log_level, "trace | debug | info | warn | error");
  app.add_option("--security", o.security, "DDS Security on, with the files `auvmap certs` wrote in this directory");
}

/// How a process on the links between vehicles and to shore (an agent,
/// the field server) treats them in a test:
/// - `--link-loss SHARE`: Fast DDS's test transport drops that share of
///   its gossip datagrams (with --transport localhost);
/// - `--comms-gate on|off`: whether the scenario's comms model gates what
///   it takes (on, single-host runs) or the network applies it (off).
struct LinkOptions {
  double link_loss = 0.0;
  std::string comms_gate = "on";
};

template <typename App>
void AddLinkOptions(App& app, LinkOptions& o) {
  app.add_option("--link-loss", o.link_loss,
                 "drop this share [0, 1) of the gossip datagrams sent (needs --transport localhost)");
  app.add_option("--comms-gate", o.comms_gate,
                 "on: the scenario's comms model loses what this process receives (single host); off: the network does")
      ->check([](const std::string& v) { return v == "on" || v == "off" ? std::string() : "must be on or off"; });
}

/// Logs a rejected input: the first 20 in full, then every hundredth (a
/// flood of bad messages must not drown the log). The caller counts them.
inline void LogReject(const std::string& what) {
  static std::uint64_t n = 0;
  ++n;
  if (n <= 20 || n % 100 == 0) spdlog::warn("rejected: {}", what);
}

template <typename Body>
int Run(const std::string& name, const std::string& log_level, Body&& body) {
  spdlog::set_default_logger(spdlog::stderr_color_mt(name));
  spdlog::set_level(spdlog::level::from_str(log_level));
  std::signal(SIGINT, [](int s) { StopSignal().store(s); });
  std::signal(SIGTERM, [](int s) { StopSignal().store(s); });
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 1;
  }
}

}  // namespace auvmap::process
