#pragma once
// The agent's vehicle driver, from the scenario's backseat entry and the
// command line's overrides: which driver, which command mode, where the
// frontseat is. Part of auvmap-agent's wiring.
#include <memory>
#include <string>

#include "auvmap/agent/agent_step.hpp"
#include "auvmap/agent/dds/agent_port.hpp"
#include "auvmap/agent/vehicle_driver.hpp"

namespace auvmap::agent::app {

struct VehicleOptions {
  std::string driver;   ///< sim | huxley; empty: the scenario's
  std::string command;  ///< actuators | setpoints; empty: the scenario's
  std::string huxley;   ///< HOST:PORT; empty: the scenario's
  std::string gpsd;     ///< HOST:PORT; empty: the scenario's (none)
  std::string ctd_port;  ///< the payload CTD's serial device; empty: the scenario's (none)
  int ctd_baud = 0;      ///< 0: the scenario's
};

/// The driver for vehicle `me`; sets the step's command mode and setpoint
/// limits. \throws InputError naming the option, the value and the rule.
std::unique_ptr<VehicleDriver> OpenVehicle(const VehicleOptions& o, const Scenario& s, const VehicleConfig& me,
                                           const VehicleParams& params, dds::AgentPort& port,
                                           std::uint64_t last_sample_seq, AgentStepConfig& step);

}  // namespace auvmap::agent::app
