#pragma once
/// \file
/// SimulatorPort: the simulator's DDS side. Each step it publishes the
/// clock, every vehicle's navigation, the last step's samples, the truth
/// snapshot when due and the comms model's link table (also written to a
/// file for a launcher that sets it as network rules); it hands the
/// vehicles' commands to the CommandBoard as they come. With acoustic
/// modems in the comms model it takes the frames the participants hand
/// their modems (auvmap/modem_tx) and publishes what each modem heard
/// (auvmap/modem_rx).
///
/// Thread safety: none; the simulator's loop owns it.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/dds/participant.hpp"
#include "auvmap/simulator/acoustic_channel.hpp"
#include "auvmap/simulator/command_board.hpp"
#include "auvmap/simulator/dds/convert.hpp"
#include "auvmap/simulator/world.hpp"

namespace auvmap::simulator::dds {

class SimulatorPort {
 public:
  /// `links_file`: where the link table goes each step (empty: nowhere).
  /// \throws InputError for missing security files.
  SimulatorPort(const Scenario& s, int domain, auvmap::dds::TransportProfile transport, const std::string& security,
                std::string links_file);

  /// The step's clock and navigation: sent once, and again while the world
  /// waits (a reader matched in the middle of the first write can miss it,
  /// and an agent that joins late needs them); the same messages, so the
  /// run stays deterministic.
  /// navs[i]: vehicle i's navigation estimate of the step.
  void SetStep(const World& world, const std::vector<NavFix>& navs, bool lockstep);
  void Announce();
  /// The last step's samples, stamped with this step.
  void PublishSamples(const std::vector<SampleRecord>& samples, std::uint64_t step);
  void PublishTruth(std::uint64_t step, double t_s, const Grid3& map_grid, const std::vector<double>& truth);
  /// The comms model from the true positions, when it is on.
  void PublishLinks(const World& world, const CommsConfig& comms);

  /// Readers matched to the clock (the agents' vehicles, the field server).
  int clock_readers() const { return clock_w_.matched(); }
  int truth_readers() const { return truth_w_.matched(); }
  /// Every matched truth reader has acknowledged the snapshots written (a
  /// reader that matched the writer before it discovered it has not yet).
  bool truth_delivered() { return truth_w_.WaitForAcks(0.0); }

  /// Waits up to `seconds` for a command (actuators or setpoints).
  void Wait(double seconds);
  /// Offers every command (actuators, setpoints) that came to the board; logs the rejects (a
  /// flood is thinned) and the vehicles that are back.
  void Drain(const World& world, CommandBoard& board);

  /// The frames handed to the modems since the last call, offered to the
  /// channel at simulated time t_s; a frame from a participant that is not
  /// on the medium, or not of the frame size, is refused and logged.
  void DrainModems(AcousticChannel& channel, double t_s);
  /// What the modems heard.
  void PublishReceptions(const std::vector<Reception>& heard);
  std::uint64_t modem_rejects() const { return modem_rejects_; }
  /// Commands refused for naming another vehicle than their partition's.
  std::uint64_t foreign_commands() const { return foreign_commands_; }

  /// The last messages' acknowledgements, within `seconds` shared by the
  /// writers; true when every reader acknowledged.
  bool WaitForAcks(double seconds);

 private:
  /// True (logged, counted) when a command or frame read in `partition`'s
  /// partition names another vehicle.
  bool Foreign(std::uint16_t named, std::uint16_t partition, const char* what);

  auvmap::dds::Participant participant_;
  auvmap::dds::Writer<::auvmap::Clock> clock_w_;
  /// Each vehicle's navigation and samples in its own partition, by id.
  std::map<std::uint16_t, auvmap::dds::Writer<::auvmap::NavEstimate>> nav_w_;
  std::map<std::uint16_t, auvmap::dds::Writer<::auvmap::SensorSample>> sample_w_;
  auvmap::dds::Writer<::auvmap::TruthSnapshot> truth_w_;
  std::optional<auvmap::dds::Writer<::auvmap::CommsLinks>> links_w_;
  /// Each vehicle's commands and modem frames, read in its own partition
  /// alone: what names another vehicle there is refused (a vehicle is
  /// moved only by what is written in its partition, which with security
  /// only its own agent may write). A reader per vehicle, not one for the
  /// fleet's partitions: a reader keeps the last command per vehicle, so in
  /// a shared one a command written in another partition under this
  /// vehicle's id would displace its own before it is taken.
  struct VehicleInbox {
    auvmap::dds::Reader<::auvmap::ActuatorCommand> actuators;
    auvmap::dds::Reader<::auvmap::SetpointCommand> setpoints;
    std::optional<auvmap::dds::Reader<::auvmap::ModemFrame>> modem;
  };
  std::map<std::uint16_t, VehicleInbox> inbox_;
  /// What each modem heard, in its owner's partition, by receiver id.
  std::map<std::uint16_t, auvmap::dds::Writer<::auvmap::ModemReception>> modem_w_;
  std::uint64_t foreign_commands_ = 0;
  std::size_t frame_bytes_ = 0;
  std::uint64_t modem_rejects_ = 0;
  std::string links_file_;
  bool links_warned_ = false;
  ::auvmap::Clock clock_msg_;
  std::vector<::auvmap::NavEstimate> navs_;
};

}  // namespace auvmap::simulator::dds
