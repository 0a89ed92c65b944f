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
/// Checkpoints (the map before a step's batch) thin out with age, so that a
/// measurement of any age is replayed at its own step while their number
/// grows only with the logarithm of the mission's length. With spacing
/// unit u (checkpoint_every) and R = recent, the checkpoint of step c is
/// kept while c is a multiple of u 2^l, l the level of its age a:
///
///     l = 0 for a < R u,  else floor(log2(a / (R u))) + 1,
///
/// so the newest R lie u apart and each doubling of age beyond keeps R/2
/// at twice the spacing before: 1 + R + (R/2) log2(T / (R u)) of them
/// after T steps (52 after 3600 steps with the defaults, 79 after
/// 36,000), and the checkpoint before a measurement k steps late is at
/// most about 4 k / R + u steps earlier. The first checkpoint (step 0,
/// the prior) is always kept: no measurement is ever too old. When the
/// checkpoints would take more than max_bytes (each the map's state: 16
/// bytes per cell, 24 with a flow uncertainty), u doubles, and so every
/// spacing, until they fit (or only step 0's is left). Every step's
/// measurements since step 0 are kept (about 200 bytes each), as the
/// caller's MeasurementLog keeps them.
///
/// Cost: a late measurement k steps behind costs up to about
/// k (1 + 4 / R) + u predictions; a deferred batch of them (Defer, Settle)
/// costs that once.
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
  std::uint64_t checkpoint_every = 10;  ///< the finest spacing u, steps (>= 1)
  std::size_t recent = 16;              ///< R: the newest ones u apart (>= 2)
  std::size_t max_bytes = std::size_t{256} << 20;  ///< the checkpoints' memory
};

enum class HistoryAdd { kCurrent, kReplayed, kPending };

struct HistoryResult {
  HistoryAdd kind = HistoryAdd::kCurrent;
  std::uint64_t step = 0;            ///< the step it belongs to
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
  /// from the earlier of their steps). \pre old is held.
  HistoryResult Replace(const PointMeasurement& old, const PointMeasurement& m);

  /// Removes `m` (held; same origin and seq): the map then is as if it had
  /// never been held (replayed from its step). \pre m is held.
  HistoryResult Remove(const PointMeasurement& m);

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

  std::uint64_t replays() const { return replays_; }
  /// The checkpoints held, their steps in order, and their memory.
  std::size_t checkpoints() const { return checkpoints_.size(); }
  std::vector<std::uint64_t> checkpoint_steps() const;
  std::size_t checkpoint_bytes() const { return checkpoints_.size() * StateBytes(base_); }
  /// The spacing unit now (checkpoint_every, doubled for each time the
  /// memory bound was reached).
  std::uint64_t spacing_unit() const { return hc_.checkpoint_every << widened_; }

 private:
  void Predict(std::uint64_t to_step);
  void ApplyBatch(std::uint64_t k);
  // Re-runs from the checkpoint at or before from_step; returns its step.
  std::uint64_t Rebuild(std::uint64_t from_step);
  void SaveCheckpoint();
  // Whether the checkpoint of step c stays at the current step (see the
  // file comment); drops those that do not, widening the spacing while
  // they take more than max_bytes.
  bool Kept(std::uint64_t c) const;
  void Thin();
  static std::size_t StateBytes(const FieldMap::State& s) {
    return (s.info.size() + s.y.size() + s.age.size()) * sizeof(double);
  }
  // Brings the map up to date after the batches of steps >= k changed.
  HistoryResult Refresh(std::uint64_t k, HistoryResult r);

  FieldMapConfig config_;
  double dt_;
  MapHistoryConfig hc_;
  FieldMap map_;
  FlowStepper stepper_;
  FieldMap::State base_;  // the current step's map before its batch
  std::uint64_t step_ = 0;
  std::map<std::uint64_t, std::vector<PointMeasurement>> steps_;  // every step's, canonical order
  std::map<std::uint64_t, FieldMap::State> checkpoints_;          // before the step's batch
  std::uint64_t replays_ = 0;
  int widened_ = 0;  // times the spacing unit doubled for max_bytes
  bool deferring_ = false;
  std::optional<std::uint64_t> dirty_from_;  // deferring: the earliest step to replay from
};

}  // namespace auvmap
