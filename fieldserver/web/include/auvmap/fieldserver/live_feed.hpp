#pragma once
/// \file
/// LiveFeed: what the field server's loop hands the live view. Each Tick
/// (the loop's pass, at wall time now_s) sends a frame four times a second
/// and, when the map moved, a copy of its layers at most twice a second;
/// it carries the operator's weights from the page to the core (and back
/// when the fleet's topic brought newer ones).
///
/// Thread safety: the loop's thread only (LiveView serves on its own).

#include <cstdint>
#include <memory>
#include <vector>

#include "auvmap/fieldserver/field_server_core.hpp"
#include "auvmap/fieldserver/live_view.hpp"
#include "auvmap/fieldserver/view_model.hpp"

namespace auvmap::fieldserver {

class LiveFeed {
 public:
  /// \pre view, model and velocities outlive the feed.
  LiveFeed(LiveView& view, const ViewModel& model, CellVelocities& velocities)
      : view_(view), model_(model), velocities_(velocities) {}

  /// The frame and the layers, when due.
  void Tick(const FieldServerCore& core, double now_s);
  /// The weights the operator set on the page since the last call.
  std::vector<mission::MissionWeights> TakeWeights() { return view_.TakeWeights(); }
  /// Weights learnt elsewhere: the page's next ones build on them.
  void SetWeights(const mission::MissionWeights& w) { view_.SetWeights(w); }
  std::vector<LiveView::WithdrawalOffer> TakeWithdrawals() { return view_.TakeWithdrawals(); }

 private:
  LiveView& view_;
  const ViewModel& model_;
  CellVelocities& velocities_;
  std::shared_ptr<const MapLayers> layers_;
  std::uint64_t frame_seq_ = 0, layers_version_ = 0;
  double next_frame_s_ = 0.0, next_layers_s_ = 0.0;
};

}  // namespace auvmap::fieldserver
