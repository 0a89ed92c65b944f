#include "auvmap/agent/dds/sim_vehicle.hpp"

#include "auvmap/agent/dds/agent_port.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::agent::dds {

SimVehicle::SimVehicle(auvmap::dds::Participant& participant, std::uint16_t id)
    : id_(id),
      clock_r_(participant.MakeReader<::auvmap::Clock>()),
      nav_r_(participant.MakeReader<::auvmap::NavEstimate>(auvmap::dds::VehiclePartition(id))),
      sample_r_(participant.MakeReader<::auvmap::SensorSample>(auvmap::dds::VehiclePartition(id))),
      cmd_w_(participant.MakeWriter<::auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(id))),
      setpoint_w_(participant.MakeWriter<::auvmap::SetpointCommand>(auvmap::dds::VehiclePartition(id))) {}

std::string SimVehicle::Describe() const { return "sim (auvmap-sim's topics)"; }

void SimVehicle::Wait(double timeout_s, bool nav_due) {
  // The simulator writes the navigation just after the clock: waiting on
  // the clock alone would sleep out the timeout.
  if (nav_due)
    nav_r_.Wait(timeout_s);
  else
    clock_r_.Wait(timeout_s);
}

VehicleArrivals SimVehicle::Collect(double) {
  VehicleArrivals in;
  std::vector<::auvmap::Clock> clocks;
  clock_r_.TakeAll(clocks);
  for (const auto& c : clocks) in.clock_steps.push_back(c.step());
  std::vector<::auvmap::NavEstimate> navs;
  nav_r_.TakeAll(navs);
  for (const auto& n : navs) in.navs.push_back(FromIdl(n));
  std::vector<::auvmap::SensorSample> samples;
  sample_r_.TakeAll(samples);
  for (const auto& smp : samples) in.samples.push_back(FromIdl(smp));
  return in;
}

void SimVehicle::Send(const StepActions& a, double, bool, const std::string&) {
  if (!a.command) return;
  if (a.command->setpoints) {
    ::auvmap::SetpointCommand c;
    c.vehicle_id(id_);
    c.step(a.command->step);
    c.heading_rad(a.command->setpoints->heading_rad);
    c.depth_m(a.command->setpoints->depth_m);
    c.speed_m_s(a.command->setpoints->speed_m_s);
    setpoint_w_.Write(c);
    ++setpoints_;
  } else {
    cmd_w_.Write(auvmap::dds::MakeCommand(id_, a.command->step, a.command->command));
    ++commands_;
  }
}

std::vector<std::string> SimVehicle::Figures() const {
  return {"vehicle (sim): actuator commands written " + std::to_string(commands_) + ", setpoints written " +
          std::to_string(setpoints_)};
}

}  // namespace auvmap::agent::dds
