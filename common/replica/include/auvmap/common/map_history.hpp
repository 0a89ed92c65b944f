#pragma once
/// \file
/// MapHistory: a FieldMap defined by the set of measurements it holds, not
/// by the order or the time they arrived in.
///
/// Time is cut into steps of dt: step k covers (t_{k-1}, t_k], t_k = k dt
/// (step 0 holds everything at or before t = 0). The map at step K is
///
///     M_0 = prior + batch(step 0),
///     M_k = Predict(M_{k-1}, dt) + batch(step k),   k = 1..K,
///
/// where batch(step k) applies every measurement of step k in the canonical
/// order (time, origin, seq). A measurement of the current step re-applies
/// that step's batch when it sorts before one already applied; one of an
/// earlier step (a late peer measurement, a repair answer) restores the
/// checkpoint at or before its step and re-runs the steps since, so the map
/// ends exactly as if it had arrived on time: two participants holding the
/// same measurements at the same step have bit-identical maps, whatever the
/// arrival order and delays. A measurement of a future step waits.
///
/// Checkpoints (the map before a step's batch) are kept every
/// checkpoint_every steps, at most max_checkpoints of them (default: every
/// 10 steps for 64 checkpoints, a window of 640 steps). A measurement older
/// than the oldest checkpoint cannot be replayed; it is applied at the
/// window's first step (its position is not carried along the flow) and
/// counted as too old. Measurements themselves are kept by the caller's
/// MeasurementLog; this class keeps only the window's steps.
///
/// Cost: a late measurement k steps behind costs up to k + checkpoint_every
/// predictions; a deferred batch of them (Defer, Settle) costs that once.
///
/// Thread safety: none.

#include <cstdint>
#include <map>
#include <optional>
#include <memory>
#include <vector>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/flow_stepper.hpp"

namespace auvmap {

struct MapHistoryConfig {
  std::uint64_t checkpoint_every = 10;
  std::size_t max_checkpoints = 64;
};

enum class HistoryAdd { kCurrent, kReplayed, kPending, kTooOld };

struct HistoryResult {
  HistoryAdd kind = HistoryAdd::kCurrent;
  std::uint64_t step = 0;           ///< the step it belongs to (after any window clamp)
  std::uint64_t replayed_steps = 0;  ///< predictions re-run for it
};

class MapHistory {
 public:
  /// \pre the flow outlives the history; dt_s > 0. \throws InputError when
  /// the map config is invalid.
  MapHistory(const Grid3& grid, const FieldMapConfig& config, const FlowField& flow, double dt_s,
             MapHistoryConfig history = {});

  std::uint64_t step() const { return step_; }
  double t() const { return static_cast<double>(step_) * dt_; }
  double dt() const { return dt_; }
  /// The map at the current step with every held measurement up to it.
  const FieldMap& map() const { return map_; }

  /// The step a time belongs to: 0 for t <= 0, else ceil(t / dt) (a time
  /// within 1e-9 s above t_k counts as t_k).
  std::uint64_t StepOf(double t_s) const;

  /// Adds a measurement (deduplication is the caller's, see
  /// MeasurementLog). The map checks it when it is applied; a rejected one
  /// stays rejected on every replay.
  HistoryResult Add(const PointMeasurement& m);

  /// Replaces `old` (held, same origin and seq) by `m`, its exact version:
  /// the map then is as if m had been held instead all along (replayed
  /// from the earlier of their steps). An `old` already baked into the
  /// oldest checkpoint cannot be taken out: it stays, m is not added, and
  /// the result is kTooOld.
  HistoryResult Replace(const PointMeasurement& old, const PointMeasurement& m);

  /// Defers the replays of late measurements until Settle (map() is not
  /// current in between): many late ones (a repair batch, the catch-up
  /// after a surfacing) then cost one replay from the earliest step they
  /// touch instead of one each. The map after Settle is the same, bit for
  /// bit, as without deferring (it depends only on what is held).
  void Defer() { deferring_ = true; }
  void Settle();

  /// Moves to the next step (settling first): predicts, then applies that
  /// step's batch.
  void Advance();

  std::uint64_t too_old() const { return too_old_; }
  std::uint64_t replays() const { return replays_; }

 private:
  void Predict(std::uint64_t to_step);
  void ApplyBatch(std::uint64_t k);
  // Re-runs from the checkpoint at or before from_step; returns its step.
  std::uint64_t Rebuild(std::uint64_t from_step);
  void SaveCheckpoint();
  // Brings the map up to date after the batches of steps >= k changed.
  HistoryResult Refresh(std::uint64_t k, HistoryResult r);
  // The step a time belongs to within the window: before the oldest
  // checkpoint it is the window's first (counted and marked too old in r).
  std::uint64_t WindowStep(double t_s, HistoryResult& r);

  FieldMapConfig config_;
  double dt_;
  MapHistoryConfig hc_;
  FieldMap map_;
  FlowStepper stepper_;
  FieldMap::State base_;  // the current step's map before its batch
  std::uint64_t step_ = 0;
  std::map<std::uint64_t, std::vector<PointMeasurement>> steps_;  // the window's steps and future ones, canonical order
  std::map<std::uint64_t, FieldMap::State> checkpoints_;          // before the step's batch
  std::uint64_t too_old_ = 0, replays_ = 0;
  bool deferring_ = false;
  std::optional<std::uint64_t> dirty_from_;  // deferring: the earliest step to replay from
};

}  // namespace auvmap
