#pragma once
/// \file
/// CommandBoard: the simulator's inbox of actuator commands, and the rules
/// of lockstep.
///
/// Every received command is checked before it touches the world:
/// - a vehicle id the scenario does not list, a number that is not finite,
///   or a step other than the current one (lockstep: only step k is
///   accepted while the world waits at k; real time: a step older than the
///   vehicle's last accepted one, or one not reached yet) is rejected;
/// - an angle or rpm beyond the vehicle's hard limits (eq. 9) is clamped to
///   the limit and accepted.
/// Setpoints (heading, depth and speed for the frontseat autopilot) are a
/// vehicle's command as well: checked the same way (finite, the step),
/// held within the vehicle file's autopilot limits and, once accepted,
/// flown until actuator commands come again (setpoints(i)).
/// Each verdict comes back with a message that names the field, the value
/// and the rule, and is counted.
///
/// Lockstep. The world at step k waits until every live vehicle's command
/// for k is in (Complete), or until the caller's timeout; then Close(k)
/// hands out the commands to apply, the last accepted one for a vehicle
/// that sent none. A vehicle that misses `miss_limit` steps in a row stops
/// being waited for (it is lost) until a command from it is accepted again,
/// so a dead agent costs the world miss_limit timeouts, not one per step.
///
/// Thread safety: none; the adapter feeds it from its own loop.

#include <cstdint>
#include <string>
#include <vector>

#include <optional>

#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::simulator {

/// A command as received, before any check.
struct ReceivedCommand {
  long long vehicle_id = 0;
  std::uint64_t step = 0;
  double rudder_rad = 0.0;
  double stern_rad = 0.0;
  double rpm = 0.0;
  /// Setpoint mode: these, and not the fins and rpm above.
  std::optional<Setpoints> setpoints{};
};

enum class Verdict { kAccepted, kClamped, kUnknownVehicle, kNotFinite, kStale, kFuture };
const char* ToString(Verdict v);

struct CommandResult {
  Verdict verdict = Verdict::kAccepted;
  std::string message;  ///< empty when accepted as sent
  bool ok() const { return verdict == Verdict::kAccepted || verdict == Verdict::kClamped; }
};

struct CommandCounts {
  std::uint64_t accepted = 0, clamped = 0, unknown_vehicle = 0, not_finite = 0, stale = 0, future = 0;
  std::uint64_t rejected() const { return unknown_vehicle + not_finite + stale + future; }
};

class CommandBoard {
 public:
  /// ids[i] and limits[i] (the vehicle's model) for every vehicle.
  /// \pre ids unique; the models outlive the board.
  CommandBoard(std::vector<int> ids, std::vector<const VehicleModel*> models, bool lockstep, int miss_limit = 3);

  /// Checks a command against the world's current step.
  CommandResult Offer(const ReceivedCommand& c, std::uint64_t current_step);

  /// Lockstep: true when every live vehicle has a command for current_step.
  bool Complete(std::uint64_t current_step) const;

  /// Ends step k: the commands to apply (held ones for vehicles without a
  /// command for k), and the ids of the live vehicles that missed it.
  std::vector<ActuatorState> Close(std::uint64_t step, std::vector<int>* missed = nullptr);

  bool live(std::size_t i) const { return slots_[i].misses < miss_limit_; }
  /// Vehicle i's accepted setpoints while it flies setpoints, else nullopt.
  const std::optional<Setpoints>& setpoints(std::size_t i) const { return slots_[i].setpoints; }
  const CommandCounts& counts() const { return counts_; }

 private:
  struct Slot {
    int id = 0;
    const VehicleModel* model = nullptr;
    ActuatorState command;        // last accepted (held)
    std::optional<Setpoints> setpoints;  // last accepted, while in setpoint mode
    bool has_step = false;        // a command for the current step arrived
    std::uint64_t last_step = 0;  // step of the last accepted command
    bool any = false;
    int misses = 0;
  };
  /// Accepts a checked command into its slot (the clamping's verdict).
  CommandResult Take(Slot& s, const ReceivedCommand& c, std::uint64_t current_step, const std::string& who);
  std::vector<Slot> slots_;
  bool lockstep_ = true;
  int miss_limit_ = 3;
  CommandCounts counts_;
};

}  // namespace auvmap::simulator
