#include "auvmap/fieldserver/live_view.hpp"

#include <sys/random.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include <httplib.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/signing.hpp"
#include "auvmap/common/withdrawals.hpp"

namespace auvmap::fieldserver {

// The page and its script, embedded at build time (web_assets.cpp).
extern const char kIndexHtml[];
extern const char kViewJs[];

namespace {

constexpr int kMaxStreams = 4;

void JsonError(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(nlohmann::json{{"error", message}}.dump(), "application/json");
}

// Equal strings, in a time that does not depend on where they differ.
bool SameSecret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

namespace {

constexpr const char* kSessionCookie = "auvmap_session";
constexpr int kSessionSeconds = 12 * 3600;
constexpr std::size_t kMaxSessions = 256;

std::unique_ptr<httplib::Server> MakeServer(const HttpOptions& o) {
  if (!o.tls()) return std::make_unique<httplib::Server>();
  auto tls = std::make_unique<httplib::SSLServer>(o.cert_file.c_str(), o.key_file.c_str());
  if (!tls->is_valid())
    throw InputError("--http-cert = " + o.cert_file + ", --http-key = " + o.key_file +
                     ": not accepted as a PEM certificate and its private key");
  return tls;
}

// A session id: 32 random bytes, in hex.
std::string NewSessionId() {
  unsigned char bytes[32];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno != EINTR) throw std::runtime_error(std::string("getrandom: ") + std::strerror(errno));
    if (n > 0) got += static_cast<std::size_t>(n);
  }
  static const char kHex[] = "0123456789abcdef";
  std::string id;
  for (unsigned char b : bytes) {
    id += kHex[b >> 4];
    id += kHex[b & 15];
  }
  return id;
}

// The value of one cookie in a Cookie header ("" when absent).
std::string CookieValue(const std::string& header, const std::string& name) {
  std::size_t pos = 0;
  while (pos < header.size()) {
    while (pos < header.size() && (header[pos] == ' ' || header[pos] == ';')) ++pos;
    const std::size_t end = std::min(header.find(';', pos), header.size());
    const std::string pair = header.substr(pos, end - pos);
    const std::size_t eq = pair.find('=');
    if (eq != std::string::npos && pair.substr(0, eq) == name) return pair.substr(eq + 1);
    pos = end + 1;
  }
  return "";
}

const char* RoleName(LiveView::Role r) {
  return r == LiveView::Role::kOperator ? "operator" : r == LiveView::Role::kViewer ? "viewer" : "none";
}

}  // namespace

