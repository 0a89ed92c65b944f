// The huxley driver against a frontseat played by the test on loopback
// TCP: it connects and asks for the sentences, hears the navigation and
// the samples, sends its heartbeat and setpoints, and after the frontseat
// drops the link it says so, connects again and numbers the samples on
// without a gap; the endpoint option's rules.
#include "auvmap/agent/vehicle/huxley_vehicle.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "auvmap/backseat/huxley.hpp"
#include "auvmap/common/demand.hpp"
#include "gpsfake.hpp"

namespace auvmap::agent::vehicle {
namespace {

namespace hx = backseat::huxley;
using ::testing::HasSubstr;

const GeodeticOrigin kOrigin{41.52, -70.67};
constexpr double kPi = 3.14159265358979323846;

/// The frontseat's end: a listener and the backseat's connection.
struct Frontseat {
  LineListener listener{"127.0.0.1", 0, "test"};
  std::optional<LineConnection> link;
  LocalFrame frame{kOrigin};
  std::vector<std::string> heard;

  bool Accept() {
    for (int i = 0; i < 200 && !link; ++i) {
      if (auto c = listener.Accept()) link = std::move(*c);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return link.has_value();
  }
  void Read() {
    if (!link) return;
    for (auto& l : link->ReadLines()) heard.push_back(l);
  }
  bool Heard(const std::string& address) const {
    for (const auto& l : heard)
      if (l.rfind("$" + address, 0) == 0) return true;
    return false;
  }
  void Send(double t, const Vector3& p, std::optional<double> sample = std::nullopt, double v_north = 1.5) {
    const auto [lat, lon] = frame.ToGeodetic(p);
    hx::Nvg n;
    n.time_s = n.computed_s = t;
    n.lat_deg = lat;
    n.lon_deg = lon;
    n.depth_m = p.z();
    if (sample) {
      hx::Ctd c;
      c.time_s = c.sample_s = t - 0.5;
      c.temperature_c = *sample;
      ASSERT_TRUE(link->Write(hx::Format(c)));
    }
    ASSERT_TRUE(link->Write(hx::Format(n)));
    ASSERT_TRUE(link->Write(hx::Format(hx::Nvr{t, v_north, 0, 0, 0, 0, 0})));
  }
};

HuxleyLinkConfig Link() {
  HuxleyLinkConfig c;
  c.vehicle_id = 3;
  return c;
}

/// Collects from the driver until done(all so far), for up to 2 s of wall.
VehicleArrivals CollectUntil(HuxleyVehicle& d, double& now, const std::function<bool(const VehicleArrivals&)>& done) {
  VehicleArrivals all;
  for (int i = 0; i < 200 && !done(all); ++i) {
    d.Wait(0.01, false);
    now += 0.01;
    VehicleArrivals in = d.Collect(now);
    all.navs.insert(all.navs.end(), in.navs.begin(), in.navs.end());
    all.samples.insert(all.samples.end(), in.samples.begin(), in.samples.end());
    all.rejects.insert(all.rejects.end(), in.rejects.begin(), in.rejects.end());
    all.events.insert(all.events.end(), in.events.begin(), in.events.end());
    if (in.frontseat) all.frontseat = in.frontseat;
  }
  return all;
}

bool HasEvent(const VehicleArrivals& a, const std::string& text) {
  for (const auto& e : a.events)
    if (e.text.find(text) != std::string::npos) return true;
  return false;
}

TEST(HuxleyVehicle, TalksToTheFrontseatAndReconnectsWithoutLosingASample) {
  Frontseat fs;
  HuxleyEndpoint e;
  e.port = fs.listener.port();
  e.reconnect_period_s = 0.05;
  HuxleyVehicle d(kOrigin, Link(), e, 10);
  double now = 0.0;
  d.Collect(now);
  ASSERT_TRUE(fs.Accept());
  d.Send(StepActions{}, now, true, "waiting");  // the heartbeat
  // Asked for the sentences, and the heartbeat.
  for (int i = 0; i < 100 && !fs.Heard("BPSTS"); ++i) {
    fs.Read();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(fs.Heard("BPLOG"));
  EXPECT_TRUE(fs.Heard("BPSTS"));
  fs.Send(1.0, Vector3(10, 20, 3));
  fs.Send(2.0, Vector3(11.5, 20, 3), 12.5);
  VehicleArrivals a = CollectUntil(d, now, [](const VehicleArrivals& x) { return x.samples.size() == 1; });
  ASSERT_EQ(a.navs.size(), 2u);
  EXPECT_NEAR((a.navs[1].p_W - Vector3(11.5, 20, 3)).norm(), 0.0, 0.01);
  ASSERT_EQ(a.samples.size(), 1u);
  EXPECT_EQ(a.samples[0].seq, 11u);  // on from the journal's last sample
  EXPECT_NEAR(a.samples[0].p_W.x(), 10.75, 0.01);  // halfway between the navigations
  EXPECT_DOUBLE_EQ(a.samples[0].value, 12.5);
  // Setpoints go out as BPRMB, in degrees.
  StepActions act;
  act.command = CommandAction{2, ActuatorState{}, false, Setpoints{kPi / 2, 4.0, 1.5}};
  d.Send(act, now, true, "planning");
  bool rmb = false;
  for (int i = 0; i < 100 && !rmb; ++i) {
    fs.Read();
    for (const auto& l : fs.heard) {
      const auto p = backseat::ParseSentence(l);
      if (!p.value || p.value->address() != "BPRMB") continue;
      const auto r = hx::ParseRmb(*p.value);
      ASSERT_TRUE(r.value) << r.error;
      EXPECT_NEAR(r.value->heading_rad, kPi / 2, 1e-6);
      EXPECT_DOUBLE_EQ(r.value->vertical, 4.0);
      rmb = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(rmb);
  // The frontseat drops the link: the driver says so and comes back.
  fs.link->Close();
  fs.link.reset();
  a = CollectUntil(d, now, [](const VehicleArrivals& x) { return x.frontseat && !x.frontseat->connected; });
  EXPECT_TRUE(HasEvent(a, "frontseat link down"));
  a = CollectUntil(d, now, [](const VehicleArrivals& x) { return x.frontseat && x.frontseat->connected; });
  EXPECT_TRUE(HasEvent(a, "frontseat link up (connection 2)"));
  ASSERT_TRUE(fs.Accept());
  fs.Send(3.0, Vector3(13, 20, 3));
  fs.Send(4.0, Vector3(14.5, 20, 3), 12.75);
  a = CollectUntil(d, now, [](const VehicleArrivals& x) { return !x.samples.empty(); });
  ASSERT_EQ(a.samples.size(), 1u);
  EXPECT_EQ(a.samples[0].seq, 12u);  // no gap across the reconnection
  EXPECT_THAT(d.Figures()[0], HasSubstr("connections 2"));
}

TEST(HuxleyVehicle, GpsdFixesCorrectTheFrontseatsPositionAtTheSurface) {
  using namespace testing_gpsfake;
  const int gpsd_port = FreePort();
  Gpsfake fake(gpsd_port);
  ASSERT_GT(fake.pid, 0) << "gpsfake did not start";
  Frontseat fs;
  HuxleyEndpoint e;
  e.port = fs.listener.port();
  HuxleyLinkConfig link = Link();
  link.mission_start_s = 12 * 3600.0;  // gpsfake's log starts at 12:00:00 UTC
  link.navigation.initial_sigma_m = 5.0;  // surfaced after a long dive: 6 m off is likely
  HuxleyVehicle d(kOrigin, link, e, 0,
                  std::make_unique<GpsdSource>("--gpsd", "127.0.0.1:" + std::to_string(gpsd_port), 0.2));
  double now = 0.0;
  d.Collect(now);
  ASSERT_TRUE(fs.Accept());
  // At the surface, still, and 6 m north of where the receiver puts it.
  for (int t = 10; t < 20; ++t) fs.Send(12 * 3600.0 + t, Vector3(6, 0, 0.2), std::nullopt, 0.0);
  VehicleArrivals a;
  for (int i = 0; i < 8 && d.link().counters().gnss_fused < 5; ++i) {  // gpsfake sends an epoch every 0.3 s
    VehicleArrivals more = CollectUntil(d, now, [&](const VehicleArrivals&) { return d.link().counters().gnss_fused >= 5; });
    a.navs.insert(a.navs.end(), more.navs.begin(), more.navs.end());
    a.rejects.insert(a.rejects.end(), more.rejects.begin(), more.rejects.end());
  }
  ASSERT_GE(d.link().counters().gnss_fused, 5u) << d.Figures()[0] << (a.rejects.empty() ? "" : "; " + a.rejects.back());
  EXPECT_NEAR(a.navs.front().p_W.x(), 6.0, 0.01);  // before any fix: the frontseat's
  fs.Send(12 * 3600.0 + 20, Vector3(6, 0, 0.2), std::nullopt, 0.0);
  a = CollectUntil(d, now, [](const VehicleArrivals& x) { return !x.navs.empty(); });
  ASSERT_FALSE(a.navs.empty());
  EXPECT_LT(std::abs(a.navs.back().p_W.x()), 1.5);  // corrected to the fixes (1.8 m each)
  EXPECT_LT(a.navs.back().p_cov(0, 0), 2.0);
  EXPECT_THAT(d.Describe(), HasSubstr("GNSS from gpsd 127.0.0.1:"));
}

TEST(HuxleyVehicle, SaysOnceThatItCannotConnectAndKeepsTrying) {
  int port = 0;
  {
    LineListener probe("127.0.0.1", 0, "test");
    port = probe.port();
  }  // closed: nothing listens there now
  HuxleyEndpoint e;
  e.port = port;
  e.reconnect_period_s = 0.01;
  HuxleyVehicle d(kOrigin, Link(), e, 0);
  double now = 0.0;
  VehicleArrivals a = CollectUntil(d, now, [](const VehicleArrivals&) { return false; });
  int said = 0;
  for (const auto& ev : a.events) said += ev.text.find("cannot connect") != std::string::npos;
  EXPECT_EQ(said, 1);
  EXPECT_THAT(d.Figures()[0], HasSubstr("connections 0 of"));
}

TEST(HuxleyVehicle, TheEndpointOptionsRules) {
  EXPECT_EQ(ParseHuxleyEndpoint("--huxley", "10.0.0.2:29500").host, "10.0.0.2");
  EXPECT_EQ(ParseHuxleyEndpoint("--huxley", "[::1]:29501").host, "::1");
  EXPECT_EQ(ParseHuxleyEndpoint("--huxley", "[::1]:29501").port, 29501);
  for (const char* bad : {"10.0.0.2", ":29500", "host:0", "host:70000", "host:29x"}) {
    try {
      ParseHuxleyEndpoint("--huxley", bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& err) {
      EXPECT_EQ(std::string(err.what()), std::string("--huxley = ") + bad + ": must be HOST:PORT, PORT in [1, 65535]");
    }
  }
}

}  // namespace
}  // namespace auvmap::agent::vehicle
