#pragma once
/// \file
/// VehicleDriver: how an agent reaches its vehicle, behind one interface.
/// A driver collects what the vehicle said (VehicleArrivals: the clock,
/// navigation, samples, the frontseat's state) and carries out a step's
/// command, in actuator or setpoint mode. Drivers: sim (the simulator's
/// DDS topics, agent/dds) and huxley (Bluefin's payload interface over
/// TCP, agent/vehicle). The agent's loop and core do not know which one
/// runs.
///
/// Thread safety: none; the agent's loop owns its driver.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/agent/agent_step.hpp"

namespace auvmap::agent {

/// What the vehicle said since the last Collect.
struct VehicleArrivals {
  std::vector<std::uint64_t> clock_steps;
  std::vector<NavMessage> navs;
  std::vector<OwnSample> samples;
  std::optional<FrontseatStatus> frontseat;
  std::vector<std::string> rejects;
  std::vector<LogEvent> events;
};

class VehicleDriver {
 public:
  virtual ~VehicleDriver() = default;
  /// One line for the log: the driver and where it talks.
  virtual std::string Describe() const = 0;
  /// Waits at most timeout_s for the vehicle; nav_due: the step's command
  /// waits for its navigation.
  virtual void Wait(double timeout_s, bool nav_due) = 0;
  /// What the vehicle said since the last call, at wall time now_s.
  virtual VehicleArrivals Collect(double now_s) = 0;
  /// Carries out the step's command (none: the driver's own upkeep, such
  /// as a heartbeat, still goes). `ok` and `state`: the agent's health and
  /// status line, for a frontseat that watches its backseat.
  virtual void Send(const StepActions& a, double now_s, bool ok, const std::string& state) = 0;
  /// The link's figures for the closing log.
  virtual std::vector<std::string> Figures() const = 0;
};

/// Moves what the vehicle said into the step's arrivals; returns its log
/// events.
std::vector<LogEvent> Merge(VehicleArrivals&& from, Arrivals& into);

}  // namespace auvmap::agent
