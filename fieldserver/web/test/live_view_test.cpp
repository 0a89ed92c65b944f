// The live view's HTTP server on this host's loopback, through
// cpp-httplib's client: the page, the API, the event stream (the latest
// frame only, a stuck reader does not hold up the publisher), the
// operator's weights, and the access token.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

// Eigen (through live_view.hpp) before httplib.h: glibc's resolv.h, which
// httplib.h includes, defines a macro _res that Eigen uses as a name.
#include "auvmap/common/demand.hpp"
#include "auvmap/fieldserver/live_view.hpp"

#include <httplib.h>

namespace auvmap::fieldserver {
namespace {

using nlohmann::json;

json Config() { return {{"scenario", "t"}, {"grid", {{"cells", {2, 2, 1}}}}}; }

MapLayers Layers() {
  MapLayers l;
  l.version = 3;
  l.nx = 2;
  l.ny = 2;
  l.nz = 1;
  l.estimate = {1, 2, 3, 4};
  l.variance = {0.5f, 0.5f, 0.5f, 0.5f};
  l.flow_north = l.flow_east = {0, 0, 0, 0};
  return l;
}

TEST(LiveView, ServesThePageConfigStateLayersAndTakesWeights) {
  LiveView view(HttpOptions{}, Config(), mission::MissionWeights{});
  ASSERT_GT(view.port(), 0);
  EXPECT_EQ(view.url(), "http://127.0.0.1:" + std::to_string(view.port()) + "/");
  httplib::Client c("127.0.0.1", view.port());
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<canvas id=\"map\""), std::string::npos);
  auto js = c.Get("/view.js");
  ASSERT_TRUE(js);
  EXPECT_NE(js->body.find("EventSource"), std::string::npos);
  EXPECT_EQ(json::parse(c.Get("/api/config")->body)["scenario"], "t");
  EXPECT_EQ(c.Get("/api/state")->status, 503);  // nothing published yet
  view.PublishFrame({{"seq", 1}});
  EXPECT_EQ(json::parse(c.Get("/api/state")->body)["seq"], 1);
  view.PublishLayers(std::make_shared<const MapLayers>(Layers()));
  auto layer = c.Get("/api/layer?name=estimate&k=0");
  ASSERT_TRUE(layer);
  ASSERT_EQ(layer->status, 200);
  ASSERT_EQ(layer->body.size(), 16u);
  float v[4];
  std::memcpy(v, layer->body.data(), sizeof v);
  EXPECT_FLOAT_EQ(v[3], 4.0f);
  EXPECT_EQ(layer->get_header_value("X-Layers-Version"), "3");
  EXPECT_EQ(c.Get("/api/layer?name=truth&k=0")->status, 404);
  auto bad = c.Get("/api/layer?name=estimate&k=x");
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(json::parse(bad->body)["error"], "k = x: must be a depth layer index");

  auto ok = c.Post("/api/weights", R"({"alpha_zone": 2, "zones": [{"polygon": [[0,0],[0,4],[4,4]]}]})", "application/json");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(json::parse(ok->body)["accepted"]["revision"], 1);
  auto refused = c.Post("/api/weights", R"({"alpha_zone": -2})", "application/json");
  EXPECT_EQ(refused->status, 400);
  EXPECT_EQ(json::parse(refused->body)["error"], "weights[revision 2].alpha_zone = -2: must be finite and >= 0");
  EXPECT_EQ(c.Post("/api/weights", "{not json", "application/json")->status, 400);
  auto next = c.Post("/api/weights", R"({"alpha_info": 3})", "application/json");
  ASSERT_EQ(next->status, 200);
  const auto taken = view.TakeWeights();
  ASSERT_EQ(taken.size(), 2u);
  EXPECT_EQ(taken[0].revision, 1u);
  EXPECT_EQ(taken[1].revision, 2u);
  EXPECT_EQ(taken[1].zones.size(), 1u);  // the second builds on the first
  EXPECT_DOUBLE_EQ(taken[1].alpha_info, 3.0);
  EXPECT_TRUE(view.TakeWeights().empty());
  mission::MissionWeights elsewhere;
  elsewhere.revision = 9;
  view.SetWeights(elsewhere);
  EXPECT_EQ(json::parse(c.Post("/api/weights", "{}", "application/json")->body)["accepted"]["revision"], 10);
}

