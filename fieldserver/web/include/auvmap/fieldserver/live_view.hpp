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
///   which publishes them as MissionWeights;
/// - POST /api/withdrawals: the operator's withdrawal of lost vehicles
///   (JSON {"signed_list": withdrawn.p7s, "crl": crl.pem}, as `auvmap
///   withdraw` wrote them; security on): checked against the fleet's
///   authority here and queued for the loop, which honours and publishes
///   them.
///
/// The field server's loop only swaps pointers under a mutex (PublishFrame,
/// PublishLayers, TakeWeights): nothing the browser does can block it. A
/// stuck reader is dropped after a 2 s write timeout; at most 4 event
/// streams at a time.
///
/// Access. Bound to localhost by default, where it may go without a token
/// (everyone is the operator). With the operator's token (and a read-only
/// viewer's token beside it) every /api/ request needs a role: a session
/// cookie from the login exchange (POST /api/login with {"token": ...} in
/// the body; HttpOnly, SameSite=Strict, Secure over HTTPS; 12 h) or
/// `Authorization: Bearer TOKEN` (scripts). A token in a URL is refused:
/// addresses end up in histories and logs. Only the operator may POST
/// /api/weights; the viewer sees everything else. GET /api/session says
/// the request's role; POST /api/logout ends its session. With a
/// certificate and key it serves HTTPS only (needed beyond localhost).

#include <atomic>
#include <chrono>
#include <map>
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
struct Request;
struct Response;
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

  enum class Role { kNone, kViewer, kOperator };

  int port() const { return port_; }
  /// http://HOST:PORT/, or https:// with a certificate (never a token).
  std::string url() const;

  void PublishFrame(const nlohmann::json& frame);
  void PublishLayers(std::shared_ptr<const MapLayers> layers);
  /// The weights accepted since the last call, oldest first.
  std::vector<mission::MissionWeights> TakeWeights();
  /// Weights the loop learnt of elsewhere (another operator console): the
  /// next accepted ones build on them and number after them.
  void SetWeights(const mission::MissionWeights& w);

  /// POST /api/withdrawals is served, its lists checked against this
  /// authority (the security directory's ca.pem). Without: 404.
  void AcceptWithdrawals(const std::string& ca_file);
  struct WithdrawalOffer {
    std::string signed_list, crl;
  };
  /// The withdrawal files accepted since the last call, oldest first.
  std::vector<WithdrawalOffer> TakeWithdrawals();

  std::uint64_t frames_served() const { return frames_served_.load(); }

 private:
  /// The request's role: by its bearer token or its session.
  Role RoleOf(const httplib::Request& req) const;
  Role RoleOfToken(const std::string& token) const;
  /// POST /api/login: a session for the token in the body.
  void Login(const httplib::Request& req, httplib::Response& res);
  /// POST /api/withdrawals.
  void OfferWithdrawals(const httplib::Request& req, httplib::Response& res);

  struct Session {
    Role role;
    std::chrono::steady_clock::time_point expires;
  };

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
  std::string withdrawal_ca_;
  std::vector<WithdrawalOffer> withdrawals_;
  std::atomic<int> streams_{0};
  std::atomic<std::uint64_t> frames_served_{0};
  mutable std::mutex sessions_mutex_;
  std::map<std::string, Session> sessions_;  // by session id, at most 256
};

}  // namespace auvmap::fieldserver
