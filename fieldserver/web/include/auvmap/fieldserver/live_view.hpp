#pragma once
/// \file
/// The field server's live web view: an HTTP server (cpp-httplib) on its own
/// threads, serving one page (embedded in the binary, no build step) and:
/// - GET /api/config: what does not change (grid, vehicles, units);
/// - GET /api/state: the latest frame (vehicles, curves, weights, counts);
/// - GET /api/events: the frames as Server-Sent Events, each frame once,
///   the latest only (a slow browser skips frames, it never holds one up);
/// - GET /api/layer?name=estimate|variance|truth|flow&k=K: one depth layer
///   of the latest copy of the map as little-endian float32, north index
///   fastest (flow: the north components, then the east ones);
/// - POST /api/weights: the operator's weights and zones (JSON, see
///   WeightsFromJson); accepted ones are queued for the field server's loop,
///   which publishes them as MissionWeights.
///
/// The field server's loop only swaps pointers under a mutex (PublishFrame,
/// PublishLayers, TakeWeights): nothing the browser does can block it. A
/// stuck reader is dropped after a 2 s write timeout; at most 4 event
/// streams at a time. Bound to localhost by default; bound to any other
/// address it needs an access token, which every request must carry
/// (`Authorization: Bearer TOKEN`, or `?token=TOKEN`, as the page does).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "auvmap/common/http_options.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/fieldserver/view_model.hpp"

namespace httplib {
class Server;
}

namespace auvmap::fieldserver {

using auvmap::HttpOptions;

class LiveView {
 public:
  /// Binds and starts serving. \throws std::runtime_error when the address
  /// cannot be bound.
  LiveView(const HttpOptions& options, nlohmann::json config, const mission::MissionWeights& weights);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  int port() const { return port_; }
  /// http://HOST:PORT/ (with ?token=... when there is a token).
  std::string url() const;

  void PublishFrame(const nlohmann::json& frame);
  void PublishLayers(std::shared_ptr<const MapLayers> layers);
  /// The weights accepted since the last call, oldest first.
  std::vector<mission::MissionWeights> TakeWeights();
  /// Weights the loop learnt of elsewhere (another operator console): the
  /// next accepted ones build on them and number after them.
  void SetWeights(const mission::MissionWeights& w);

  std::uint64_t frames_served() const { return frames_served_.load(); }

 private:
  bool Authorized(const std::string& header, const std::string& query_token) const;

  HttpOptions options_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::string config_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool stopping_ = false;
  std::uint64_t frame_seq_ = 0;
  std::shared_ptr<const std::string> frame_;
  std::shared_ptr<const MapLayers> layers_;
  mission::MissionWeights weights_;  // the latest accepted or learnt
  std::vector<mission::MissionWeights> queued_;
  std::atomic<int> streams_{0};
  std::atomic<std::uint64_t> frames_served_{0};
};

}  // namespace auvmap::fieldserver
