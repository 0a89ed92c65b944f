#include "auvmap/acoustic/schedule.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/demand.hpp"

namespace auvmap::acoustic {

ModemSchedule::ModemSchedule(const CommsConfig& c, std::vector<std::uint16_t> members)
    : tdma_(c.modem.mac == "tdma"),
      frame_s_(c.modem.FrameSeconds()),
      guard_s_(c.modem.guard_s >= 0.0 ? c.modem.guard_s : c.range_m / c.modem.sound_speed_m_s),
      slot_s_(frame_s_ + guard_s_),
      members_(std::move(members)) {
  AUVMAP_DEMAND(c.modem.enabled && !members_.empty());
  std::sort(members_.begin(), members_.end());
  members_.erase(std::unique(members_.begin(), members_.end()), members_.end());
}

bool ModemSchedule::Member(std::uint16_t id) const {
  return std::binary_search(members_.begin(), members_.end(), id);
}

double ModemSchedule::NextSlot(std::uint16_t id, double t_s) const {
  AUVMAP_DEMAND(Member(id));
  if (!tdma_) return t_s;
  const double index = static_cast<double>(std::lower_bound(members_.begin(), members_.end(), id) - members_.begin());
  const double cycle = cycle_s();
  // The slot of cycle k begins at k * cycle + index * slot.
  double k = std::ceil((t_s - index * slot_s_) / cycle - 1e-12);
  if (k < 0.0) k = 0.0;
  return k * cycle + index * slot_s_;
}

std::vector<std::uint16_t> ModemMembers(const Scenario& s) {
  std::vector<std::uint16_t> out;
  for (const VehicleConfig& v : s.vehicles) out.push_back(static_cast<std::uint16_t>(v.id));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint16_t> ModemListeners(const Scenario& s) {
  if (!s.comms.has_shore) return {};
  return {static_cast<std::uint16_t>(kFieldServerId)};
}

}  // namespace auvmap::acoustic
