#pragma once
/// \file
/// ModemSchedule: when each modem of the shared medium may send (the comms
/// model's ModemConfig). With `tdma`, the members (the vehicles' ids, and
/// any other modem's, in increasing order) take turns in
/// slots of
///
///     slot_s = FrameSeconds() + guard_s,    cycle_s = members * slot_s,
///
/// member i's slots beginning at t = (k * members + i) * slot_s. With
/// `aloha` a modem may start whenever it is idle. The simulator's channel
/// and every sender compute the same schedule from the same scenario, so a
/// sender has its frame ready when its slot begins. Pure.

#include <cstdint>
#include <vector>

#include "auvmap/common/scenario.hpp"

namespace auvmap::acoustic {

class ModemSchedule {
 public:
  /// \pre c.modem.enabled; members not empty.
  ModemSchedule(const CommsConfig& c, std::vector<std::uint16_t> members);
  bool tdma() const { return tdma_; }
  double frame_s() const { return frame_s_; }
  double guard_s() const { return guard_s_; }
  double slot_s() const { return slot_s_; }
  double cycle_s() const { return slot_s_ * static_cast<double>(members_.size()); }
  const std::vector<std::uint16_t>& members() const { return members_; }
  bool Member(std::uint16_t id) const;
  /// The start of the member's first slot at or after t_s (tdma), or t_s
  /// (aloha). \pre Member(id).
  double NextSlot(std::uint16_t id, double t_s) const;

 private:
  bool tdma_;
  double frame_s_, guard_s_, slot_s_;
  std::vector<std::uint16_t> members_;
};

/// The members of a scenario's medium, the modems that send: its vehicles.
std::vector<std::uint16_t> ModemMembers(const Scenario& s);
/// The modems that only listen: the shore station's gateway (the field
/// server, kFieldServerId) when the comms model places one.
std::vector<std::uint16_t> ModemListeners(const Scenario& s);

}  // namespace auvmap::acoustic
