// The cost of HTTPS for the live view: GET /api/state of a frame the size
// of a fleet's (about 8 KB), over this host's loopback through
// cpp-httplib's client, N times on one kept-alive connection and N times
// on a new connection each (a full TLS handshake each), plain HTTP and
// HTTPS with a P-256 certificate.
//   live_view_bench DIR [N]   (DIR: where the certificate is made)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "auvmap/fieldserver/live_view.hpp"

#include <httplib.h>

namespace {

using auvmap::HttpOptions;
using auvmap::fieldserver::LiveView;

template <typename Client>
double MedianUs(int n, bool keep_alive, Client&& make) {
  std::vector<double> us;
  auto c = make();
  c->set_keep_alive(keep_alive);
  for (int i = 0; i < n; ++i) {
    if (!keep_alive) c = make();
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = c->Get("/api/state");
    const auto t1 = std::chrono::steady_clock::now();
    if (!r || r->status != 200) return -1.0;
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  return us[us.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [N]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const int n = argc > 2 ? std::atoi(argv[2]) : 200;
  const std::string make_cert = "cd '" + dir +
                                "' && openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 "
                                "-subj /CN=localhost -addext subjectAltName=IP:127.0.0.1 -keyout view.key -out view.pem "
                                "2> /dev/null";
  if (std::system(make_cert.c_str()) != 0) return 1;
  nlohmann::json frame = {{"seq", 1}, {"vehicles", nlohmann::json::array()}};
  for (int v = 0; v < 32; ++v)
    frame["vehicles"].push_back({{"id", v}, {"trail", std::vector<double>(60, 12.5)}, {"state", "nmpc, solving"}});
  std::printf("%-6s %12s %16s  (GET /api/state, %zu bytes, median of %d)\n", "view", "kept alive", "new connection",
              frame.dump().size(), n);
  for (const bool tls : {false, true}) {
    HttpOptions o;
    o.token = "0123456789abcdef-operator";
    if (tls) {
      o.cert_file = dir + "/view.pem";
      o.key_file = dir + "/view.key";
    }
    LiveView view(o, {{"scenario", "bench"}}, {});
    view.PublishFrame(frame);
    const httplib::Headers auth = {{"Authorization", "Bearer " + o.token}};
    auto make = [&]() -> std::unique_ptr<httplib::Client> {
      auto c = std::make_unique<httplib::Client>((tls ? "https://127.0.0.1:" : "http://127.0.0.1:") +
                                                 std::to_string(view.port()));
      c->set_default_headers(auth);
      if (tls) c->set_ca_cert_path(o.cert_file.c_str());
      return c;
    };
    std::printf("%-6s %9.0f us %13.0f us\n", tls ? "https" : "http", MedianUs(n, true, make), MedianUs(n, false, make));
  }
  return 0;
}