LiveView::LiveView(const HttpOptions& options, nlohmann::json config, const mission::MissionWeights& weights)
    : options_(options), server_(MakeServer(options)), config_(config.dump()), weights_(weights) {
  httplib::Server& svr = *server_;
  svr.set_write_timeout(2, 0);
  svr.set_read_timeout(5, 0);
  svr.set_keep_alive_timeout(1);
  svr.set_payload_max_length(1 << 20);
  // A reply's header and body go as two writes: with Nagle's algorithm the
  // body waits for the client's delayed acknowledgement (measured: 44 ms
  // per request on a kept-alive connection, 0.07 ms without).
  svr.set_tcp_nodelay(true);
  svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Content-Type-Options", "nosniff");
    if (req.has_param("token")) {
      JsonError(res, 400,
                "token in the URL: refused (addresses end up in histories and logs); log in with POST /api/login and "
                "the token in the body, or send Authorization: Bearer TOKEN");
      return httplib::Server::HandlerResponse::Handled;
    }
    // The page, its script, the login and the session's role hold no
    // mission data: the rest of /api/ needs a role.
    if (req.path.rfind("/api/", 0) != 0 || req.path == "/api/login" || req.path == "/api/session" ||
        RoleOf(req) != Role::kNone)
      return httplib::Server::HandlerResponse::Unhandled;
    JsonError(res, 401, "log in first: POST /api/login with {\"token\": ...}, or send Authorization: Bearer TOKEN");
    return httplib::Server::HandlerResponse::Handled;
  });
  svr.Post("/api/login", [this](const httplib::Request& req, httplib::Response& res) { Login(req, res); });
  svr.Post("/api/logout", [this](const httplib::Request& req, httplib::Response& res) {
    {
      std::lock_guard<std::mutex> lock(sessions_mutex_);
      sessions_.erase(CookieValue(req.get_header_value("Cookie"), kSessionCookie));
    }
    res.set_header("Set-Cookie", std::string(kSessionCookie) + "=; Path=/; Max-Age=0; HttpOnly; SameSite=Strict" +
                                     (options_.tls() ? "; Secure" : ""));
    res.set_content("{}", "application/json");
  });
  svr.Get("/api/session", [this](const httplib::Request& req, httplib::Response& res) {
    res.set_content(nlohmann::json{{"role", RoleName(RoleOf(req))}}.dump(), "application/json");
  });
  svr.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(kIndexHtml, "text/html; charset=utf-8");
  });
  svr.Get("/view.js", [](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(kViewJs, "text/javascript; charset=utf-8");
  });
  svr.Get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(config_, "application/json");
  });
  svr.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    std::shared_ptr<const std::string> f;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      f = frame_;
    }
    if (!f) return JsonError(res, 503, "no frame yet: the field server is starting");
    res.set_content(*f, "application/json");
  });
  svr.Get("/api/layer", [this](const httplib::Request& req, httplib::Response& res) {
    std::shared_ptr<const MapLayers> l;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      l = layers_;
    }
    if (!l) return JsonError(res, 503, "no map copy yet: the field server is starting");
    const std::string k_text = req.get_param_value("k");
    char* end = nullptr;
    const long k = std::strtol(k_text.c_str(), &end, 10);
    if (k_text.empty() || *end != '\0') return JsonError(res, 400, "k = " + k_text + ": must be a depth layer index");
    const SliceResult s = Slice(*l, req.get_param_value("name"), static_cast<int>(k));
    if (!s.error.empty()) return JsonError(res, s.missing ? 404 : 400, s.error);
    res.set_header("X-Layers-Version", std::to_string(l->version));
    res.set_header("X-Step", std::to_string(l->step));
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::string(reinterpret_cast<const char*>(s.values.data()), s.values.size() * sizeof(float)),
                    "application/octet-stream");
  });
  svr.Post("/api/weights", [this](const httplib::Request& req, httplib::Response& res) {
    if (RoleOf(req) != Role::kOperator)
      return JsonError(res, 403, "weights: only the operator may set them (this session is read-only)");
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(req.body);
    } catch (const nlohmann::json::exception& e) {
      return JsonError(res, 400, std::string("weights: not JSON (") + e.what() + ")");
    }
    std::lock_guard<std::mutex> lock(mutex_);
    WeightsParse p = WeightsFromJson(body, weights_);
    if (!p.weights) return JsonError(res, 400, p.error);
    weights_ = *p.weights;
    queued_.push_back(*p.weights);
    res.set_content(nlohmann::json{{"accepted", WeightsToJson(weights_)}}.dump(), "application/json");
  });
  svr.Post("/api/withdrawals", [this](const httplib::Request& req, httplib::Response& res) { OfferWithdrawals(req, res); });
  svr.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams_.fetch_add(1) >= kMaxStreams) {
      streams_.fetch_sub(1);
      return JsonError(res, 503, "at most " + std::to_string(kMaxStreams) + " live views at a time");
    }
    res.set_header("Cache-Control", "no-store");
    auto last = std::make_shared<std::uint64_t>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, last](std::size_t, httplib::DataSink& sink) {
          std::shared_ptr<const std::string> f;
          {
            std::unique_lock<std::mutex> lock(mutex_);
            changed_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_ || frame_seq_ > *last; });
            if (stopping_) return false;
            if (frame_seq_ > *last) {
              f = frame_;
              *last = frame_seq_;
            }
          }
          if (!f) {
            static const char kPing[] = ": ping\n\n";  // keeps proxies and the browser's reconnect quiet
            return sink.write(kPing, sizeof kPing - 1);
          }
          const std::string msg = "data: " + *f + "\n\n";
          if (!sink.write(msg.data(), msg.size())) return false;
          frames_served_.fetch_add(1);
          return true;
        },
        [this](bool) { streams_.fetch_sub(1); });
  });
  port_ = options.port == 0 ? svr.bind_to_any_port(options.host) : (svr.bind_to_port(options.host, options.port) ? options.port : -1);
  if (port_ <= 0)
    throw std::runtime_error("the live view cannot listen on " + options.host + ":" + std::to_string(options.port) +
                             " (in use, or not an address of this host)");
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

LiveView::~LiveView() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string LiveView::url() const {
  const bool v6 = options_.host.find(':') != std::string::npos;
  return std::string(options_.tls() ? "https://" : "http://") + (v6 ? "[" + options_.host + "]" : options_.host) + ":" +
         std::to_string(port_) + "/";
}

LiveView::Role LiveView::RoleOfToken(const std::string& token) const {
  if (SameSecret(token, options_.token)) return Role::kOperator;
  if (!options_.viewer_token.empty() && SameSecret(token, options_.viewer_token)) return Role::kViewer;
  return Role::kNone;
}

LiveView::Role LiveView::RoleOf(const httplib::Request& req) const {
  if (options_.token.empty()) return Role::kOperator;
  const std::string header = req.get_header_value("Authorization"), bearer = "Bearer ";
  if (header.rfind(bearer, 0) == 0) return RoleOfToken(header.substr(bearer.size()));
  const std::string id = CookieValue(req.get_header_value("Cookie"), kSessionCookie);
  if (id.empty()) return Role::kNone;
  std::lock_guard<std::mutex> lock(sessions_mutex_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end() || it->second.expires < std::chrono::steady_clock::now()) return Role::kNone;
  return it->second.role;
}

