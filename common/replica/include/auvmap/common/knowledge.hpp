#pragma once
/// \file
/// Knowledge: one vehicle's knowledge. Its own samples become measurements
/// (origin = the vehicle id, seq from 1 without gaps, continued across
/// restarts from the journal); every measurement, its own or a peer's,
/// live or from a repair, is checked, held once in the MeasurementLog and
/// applied through the MapHistory, so the map depends only on which
/// measurements are held (see map_history.hpp for the late-arrival rule).
///
/// Checks on a measurement (each failure names the field, the value and
/// the rule): origin >= 1, seq >= 1, time finite and not negative, position
/// finite and within 100 km, covariance finite, symmetric and positive
/// definite with variances up to 1e6 m^2, value finite, noise variance
/// finite and > 0. A held (origin, seq) with other content is a conflict:
/// the first stays, the second is counted and dropped.
///
/// Thread safety: none.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/map_history.hpp"
#include "auvmap/common/measurement_log.hpp"
#include "auvmap/common/withdrawals.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap {

/// Why a measurement is not acceptable, or nullopt.
std::optional<std::string> CheckMeasurement(const PointMeasurement& m);

/// kUpgraded: the exact measurement of one held quantised, which it
/// replaces (in the log and, replayed from its step, in the map).
enum class Accepted { kNew, kDuplicate, kConflict, kRejected, kUpgraded };

struct AcceptResult {
  Accepted kind = Accepted::kNew;
  std::string message;  ///< why, when rejected or conflicting
  std::optional<PointMeasurement> replaced;  ///< kUpgraded: the quantised one replaced
};

/// What a journal or a store keeps of an accepted measurement: a new exact
/// one, or the exact one that replaced one held quantised (quantised ones
/// are never kept: their exact versions come at the next full link).
inline bool Durable(const AcceptResult& r, const PointMeasurement& m) {
  return (r.kind == Accepted::kNew && !m.quantised) || r.kind == Accepted::kUpgraded;
}

struct KnowledgeCounters {
  std::uint64_t own = 0, peer = 0, duplicates = 0, conflicts = 0, rejected = 0;
  std::uint64_t quantised = 0, upgraded = 0;  ///< peer ones held quantised; of them, replaced by the exact one
  std::uint64_t withdrawn = 0;  ///< removed for a key the fleet's authority withdrew
};

class Knowledge {
 public:
  /// \pre the flow outlives the core. \throws InputError when the map
  /// config is invalid.
  Knowledge(const Scenario& scenario, std::uint16_t id, const FlowField& flow);

  std::uint16_t id() const { return id_; }

  /// Rebuilds from a journal after a restart: every intact measurement is
  /// held again, and own sequence numbers continue after the highest one.
  void Restore(const std::vector<PointMeasurement>& journal);

  /// Makes the next own measurement from a sample and its position
  /// estimate. Nothing is held yet: persist it, then Accept it.
  PointMeasurement MakeOwn(double t_s, const Vector3& p_W, const Matrix3& p_cov, double value, double noise_variance);

  /// Checks, holds and applies one measurement. Besides CheckMeasurement,
  /// it must be plausible for the fleet (Implausible), which bounds what a
  /// flood of made-up measurements can make a process hold.
  AcceptResult Accept(const PointMeasurement& m);

  /// Why a well-formed measurement cannot be one of this fleet's, or
  /// nullopt: its origin is not a vehicle of the scenario, its time is
  /// outside the mission, or its seq is beyond what the vehicle's sensor
  /// rate allows by then.
  std::optional<std::string> Implausible(const PointMeasurement& m) const;

  /// Removes every held measurement of `origin` taken at or after
  /// from_t_s (its key was withdrawn: they may be a captured vehicle's) from
  /// the log and the map, which then is as if they had never been held.
  /// Returns how many.
  std::size_t Withdraw(std::uint16_t origin, double from_t_s);

  /// Holds back the map's replays until Settle (MapHistory::Defer): for
  /// the many late measurements of one pass.
  void Defer() { history_.Defer(); }
  void Settle() { history_.Settle(); }

  /// Moves the map to the given step (settling first; no-op when already
  /// there).
  void AdvanceTo(std::uint64_t step);

  const FieldMap& map() const { return history_.map(); }
  const MapHistory& history() const { return history_; }
  const MeasurementLog& log() const { return log_; }
  const KnowledgeCounters& counters() const { return counters_; }
  std::uint64_t next_seq() const { return next_seq_; }

 private:
  std::uint16_t id_;
  MeasurementLog log_;
  MapHistory history_;
  std::uint64_t next_seq_ = 1;
  KnowledgeCounters counters_;
  std::map<std::uint16_t, double> rate_hz_;  // per vehicle of the fleet
  double last_t_s_;
};

/// Withdraws from `k` what each identity of the list (agent-<id>) measured
/// from its time on (Knowledge::Withdraw); one line per identity saying
/// how many went, for the owner's log.
std::vector<std::string> ApplyWithdrawals(Knowledge& k, const WithdrawalList& list);

}  // namespace auvmap
