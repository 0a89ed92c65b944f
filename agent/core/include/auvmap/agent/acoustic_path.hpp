#pragma once
/// \file
/// AcousticPath: the agent's use of the acoustic link (common/acoustic) when
/// the scenario's comms model has modems. Once per own slot of the modems'
/// schedule (the slot that begins within the clock's step) it hands the
/// link's next frame to the modem; what the modem heard it decodes into
/// quantised measurements, peers' plan summaries and digests.
///
/// The modem is quiet while every other vehicle of its schedule is heard
/// over IP (its live measurements came within kIpHeardS of mission time):
/// the full-rate path carries everything then, and the slot is left
/// unused. It speaks again as soon as one of them is not.
///
/// It also checks the quantisation's promise: when the exact version of a
/// measurement held quantised arrives (after a surfacing), the quantised
/// one must lie within the documented bounds of it (messages.hpp); every
/// such check is counted and any miss is reported.
///
/// Thread safety: none.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/acoustic/link.hpp"
#include "auvmap/acoustic/schedule.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::agent {

/// A frame the modem heard, with the time its reception ended.
struct ModemHeard {
  double t_s = 0.0;
  std::vector<std::uint8_t> bytes;
};

/// A frame for the modem, for its slot at slot_s.
struct ModemSend {
  double slot_s = 0.0;
  std::vector<std::uint8_t> frame;
};

/// The quantisation's checks (the link counts the frames).
struct AcousticCounters {
  std::uint64_t bound_checks = 0, bound_misses = 0;
  std::uint64_t slots_quiet = 0;  ///< own slots left unused: everyone was on IP
};

class AcousticPath {
 public:
  /// Plans at most every four own slots and digests every eight (on a slow
  /// channel they would take every slot), and never more often than c says.
  static acoustic::LinkConfig Paced(acoustic::LinkConfig c, const acoustic::ModemSchedule& schedule);

  /// \pre s.comms.modem.enabled and id one of its vehicles.
  AcousticPath(const Scenario& s, std::uint16_t id);

  acoustic::AcousticLink& link() { return link_; }
  const acoustic::AcousticLink& link() const { return link_; }

  /// How long (mission seconds) a vehicle heard over IP counts as on IP.
  static constexpr double kIpHeardS = 5.0;

  /// A vehicle was heard over IP (DDS) at mission time t_s.
  void HeardOnIp(std::uint16_t vehicle, double t_s);
  /// Whether every other vehicle of the schedule was heard over IP within
  /// kIpHeardS before t_s.
  bool AllOnIp(double t_s) const;

  /// The plan to summarise in the next frames (at most 8 of its points).
  void SetPlan(double t0_s, double ts_s, const std::vector<Vector3>& path);

  /// The frame for this step's slot, when one of ours begins in [t_s, t_s
  /// + dt_s), not every vehicle is on IP and the link has something to
  /// send.
  std::optional<ModemSend> SendIfDue(double t_s, double dt_s, const MeasurementLog& log);

  /// Decodes what the modem heard.
  acoustic::LinkArrivals Receive(const ModemHeard& heard);

  /// Checks a quantised measurement against its exact version; the reason
  /// when it lies beyond the bounds.
  std::optional<std::string> CheckBound(const PointMeasurement& quantised, const PointMeasurement& exact);

  const AcousticCounters& counters() const { return counters_; }

 private:
  std::uint16_t id_;
  acoustic::ModemSchedule schedule_;
  acoustic::LinkConfig config_;
  acoustic::AcousticLink link_;
  std::optional<acoustic::PlanSummary> plan_;
  std::map<std::uint16_t, double> ip_heard_s_;  // by vehicle, mission time
  double next_slot_from_ = 0.0;
  AcousticCounters counters_;
};

}  // namespace auvmap::agent
