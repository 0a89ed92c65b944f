#include "auvmap/fieldserver/live_feed.hpp"

namespace auvmap::fieldserver {

void LiveFeed::Tick(const FieldServerCore& core, double now_s) {
  if (now_s < next_frame_s_) return;
  next_frame_s_ = now_s + 0.25;
  const Knowledge& k = core.knowledge();
  const std::uint64_t step = k.history().step();
  if ((!layers_ || layers_->step != step) && now_s >= next_layers_s_) {
    next_layers_s_ = now_s + 0.5;
    // The last snapshot's flow, or the flow now before the first snapshot.
    const auto& uvw = velocities_.last()[0].empty() ? velocities_.At(k.history().t()) : velocities_.last();
    const std::vector<float>& truth = core.latest_truth();
    layers_ = std::make_shared<const MapLayers>(
        CopyLayers(k.map(), step, k.history().t(), truth.empty() ? nullptr : &truth, uvw[0], uvw[1], ++layers_version_));
    view_.PublishLayers(layers_);
  }
  ViewModel::Counts counts;
  counts.step = step;
  counts.clock_step = core.clock_step();
  counts.t_s = k.history().t();
  counts.measurements = k.log().size();
  counts.rejected = core.rejected();
  counts.layers_version = layers_version_;
  view_.PublishFrame(model_.Frame(++frame_seq_, now_s, counts, core.series(), core.weights()));
}

}  // namespace auvmap::fieldserver