TEST(LiveView, EventsCarryTheLatestFrameAndAStuckReaderHoldsNothingUp) {
  LiveView view(HttpOptions{}, Config(), mission::MissionWeights{});
  // A reader that asks for the stream and never reads a byte.
  httplib::Client stuck_client("127.0.0.1", view.port());
  std::thread stuck([&] {
    stuck_client.set_read_timeout(3, 0);
    stuck_client.Get("/api/events", [](const char*, std::size_t) {
      std::this_thread::sleep_for(std::chrono::seconds(3));
      return false;
    });
  });
  std::string got;
  httplib::Client c("127.0.0.1", view.port());
  std::thread reader([&] {
    c.Get("/api/events", [&](const char* data, std::size_t n) {
      got.append(data, n);
      return got.find("\"seq\":500") == std::string::npos;
    });
  });
  // Big frames, fast: the publisher never waits for either reader.
  const std::string pad(20000, 'x');
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 1; i <= 500; ++i) {
    view.PublishFrame({{"seq", i}, {"pad", pad}});
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const double publish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  reader.join();
  stuck.join();
  EXPECT_LT(publish_s, 10.0);  // a bound far above 500 x 2 ms: a blocked publisher would hang here
  EXPECT_EQ(got.rfind("data: ", 0), 0u);
  EXPECT_NE(got.find("\"seq\":500"), std::string::npos);
  EXPECT_GE(view.frames_served(), 1u);
}

