#include "vehicle_options.hpp"

#include "auvmap/agent/dds/sim_vehicle.hpp"
#include "auvmap/agent/vehicle/huxley_vehicle.hpp"
#include "auvmap/common/demand.hpp"

namespace auvmap::agent::app {

std::unique_ptr<VehicleDriver> OpenVehicle(const VehicleOptions& o, const Scenario& s, const VehicleConfig& me,
                                           const VehicleParams& params, dds::AgentPort& port,
                                           std::uint64_t last_sample_seq, AgentStepConfig& step) {
  BackseatConfig b = me.backseat;
  if (!o.driver.empty()) b.driver = o.driver;
  if (!o.command.empty()) b.command = o.command;
  if (b.driver != "sim" && b.driver != "huxley") throw InputError("--vehicle-driver = " + b.driver + ": must be sim or huxley");
  step.command_mode = ParseCommandMode("--command-mode", b.Command());
  step.limits = params.autopilot;
  if (!o.gpsd.empty()) b.gpsd = o.gpsd;
  if (!o.ctd_port.empty()) b.ctd_port = o.ctd_port;
  if (o.ctd_baud != 0) b.ctd_baud = o.ctd_baud;
  if (b.driver == "sim") {
    if (!o.huxley.empty()) throw InputError("--huxley = " + o.huxley + ": only with --vehicle-driver huxley");
    if (!b.gpsd.empty()) throw InputError("--gpsd = " + b.gpsd + ": only with --vehicle-driver huxley");
    if (!b.ctd_port.empty()) throw InputError("--ctd-port = " + b.ctd_port + ": only with --vehicle-driver huxley");
    return std::make_unique<dds::SimVehicle>(port.participant(), static_cast<std::uint16_t>(me.id));
  }
  if (step.command_mode != CommandMode::kSetpoints)
    throw InputError("--command-mode = " + b.Command() + ": must be setpoints with the huxley driver (a frontseat takes setpoints only)");
  if (!s.geodetic_origin)
    throw InputError("geodetic_origin = (missing): the scenario must place its grid on the Earth for the huxley driver");
  vehicle::HuxleyEndpoint e;
  e.host = b.host;
  e.port = b.port;
  if (!o.huxley.empty()) {
    const vehicle::HuxleyEndpoint given = vehicle::ParseHuxleyEndpoint("--huxley", o.huxley);
    e.host = given.host;
    e.port = given.port;
  }
  HuxleyLinkConfig link;
  link.vehicle_id = me.id;
  link.time_step_s = s.time_step_s;
  link.mission_start_s = b.mission_start_s;
  link.navigation = me.navigation;
  link.noise_variance = me.sensor.noise_variance;
  auto gnss = b.gpsd.empty() ? nullptr : std::make_unique<vehicle::GpsdSource>("--gpsd", b.gpsd);
  std::unique_ptr<vehicle::SerialCtd> ctd;
  if (!b.ctd_port.empty()) {
    vehicle::SerialCtdConfig c;
    c.port = b.ctd_port;
    c.baud = b.ctd_baud;
    if (!b.ctd_fields.empty()) c.format.fields.clear();
    for (std::size_t i = 0; i < b.ctd_fields.size(); ++i)
      c.format.fields.push_back(backseat::ParseCtdField(b.ctd_fields[i], "ctd_fields[" + std::to_string(i) + "]"));
    ctd = std::make_unique<vehicle::SerialCtd>(c);
  }
  return std::make_unique<vehicle::HuxleyVehicle>(*s.geodetic_origin, link, e, last_sample_seq, std::move(gnss),
                                                  std::move(ctd));
}

}  // namespace auvmap::agent::app
