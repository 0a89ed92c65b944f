#include "auvmap/simulator/frontseat/frontseat_host.hpp"

#include <cmath>

#include <spdlog/spdlog.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/host_port.hpp"

namespace auvmap::simulator::frontseat {
FrontseatListen ParseFrontseatListen(const std::string& option, const std::string& value) {
  FrontseatListen l;
  const std::size_t colon = value.find(':');
  l.protocol = value.substr(0, colon);
  if (l.protocol != "huxley")
    throw InputError(option + " = " + value + ": the protocol must be huxley (Bluefin's payload interface)");
  if (colon == std::string::npos) return l;
  const std::optional<int> port = ParsePortNumber(value.substr(colon + 1), 0);
  if (!port) throw InputError(option + " = " + value + ": the port must be an integer in [0, 65535] (0: any free ports)");
  l.base_port = *port;
  return l;
}

std::pair<int, std::vector<FrontseatFault>> ParseVehicleFaults(const std::string& option, const std::string& value) {
  const std::size_t colon = value.find(':');
  const std::optional<int> id = colon == std::string::npos ? std::nullopt : ParseDecimal(value.substr(0, colon), 1, 65535);
  if (!id)
    throw InputError(option + " = " + value + ": must be VEHICLE_ID:FAULTS (for example 2:drop@60,takeback@120+30)");
  return {*id, ParseFrontseatFaults(value.substr(colon + 1), option + " (vehicle " + std::to_string(*id) + ")")};
}

FrontseatHost::Vehicle::Vehicle(int vehicle_id, const LocalFrame& frame, const AutopilotParams& limits,
                                const Setpoints& launch, FrontseatConfig config, const std::string& host, int port)
    : id(vehicle_id),
      emulator(vehicle_id, frame, limits, launch, std::move(config)),
      listener(host, port, "--frontseat (vehicle " + std::to_string(vehicle_id) + ", port " + std::to_string(port) + ")") {}

FrontseatHost::FrontseatHost(const Scenario& s, const World& world, const FrontseatListen& listen,
                             const std::map<int, std::vector<FrontseatFault>>& faults)
    : frame_(s.geodetic_origin ? *s.geodetic_origin : GeodeticOrigin{}) {
  if (!s.geodetic_origin)
    throw InputError("geodetic_origin = (missing): the scenario must place its grid on the Earth for --frontseat "
                     "(latitude and longitude go on the wire)");
  for (const auto& [id, list] : faults)
    if (!world.IndexOf(id))
      throw InputError("--frontseat-faults = " + std::to_string(id) + ":...: vehicle " + std::to_string(id) +
                       " is not a vehicle of the scenario");
  for (std::size_t i = 0; i < world.size(); ++i) {
    FrontseatConfig c;
    if (auto it = faults.find(world.id(i)); it != faults.end()) c.faults = it->second;
    const VehicleState& st = world.truth(i);
    const Setpoints launch{st.eta[5], st.eta[2], c.launch_speed_m_s};
    const int port = listen.base_port == 0 ? 0 : listen.base_port + static_cast<int>(i);
    if (port > 65535)
      throw InputError("--frontseat = huxley:" + std::to_string(listen.base_port) + ": vehicle " +
                       std::to_string(world.id(i)) + "'s port " + std::to_string(port) + " is beyond 65535");
    vehicles_.push_back(std::make_unique<Vehicle>(world.id(i), frame_, world.model(i).params().autopilot, launch,
                                                  std::move(c), listen.host, port));
    spdlog::info("frontseat of vehicle {}: huxley on {}:{}", world.id(i), listen.host, vehicles_.back()->listener.port());
  }
}

void FrontseatHost::Wait(double timeout_s) const {
  std::vector<int> fds;
  for (const auto& v : vehicles_) {
    fds.push_back(v->listener.fd());
    if (v->link && v->link->open()) fds.push_back(v->link->fd());
  }
  WaitReadable(fds, timeout_s);
}

void FrontseatHost::Close(Vehicle& v, double t_s, const std::string& why) {
  if (v.link) {
    spdlog::info("frontseat of vehicle {}: link to {} closed: {}", v.id, v.link->peer(), why);
    v.link->Close();
    v.link.reset();
  }
  v.emulator.Disconnected(t_s);
}

void FrontseatHost::Log(Vehicle& v) {
  for (const auto& line : v.emulator.TakeLog()) spdlog::info("frontseat {}", line);
}

void FrontseatHost::Poll(double t_s) {
  for (auto& vp : vehicles_) {
    Vehicle& v = *vp;
    while (auto c = v.listener.Accept()) {
      if (v.link) Close(v, t_s, "a new backseat connection replaces it");
      spdlog::info("frontseat of vehicle {}: backseat {} connected", v.id, c->peer());
      v.link = std::move(*c);
      ++v.connects;
      v.emulator.Connected(t_s);
    }
    if (!v.link) continue;
    std::string why;
    for (const auto& line : v.link->ReadLines(&why)) v.emulator.Receive(line, t_s);
    for (const auto& cut : v.link->TakeOverlong())
      spdlog::warn("frontseat of vehicle {}: a line of more than {} characters cut off ({}...)", v.id,
                   LineConnection::kMaxLine, cut.substr(0, 20));
    if (!v.link->open()) Close(v, t_s, why);
    Log(v);
  }
}

void FrontseatHost::Fly(World& world) const {
  for (std::size_t i = 0; i < vehicles_.size(); ++i) world.SetSetpoints(i, vehicles_[i]->emulator.setpoints());
}

void FrontseatHost::AfterStep(const World& world, const std::vector<NavFix>& navs, const StepReport& rep) {
  AUVMAP_DEMAND(navs.size() == vehicles_.size());
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = *vehicles_[i];
    std::vector<SampleRecord> mine;
    for (const SampleRecord& s : rep.samples)
      if (s.vehicle_id == v.id) mine.push_back(s);
    for (const auto& line : v.emulator.Step(rep.t_s, navs[i], world.truth(i), mine))
      if (v.link && !v.link->Write(line)) {
        Close(v, rep.t_s, "the write failed");
        break;
      }
    if (v.emulator.TakeDrop()) Close(v, rep.t_s, "drop fault");
    Log(v);
  }
}

std::vector<std::string> FrontseatHost::Figures() const {
  std::vector<std::string> out;
  for (const auto& v : vehicles_) {
    const FrontseatCounters& c = v->emulator.counters();
    out.push_back("frontseat of vehicle " + std::to_string(v->id) + ": connections " + std::to_string(v->connects) +
                  ", lines in " + std::to_string(c.received) + " (malformed " + std::to_string(c.malformed) +
                  "), heartbeats " + std::to_string(c.heartbeats) + ", setpoints taken " +
                  std::to_string(c.setpoints_taken) + " (clamped " + std::to_string(c.clamped) + "), refused " +
                  std::to_string(c.setpoints_refused) + ", lines out " + std::to_string(c.sent));
  }
  return out;
}

}  // namespace auvmap::simulator::frontseat