void LiveView::Login(const httplib::Request& req, httplib::Response& res) {
  if (options_.token.empty()) {  // no token: everyone is the operator, no session needed
    res.set_content(nlohmann::json{{"role", "operator"}}.dump(), "application/json");
    return;
  }
  nlohmann::json body;
  try {
    body = nlohmann::json::parse(req.body);
  } catch (const nlohmann::json::exception& e) {
    return JsonError(res, 400, std::string("login: not JSON (") + e.what() + ")");
  }
  if (!body.is_object() || !body.contains("token") || !body["token"].is_string())
    return JsonError(res, 400, "login.token: must be the access token, a string");
  const Role role = RoleOfToken(body["token"].get<std::string>());
  if (role == Role::kNone) return JsonError(res, 401, "login.token: not a token of this live view");
  const std::string id = NewSessionId();
  const auto now = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(sessions_mutex_);
    for (auto it = sessions_.begin(); it != sessions_.end();) it = it->second.expires < now ? sessions_.erase(it) : std::next(it);
    while (sessions_.size() >= kMaxSessions) {  // the oldest goes
      auto oldest = sessions_.begin();
      for (auto it = sessions_.begin(); it != sessions_.end(); ++it)
        if (it->second.expires < oldest->second.expires) oldest = it;
      sessions_.erase(oldest);
    }
    sessions_[id] = Session{role, now + std::chrono::seconds(kSessionSeconds)};
  }
  res.set_header("Set-Cookie", std::string(kSessionCookie) + "=" + id + "; Path=/; Max-Age=" +
                                   std::to_string(kSessionSeconds) + "; HttpOnly; SameSite=Strict" +
                                   (options_.tls() ? "; Secure" : ""));
  res.set_content(nlohmann::json{{"role", RoleName(role)}}.dump(), "application/json");
}

void LiveView::PublishFrame(const nlohmann::json& frame) {
  auto text = std::make_shared<const std::string>(frame.dump());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = std::move(text);
    ++frame_seq_;
  }
  changed_.notify_all();
}

void LiveView::PublishLayers(std::shared_ptr<const MapLayers> layers) {
  std::lock_guard<std::mutex> lock(mutex_);
  layers_ = std::move(layers);
}

std::vector<mission::MissionWeights> LiveView::TakeWeights() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<mission::MissionWeights> out;
  out.swap(queued_);
  return out;
}

void LiveView::AcceptWithdrawals(const std::string& ca_file) {
  std::lock_guard<std::mutex> lock(mutex_);
  withdrawal_ca_ = ca_file;
}

std::vector<LiveView::WithdrawalOffer> LiveView::TakeWithdrawals() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<WithdrawalOffer> out;
  out.swap(withdrawals_);
  return out;
}

void LiveView::OfferWithdrawals(const httplib::Request& req, httplib::Response& res) {
  if (RoleOf(req) != Role::kOperator)
    return JsonError(res, 403, "withdrawals: only the operator may withdraw a vehicle (this session is read-only)");
  std::string ca;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ca = withdrawal_ca_;
  }
  if (ca.empty()) return JsonError(res, 404, "withdrawals: need the field server's security on (--security)");
  WithdrawalOffer offer;
  WithdrawalList list;
  try {
    const nlohmann::json body = nlohmann::json::parse(req.body);
    if (!body.is_object() || !body.contains("signed_list") || !body["signed_list"].is_string() || !body.contains("crl") ||
        !body["crl"].is_string())
      return JsonError(res, 400, "withdrawals: must be {\"signed_list\": withdrawn.p7s, \"crl\": crl.pem}, as text");
    offer = {body["signed_list"].get<std::string>(), body["crl"].get<std::string>()};
    list = ParseWithdrawals(VerifiedContent(offer.signed_list, ca, "withdrawals.signed_list"), "withdrawals.signed_list");
  } catch (const nlohmann::json::exception& e) {
    return JsonError(res, 400, std::string("withdrawals: not JSON (") + e.what() + ")");
  } catch (const InputError& e) {
    return JsonError(res, 400, e.what());
  }
  nlohmann::json withdrawn = nlohmann::json::array();
  for (const Withdrawal& w : list.entries) withdrawn.push_back({{"identity", w.identity}, {"from_t_s", w.from_t_s}});
  {
    std::lock_guard<std::mutex> lock(mutex_);
    withdrawals_.push_back(std::move(offer));
  }
  res.set_content(nlohmann::json{{"accepted", {{"revision", list.revision}, {"withdrawn", withdrawn}}}}.dump(),
                  "application/json");
}

void LiveView::SetWeights(const mission::MissionWeights& w) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (w.revision > weights_.revision) weights_ = w;
}

}  // namespace auvmap::fieldserver
