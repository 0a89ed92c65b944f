#pragma once
/// \file
/// SimVehicle: the `sim` vehicle driver, a vehicle of auvmap-sim over its
/// DDS topics on the agent's participant. In: the clock, the navigation
/// and the samples (the core keeps its own vehicle's). Out: the step's command, fin angles and rpm on auvmap/actuators
/// or heading, depth and speed on auvmap/setpoints. The simulator has no
/// frontseat here: the arrivals carry no frontseat status.
///
/// Thread safety: none; the agent's loop owns it.

#include <cstdint>
#include <string>
#include <vector>

#include "auvmap/agent/vehicle_driver.hpp"
#include "auvmap/dds/participant.hpp"

namespace auvmap::agent::dds {

class SimVehicle : public VehicleDriver {
 public:
  /// \pre the participant outlives the driver.
  SimVehicle(auvmap::dds::Participant& participant, std::uint16_t id);

  std::string Describe() const override;
  void Wait(double timeout_s, bool nav_due) override;
  VehicleArrivals Collect(double now_s) override;
  void Send(const StepActions& a, double now_s, bool ok, const std::string& state) override;
  std::vector<std::string> Figures() const override;

 private:
  std::uint16_t id_;
  auvmap::dds::Reader<::auvmap::Clock> clock_r_;
  auvmap::dds::Reader<::auvmap::NavEstimate> nav_r_;
  auvmap::dds::Reader<::auvmap::SensorSample> sample_r_;
  auvmap::dds::Writer<::auvmap::ActuatorCommand> cmd_w_;
  auvmap::dds::Writer<::auvmap::SetpointCommand> setpoint_w_;
  std::uint64_t commands_ = 0, setpoints_ = 0;
};

}  // namespace auvmap::agent::dds
