#include "auvmap/simulator/command_board.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::simulator {

using internal::FormatNumber;

const char* ToString(Verdict v) {
  switch (v) {
    case Verdict::kAccepted: return "accepted";
    case Verdict::kClamped: return "clamped";
    case Verdict::kUnknownVehicle: return "unknown_vehicle";
    case Verdict::kNotFinite: return "not_finite";
    case Verdict::kStale: return "stale";
    case Verdict::kFuture: return "future";
  }
  return "unknown";
}

CommandBoard::CommandBoard(std::vector<int> ids, std::vector<const VehicleModel*> models, bool lockstep, int miss_limit)
    : lockstep_(lockstep), miss_limit_(miss_limit) {
  AUVMAP_DEMAND(ids.size() == models.size() && miss_limit >= 1);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    Slot s;
    s.id = ids[i];
    s.model = models[i];
    slots_.push_back(s);
  }
}

CommandResult CommandBoard::Offer(const ReceivedCommand& c, std::uint64_t current_step) {
  const std::string who = std::string(c.setpoints ? "setpoints" : "actuators") + "[vehicle " +
                          std::to_string(c.vehicle_id) + ", step " + std::to_string(c.step) + "]";
  auto it = std::find_if(slots_.begin(), slots_.end(), [&](const Slot& s) { return s.id == c.vehicle_id; });
  if (it == slots_.end()) {
    ++counts_.unknown_vehicle;
    return {Verdict::kUnknownVehicle, who + ".vehicle_id = " + std::to_string(c.vehicle_id) +
                                          ": must be a vehicle of the scenario"};
  }
  using Fields = std::array<std::pair<const char*, double>, 3>;
  const Fields fields = c.setpoints ? Fields{{{"heading_rad", c.setpoints->heading_rad},
                                              {"depth_m", c.setpoints->depth_m},
                                              {"speed_m_s", c.setpoints->speed_m_s}}}
                                    : Fields{{{"rudder_rad", c.rudder_rad}, {"stern_rad", c.stern_rad}, {"rpm", c.rpm}}};
  for (const auto& [name, value] : fields)
    if (!std::isfinite(value)) {
      ++counts_.not_finite;
      return {Verdict::kNotFinite, who + "." + name + " = " + FormatNumber(value) + ": must be a finite number"};
    }
  Slot& s = *it;
  if (c.step > current_step) {
    ++counts_.future;
    return {Verdict::kFuture, who + ".step = " + std::to_string(c.step) + ": must not be ahead of the world (step " +
                                  std::to_string(current_step) + ")"};
  }
  const bool stale = lockstep_ ? c.step < current_step : (s.any && c.step < s.last_step);
  if (stale) {
    ++counts_.stale;
    return {Verdict::kStale, who + ".step = " + std::to_string(c.step) + ": stale, the world is at step " +
                                 std::to_string(current_step)};
  }
  return Take(s, c, current_step, who);
}

CommandResult CommandBoard::Take(Slot& s, const ReceivedCommand& c, std::uint64_t current_step, const std::string& who) {
  s.has_step = s.has_step || c.step == current_step;
  s.last_step = c.step;
  s.any = true;
  s.misses = 0;
  if (c.setpoints) {
    std::vector<std::string> clamped;
    s.setpoints = ClampSetpoints(*c.setpoints, s.model->params().autopilot, &clamped);
    if (clamped.empty()) {
      ++counts_.accepted;
      return {};
    }
    ++counts_.clamped;
    std::string msg = who + ": held within the autopilot's limits (";
    for (std::size_t i = 0; i < clamped.size(); ++i) msg += (i ? "; " : "") + clamped[i];
    return {Verdict::kClamped, msg + ")"};
  }
  s.setpoints.reset();
  const ActuatorState raw{c.rudder_rad, c.stern_rad, c.rpm};
  const ActuatorState clamped = s.model->Clamp(raw);
  s.command = clamped;
  if (clamped.rudder_rad != raw.rudder_rad || clamped.stern_rad != raw.stern_rad || clamped.rpm != raw.rpm) {
    ++counts_.clamped;
    const VehicleParams& p = s.model->params();
    std::string msg = who + ": clamped to the actuator limits (rudder and stern within +-" +
                      FormatNumber(p.rudder.max_angle_rad) + " / " + FormatNumber(p.stern_plane.max_angle_rad) +
                      " rad, |rpm| <= " + FormatNumber(p.propeller.max_rpm) + ")";
    return {Verdict::kClamped, msg};
  }
  ++counts_.accepted;
  return {};
}

bool CommandBoard::Complete(std::uint64_t) const {
  for (const Slot& s : slots_)
    if (s.misses < miss_limit_ && !s.has_step) return false;
  return true;
}

std::vector<ActuatorState> CommandBoard::Close(std::uint64_t, std::vector<int>* missed) {
  std::vector<ActuatorState> out;
  out.reserve(slots_.size());
  for (Slot& s : slots_) {
    if (!s.has_step && s.misses < miss_limit_) {  // a lost vehicle is not waited for, so it misses nothing
      ++s.misses;
      if (missed) missed->push_back(s.id);
    }
    s.has_step = false;
    out.push_back(s.command);
  }
  return out;
}

}  // namespace auvmap::simulator