std::string TempFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string Refusal(const std::string& spec, const HttpFiles& files) {
  try {
    ParseHttp(spec, files);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(LiveView, TheOptionsAreCheckedBeforeAnythingStarts) {
  const std::string op = TempFile("operator.token", "0123456789abcdef-operator\n");
  const std::string viewer = TempFile("viewer.token", "0123456789abcdef-viewer\n");
  const std::string cert = TempFile("view.pem", "x"), key = TempFile("view.key", "x");
  EXPECT_FALSE(ParseHttp("off", {}));
  EXPECT_EQ(ParseHttp("8081", {})->port, 8081);
  EXPECT_EQ(ParseHttp("[::1]:0", {})->host, "::1");
  EXPECT_THROW(ParseHttp("127.0.0.1:70000", {}), InputError);
  EXPECT_THROW(ParseHttp("127.0.0.1:", {}), InputError);
  EXPECT_EQ(Refusal("0.0.0.0:8080", {}),
            "--http = 0.0.0.0:8080: beyond localhost the view needs an access token (--http-token-file)");
  EXPECT_EQ(Refusal("0.0.0.0:8080", {op, "", "", ""}),
            "--http = 0.0.0.0:8080: beyond localhost the view needs HTTPS (--http-cert and --http-key; `auvmap certs` "
            "makes them), or its token crosses the network in clear");
  EXPECT_EQ(Refusal("0.0.0.0:8080", {op, "", cert, key}), "accepted");
  EXPECT_EQ(Refusal("127.0.0.1:0", {TempFile("short", "short\n"), "", "", ""}),
            "--http-token-file = " + testing::TempDir() + "/short: the token (its first line) must have at least 16 characters");
  EXPECT_EQ(Refusal("127.0.0.1:0", {"", viewer, "", ""}),
            "--http-viewer-token-file = " + viewer + ": needs the operator's token beside it (--http-token-file)");
  EXPECT_EQ(Refusal("127.0.0.1:0", {op, op, "", ""}),
            "--http-viewer-token-file = " + op + ": must differ from the operator's token");
  EXPECT_EQ(Refusal("127.0.0.1:0", {"", "", cert, ""}), "--http-cert = " + cert + ": needs its key (--http-key)");
  EXPECT_EQ(Refusal("127.0.0.1:0", {"", "", "", key}), "--http-key = " + key + ": needs its certificate (--http-cert)");
  EXPECT_EQ(Refusal("127.0.0.1:0", {"", "", "/nonexistent.pem", key}), "--http-cert = /nonexistent.pem: cannot be read");
  const auto o = ParseHttp("127.0.0.1:0", {op, viewer, "", ""});
  ASSERT_TRUE(o);
  EXPECT_EQ(o->token, "0123456789abcdef-operator");
  EXPECT_EQ(o->viewer_token, "0123456789abcdef-viewer");
}

// The session cookie a login answer sets ("" when none).
std::string SessionCookie(const httplib::Result& r) {
  if (!r) return "";
  const std::string c = r->get_header_value("Set-Cookie");
  return c.substr(0, c.find(';'));
}

TEST(LiveView, WithTokensEveryApiRequestNeedsALoginAndOnlyTheOperatorSetsWeights) {
  HttpOptions o;
  o.token = "0123456789abcdef-operator";
  o.viewer_token = "0123456789abcdef-viewer";
  LiveView view(o, Config(), mission::MissionWeights{});
  EXPECT_EQ(view.url(), "http://127.0.0.1:" + std::to_string(view.port()) + "/");  // no token in it
  httplib::Client c("127.0.0.1", view.port());
  EXPECT_EQ(c.Get("/")->status, 200);  // the page holds no data
  EXPECT_EQ(c.Get("/api/config")->status, 401);
  EXPECT_EQ(json::parse(c.Get("/api/session")->body)["role"], "none");
  // A token in the address is refused even when right.
  const auto in_url = c.Get("/api/config?token=0123456789abcdef-operator");
  EXPECT_EQ(in_url->status, 400);
  EXPECT_NE(in_url->body.find("token in the URL: refused"), std::string::npos);
  EXPECT_EQ(c.Post("/api/login", R"({"token": "wrong-token-0123456"})", "application/json")->status, 401);
  EXPECT_EQ(c.Post("/api/login", "not json", "application/json")->status, 400);
  EXPECT_EQ(c.Post("/api/login", R"({"token": 7})", "application/json")->status, 400);

  const auto as_viewer = c.Post("/api/login", R"({"token": "0123456789abcdef-viewer"})", "application/json");
  ASSERT_EQ(as_viewer->status, 200);
  EXPECT_EQ(json::parse(as_viewer->body)["role"], "viewer");
  const std::string set = as_viewer->get_header_value("Set-Cookie");
  EXPECT_NE(set.find("HttpOnly"), std::string::npos);
  EXPECT_NE(set.find("SameSite=Strict"), std::string::npos);
  EXPECT_EQ(set.find("Secure"), std::string::npos);  // plain HTTP on loopback
  const httplib::Headers viewer = {{"Cookie", SessionCookie(as_viewer)}};
  EXPECT_EQ(c.Get("/api/config", viewer)->status, 200);
  EXPECT_EQ(json::parse(c.Get("/api/session", viewer)->body)["role"], "viewer");
  const auto refused = c.Post("/api/weights", viewer, R"({"alpha_info": 2})", "application/json");
  EXPECT_EQ(refused->status, 403);
  EXPECT_EQ(json::parse(refused->body)["error"], "weights: only the operator may set them (this session is read-only)");
  EXPECT_TRUE(view.TakeWeights().empty());

  const auto as_operator = c.Post("/api/login", R"({"token": "0123456789abcdef-operator"})", "application/json");
  ASSERT_EQ(as_operator->status, 200);
  const httplib::Headers op = {{"Cookie", SessionCookie(as_operator)}};
  EXPECT_EQ(c.Post("/api/weights", op, R"({"alpha_info": 2})", "application/json")->status, 200);
  EXPECT_EQ(c.Post("/api/weights", {{"Authorization", "Bearer 0123456789abcdef-operator"}}, R"({"alpha_info": 3})",
                   "application/json")
                ->status,
            200);
  EXPECT_EQ(view.TakeWeights().size(), 2u);
  EXPECT_EQ(c.Get("/api/config", {{"Cookie", "auvmap_session=0123"}})->status, 401);  // a made-up session
  EXPECT_EQ(c.Post("/api/logout", op, "", "application/json")->status, 200);
  EXPECT_EQ(c.Get("/api/config", op)->status, 401);  // the session ended
}

TEST(LiveView, OnlyTheOperatorWithdrawsAndOnlyTheAuthoritysListIsTaken) {
  HttpOptions o;
  o.token = "0123456789abcdef-operator";
  o.viewer_token = "0123456789abcdef-viewer";
  LiveView view(o, Config(), mission::MissionWeights{});
  httplib::Client c("127.0.0.1", view.port());
  const httplib::Headers op = {{"Authorization", "Bearer 0123456789abcdef-operator"}};
  const std::string body = R"({"signed_list": "not signed", "crl": "none"})";
  EXPECT_EQ(c.Post("/api/withdrawals", op, body, "application/json")->status, 404);  // security off
  view.AcceptWithdrawals(TempFile("ca.pem", "not a certificate\n"));
  const auto viewer = c.Post("/api/withdrawals", {{"Authorization", "Bearer 0123456789abcdef-viewer"}}, body,
                             "application/json");
  EXPECT_EQ(viewer->status, 403);
  EXPECT_EQ(json::parse(viewer->body)["error"],
            "withdrawals: only the operator may withdraw a vehicle (this session is read-only)");
  EXPECT_EQ(c.Post("/api/withdrawals", op, R"({"signed_list": 1})", "application/json")->status, 400);
  const auto unsigned_list = c.Post("/api/withdrawals", op, body, "application/json");
  EXPECT_EQ(unsigned_list->status, 400);
  EXPECT_NE(unsigned_list->body.find("withdrawals.signed_list"), std::string::npos) << unsigned_list->body;
  EXPECT_TRUE(view.TakeWithdrawals().empty());
}

// Runs a shell command; true when it exits 0.
bool Shell(const std::string& command) { return std::system(command.c_str()) == 0; }

TEST(LiveView, WithACertificateItServesHttpsOnly) {
  const std::string dir = testing::TempDir();
  ASSERT_TRUE(Shell("cd '" + dir + "' && openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 "
                    "-subj /CN=localhost -addext subjectAltName=IP:127.0.0.1 -keyout view.key -out view.pem 2> /dev/null"));
  HttpOptions o;
  o.cert_file = dir + "/view.pem";
  o.key_file = dir + "/view.key";
  o.token = "0123456789abcdef-operator";
  LiveView view(o, Config(), mission::MissionWeights{});
  EXPECT_EQ(view.url(), "https://127.0.0.1:" + std::to_string(view.port()) + "/");
  httplib::SSLClient tls("127.0.0.1", view.port());
  tls.set_ca_cert_path(o.cert_file.c_str());
  tls.enable_server_certificate_verification(true);
  const auto login = tls.Post("/api/login", R"({"token": "0123456789abcdef-operator"})", "application/json");
  ASSERT_TRUE(login) << httplib::to_string(login.error());
  EXPECT_EQ(login->status, 200);
  EXPECT_NE(login->get_header_value("Set-Cookie").find("; Secure"), std::string::npos);
  EXPECT_EQ(tls.Get("/api/config", {{"Cookie", SessionCookie(login)}})->status, 200);
  httplib::Client plain("127.0.0.1", view.port());
  EXPECT_FALSE(plain.Get("/api/session"));  // no plain HTTP on the HTTPS port
  // A certificate file that is not one.
  HttpOptions bad = o;
  bad.cert_file = TempFile("bad.pem", "not a certificate\n");
  EXPECT_THROW(LiveView(bad, Config(), mission::MissionWeights{}), InputError);
}

}  // namespace
}  // namespace auvmap::fieldserver
