#pragma once
/// \file
/// FrontseatHost: the frontseat emulator's TCP side. Each simulated vehicle
/// is a frontseat (simulator/core frontseat.hpp) behind a listening socket
/// of its own, base_port + its index in the scenario (port 0: any free
/// port each), as a real vehicle's computer is at sea. One backseat at a
/// time: a new connection replaces the old one (a backseat that lost its
/// link reconnects before the frontseat notices). Before each world step
/// the setpoints each emulator flies go to the world (those its backseat
/// sent during the step's wait take effect at once, as on a vehicle);
/// after it the vehicle's sentences go out and a drop fault closes the
/// link.
///
/// Thread safety: none; the simulator's loop owns it.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/line_socket.hpp"
#include "auvmap/common/local_frame.hpp"
#include "auvmap/simulator/frontseat.hpp"
#include "auvmap/simulator/world.hpp"

namespace auvmap::simulator::frontseat {

/// `--frontseat PROTOCOL:PORT` (PROTOCOL huxley; PORT the first vehicle's,
/// 0: any free ports).
struct FrontseatListen {
  std::string protocol = "huxley";
  std::string host = "127.0.0.1";
  int base_port = 29500;
};
/// \throws InputError naming `option`, the value and the rule.
FrontseatListen ParseFrontseatListen(const std::string& option, const std::string& value);

/// `ID:SPEC` (ParseFrontseatFaults' SPEC) for vehicle ID. \throws InputError.
std::pair<int, std::vector<FrontseatFault>> ParseVehicleFaults(const std::string& option, const std::string& value);

class FrontseatHost {
 public:
  /// \throws InputError when the scenario has no geodetic_origin, a fault
  /// names no vehicle of the scenario, or a port cannot be bound.
  FrontseatHost(const Scenario& s, const World& world, const FrontseatListen& listen,
                const std::map<int, std::vector<FrontseatFault>>& faults);

  /// Waits at most timeout_s for a connection or a line.
  void Wait(double timeout_s) const;
  /// Accepts connections and hands every line that came to its vehicle's
  /// emulator, at mission time t_s.
  void Poll(double t_s);
  /// Before a world step: every vehicle flies its emulator's setpoints.
  void Fly(World& world) const;
  /// After a world step: each vehicle's sentences (navs[i] its estimate
  /// at the step's end, the step's samples), and a drop when one is due.
  void AfterStep(const World& world, const std::vector<NavFix>& navs, const StepReport& rep);

  int port(std::size_t i) const { return vehicles_[i]->listener.port(); }
  const FrontseatEmulator& emulator(std::size_t i) const { return vehicles_[i]->emulator; }
  /// One line per vehicle for the closing log.
  std::vector<std::string> Figures() const;

 private:
  struct Vehicle {
    Vehicle(int id, const LocalFrame& frame, const AutopilotParams& limits, const Setpoints& launch,
            FrontseatConfig config, const std::string& host, int port);
    int id;
    FrontseatEmulator emulator;
    LineListener listener;
    std::optional<LineConnection> link;
    std::uint64_t connects = 0;
  };
  void Close(Vehicle& v, double t_s, const std::string& why);
  void Log(Vehicle& v);

  LocalFrame frame_;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
};

}  // namespace auvmap::simulator::frontseat
