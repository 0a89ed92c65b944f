#pragma once
/// \file
/// `auvmap replay DIR`: the map rebuilt from a finished mission's record.
/// It reads the mission's scenario (DIR/scenario.yaml) and its
/// measurements (the store, DIR/measurements.sqlite, or one agent's
/// journal), both read only, and replays them through the same Knowledge
/// as every agent and the field server, to the step the record's map
/// reached (summary.json). Without changes it compares the map checksum
/// with the recorded one: equal bit for bit, or it says how it differs
/// (exit status 1). With changes (another flow file, another process
/// noise, another flow uncertainty) it is a "what if": the map re-run on
/// them, written as map.nc and metrics.json to --out, with its RMSE and
/// consistency against the truth rebuilt from the scenario (the simulator's
/// true ocean is a function of the scenario alone).

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/knowledge.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::tools {

struct ReplayOptions {
  std::string dir;             ///< a mission's results directory
  std::string journal;         ///< an agent's journal instead of the store (empty: the store)
  double process_noise = -1;   ///< >= 0: replaces the scenario's map.process_noise
  std::string flow;            ///< a NetCDF flow file replacing the agents' flow (the forecast)
  double flow_uncertainty = -1;  ///< >= 0: replaces the map's flow uncertainty (m/s)
  std::string out;             ///< with a change: where map.nc and metrics.json go
  /// Whether anything differs from the mission as recorded.
  bool Changed() const { return process_noise >= 0.0 || flow_uncertainty >= 0.0 || !flow.empty(); }
  /// \throws InputError naming the option, the value and the rule.
  void ValidateOrThrow() const;
};

/// A replayed map: the knowledge after every measurement, at `step`.
struct Replayed {
  std::unique_ptr<Knowledge> knowledge;
  std::uint64_t step = 0;
  std::uint64_t rejected = 0;  ///< measurements the knowledge refused
  std::vector<std::string> withdrawn;  ///< what the withdrawal list took out, per identity
};

/// Replays measurements (any order) to `step`, without what the
/// withdrawal list (FormatWithdrawals text, as the journal's meta keeps
/// it; empty: none) withdraws. Pure.
Replayed ReplayMap(const Scenario& s, const FlowField& flow, const std::vector<PointMeasurement>& measurements,
                   std::uint64_t step, const std::string& withdrawals = "");

int RunReplay(const ReplayOptions& o, std::ostream& log);

}  // namespace auvmap::tools
