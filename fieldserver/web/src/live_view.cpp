#include "auvmap/fieldserver/live_view.hpp"

#include <chrono>
#include <cstring>

#include <httplib.h>

#include "auvmap/common/demand.hpp"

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

LiveView::LiveView(const HttpOptions& options, nlohmann::json config, const mission::MissionWeights& weights)
    : options_(options), server_(std::make_unique<httplib::Server>()), config_(config.dump()), weights_(weights) {
  httplib::Server& svr = *server_;
  svr.set_write_timeout(2, 0);
  svr.set_read_timeout(5, 0);
  svr.set_keep_alive_timeout(1);
  svr.set_payload_max_length(1 << 20);
  svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    // The page and its script hold no mission data: only /api/ needs the token.
    if (req.path.rfind("/api/", 0) != 0 ||
        Authorized(req.get_header_value("Authorization"), req.get_param_value("token")))
      return httplib::Server::HandlerResponse::Unhandled;
    JsonError(res, 401, "an access token is needed (Authorization: Bearer TOKEN, or ?token=TOKEN)");
    return httplib::Server::HandlerResponse::Handled;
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
  std::string u = "http://" + (v6 ? "[" + options_.host + "]" : options_.host) + ":" + std::to_string(port_) + "/";
  if (!options_.token.empty()) u += "?token=" + options_.token;
  return u;
}

bool LiveView::Authorized(const std::string& header, const std::string& query_token) const {
  if (options_.token.empty()) return true;
  const std::string bearer = "Bearer ";
  if (header.rfind(bearer, 0) == 0 && SameSecret(header.substr(bearer.size()), options_.token)) return true;
  return SameSecret(query_token, options_.token);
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

void LiveView::SetWeights(const mission::MissionWeights& w) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (w.revision > weights_.revision) weights_ = w;
}

}  // namespace auvmap::fieldserver
