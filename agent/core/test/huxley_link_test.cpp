// The backseat's side of the Huxley interface: sentences in, navigation in
// NED with its covariance, samples placed between navigations and numbered
// on, the frontseat's status; every bad line a named reject.
#include "auvmap/agent/huxley_link.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/backseat/huxley.hpp"

namespace auvmap::agent {
namespace {

namespace hx = backseat::huxley;

struct Rig {
  Rig() : frame(GeodeticOrigin{41.5, -70.67}), link(frame, Config(), 41) {}
  static HuxleyLinkConfig Config() {
    HuxleyLinkConfig c;
    c.vehicle_id = 2;
    c.mission_start_s = 12 * 3600.0;  // the mission began at noon UTC
    c.noise_variance = 0.04;
    return c;
  }
  // The frontseat's navigation and velocities at mission time t, at p (NED).
  void Nav(double t, const Vector3& p, double heading, int quality = 0) {
    const auto [lat, lon] = frame.ToGeodetic(p);
    hx::Nvg n;
    n.time_s = n.computed_s = 12 * 3600.0 + t;
    n.lat_deg = lat;
    n.lon_deg = lon;
    n.depth_m = p.z();
    n.heading_rad = heading;
    n.position_quality = quality;
    link.Receive(hx::Format(n), t);
    link.Receive(hx::Format(hx::Nvr{12 * 3600.0 + t, 1.5 * std::cos(heading), 1.5 * std::sin(heading), 0.0, 0.0, 0.0,
                                    0.02}),
                 t);
  }
  void Ctd(double t, double value) {
    hx::Ctd c;
    c.time_s = c.sample_s = 12 * 3600.0 + t;
    c.temperature_c = value;
    link.Receive(hx::Format(c), t);
  }
  LocalFrame frame;
  HuxleyLink link;
};

TEST(HuxleyLink, NavigationBecomesNedWithTheClockAndBodyVelocities) {
  Rig r;
  EXPECT_EQ(r.link.Connected(0.0).size(), 7u);  // BPLOG for each sentence read
  r.Nav(3.0, Vector3(100, -50, 4), 0.5);
  const VehicleArrivals a = r.link.Take();
  ASSERT_EQ(a.navs.size(), 1u);
  EXPECT_NEAR((a.navs[0].p_W - Vector3(100, -50, 4)).norm(), 0.0, 0.01);
  EXPECT_DOUBLE_EQ(a.navs[0].t_s, 3.0);
  EXPECT_EQ(a.navs[0].step, 3u);
  EXPECT_EQ(a.clock_steps, (std::vector<std::uint64_t>{3}));
  EXPECT_NEAR(a.navs[0].nu_B[0], 1.5, 1e-3);  // all surge, heading along the velocity
  EXPECT_NEAR(a.navs[0].nu_B[1], 0.0, 1e-3);
  EXPECT_NEAR(a.navs[0].nu_B[5], 0.02, 1e-6);
  EXPECT_GT(a.navs[0].p_cov(0, 0), 0.0);
  ASSERT_TRUE(a.frontseat);
  EXPECT_TRUE(a.frontseat->connected);
  EXPECT_TRUE(a.rejects.empty());
}

TEST(HuxleyLink, TheCovarianceIsExactlySymmetricAlongATurningTrack) {
  Rig r;
  r.link.Connected(0.0);
  for (int t = 1; t <= 120; ++t) r.Nav(t, Vector3(20 * std::cos(0.05 * t), 20 * std::sin(0.05 * t), 5), 0.05 * t + 1.6);
  for (const NavMessage& n : r.link.Take().navs) EXPECT_EQ(n.p_cov, n.p_cov.transpose()) << "t = " << n.t_s;
}

TEST(HuxleyLink, TheHeartbeatKeepsUpWithAVehicleFasterThanRealTime) {
  Rig r;
  r.link.Connected(0.0);
  EXPECT_EQ(r.link.Outgoing(0.0, std::nullopt, true, "").size(), 1u);
  r.Nav(1.0, Vector3(0, 0, 3), 0.0);
  EXPECT_EQ(r.link.Outgoing(0.1, std::nullopt, true, "").size(), 1u);  // 1 s of the vehicle's time in 0.1 s of wall
  EXPECT_EQ(r.link.Outgoing(0.2, std::nullopt, true, "").size(), 0u);
}

TEST(HuxleyLink, ThePayloadsGnssFixesCorrectTheFrontseatsErrorAtTheSurface) {
  Rig r;
  r.link.Connected(0.0);
  // The frontseat believes it is 6 m north of where it is (a dead-reckoned
  // error); the payload's receiver reports the truth at 1 m.
  auto fix_at = [&](double t, const Vector3& truth, int mode = 3) {
    const auto [lat, lon] = r.frame.ToGeodetic(truth);
    r.link.ReceiveGnss(GnssReading{12 * 3600.0 + t, lat, lon, mode, 1.0});
  };
  for (int t = 1; t <= 30; ++t) {
    const Vector3 truth(1.5 * t, 0, 0.2);
    r.Nav(t, truth + Vector3(6, 0, 0), 0.0);
    fix_at(t, truth);
  }
  VehicleArrivals a = r.link.Take();
  EXPECT_TRUE(a.rejects.empty()) << a.rejects.front();
  EXPECT_EQ(r.link.counters().gnss_fused, 30u);
  const NavMessage& last = a.navs.back();
  EXPECT_NEAR(last.p_W.x(), 45.0, 0.6);  // corrected to within the fixes' accuracy
  EXPECT_LT(last.p_cov(0, 0), 1.0);
  // Below the antenna's depth, or without a solution: not fused, named.
  r.Nav(31, Vector3(46.5 + 6, 0, 3.0), 0.0);
  fix_at(31, Vector3(46.5, 0, 3.0));
  fix_at(31, Vector3(46.5, 0, 3.0), 1);
  a = r.link.Take();
  ASSERT_EQ(a.rejects.size(), 2u);
  EXPECT_NE(a.rejects[0].find("deeper than the antenna's 0.5 m: not fused"), std::string::npos) << a.rejects[0];
  EXPECT_NE(a.rejects[1].find("mode 1: must be a 2D or 3D fix"), std::string::npos) << a.rejects[1];
  EXPECT_EQ(r.link.counters().gnss_fused, 30u);
}

TEST(HuxleyLink, APayloadCtdsSamplesAreStampedOnArrivalAndTheFrontseatsIgnored) {
  HuxleyLinkConfig c = Rig::Config();
  c.frontseat_ctd = false;
  LocalFrame frame(GeodeticOrigin{41.5, -70.67});
  HuxleyLink link(frame, c, 0);
  link.Connected(100.0);
  auto nav = [&](double t, double x, double wall) {
    const auto [lat, lon] = frame.ToGeodetic(Vector3(x, 0, 3));
    hx::Nvg n;
    n.time_s = n.computed_s = 12 * 3600.0 + t;
    n.lat_deg = lat;
    n.lon_deg = lon;
    n.depth_m = 3;
    link.Receive(hx::Format(n), wall);
    link.Receive(hx::Format(hx::Nvr{12 * 3600.0 + t, 1.0, 0, 0, 0, 0, 0}), wall);
  };
  link.ReceiveSample(12.0, 100.1);  // before any navigation: nowhere to place it
  nav(10.0, 10.0, 100.2);
  hx::Ctd ctd;
  ctd.time_s = ctd.sample_s = 12 * 3600.0 + 10.0;
  ctd.temperature_c = 11.0;
  link.Receive(hx::Format(ctd), 100.3);  // the frontseat's: not the samples now
  link.ReceiveSample(12.5, 100.7);       // 0.5 s of wall after the navigation came
  nav(11.0, 11.0, 101.2);
  const VehicleArrivals a = link.Take();
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_NE(a.rejects[0].find("no navigation yet to place it"), std::string::npos) << a.rejects[0];
  ASSERT_EQ(a.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(a.samples[0].value, 12.5);
  EXPECT_NEAR(a.samples[0].t_s, 10.5, 1e-9);
  EXPECT_NEAR(a.samples[0].p_W.x(), 10.5, 0.01);
  EXPECT_EQ(a.samples[0].seq, 1u);
}

TEST(HuxleyLink, TheCovarianceGrowsUnderwaterAndFallsAtAGnssFix) {
  Rig r;
  r.link.Connected(0.0);
  for (int t = 1; t <= 200; ++t) r.Nav(t, Vector3(1.5 * t, 0, 5), 0.0);
  const double dr = r.link.Take().navs.back().p_cov(0, 0);
  r.Nav(201, Vector3(301.5, 0, 0.2), 0.0, 1);
  const double fixed = r.link.Take().navs.back().p_cov(0, 0);
  EXPECT_GT(dr, 0.5);
  EXPECT_LT(fixed, 9.0);  // at most the fix's 3 m sigma
  EXPECT_LT(fixed, dr);
}

TEST(HuxleyLink, SamplesArePlacedBetweenNavigationsAndNumberedOn) {
  Rig r;
  r.link.Connected(0.0);
  r.Nav(10.0, Vector3(0, 0, 3), 0.0);
  r.Ctd(10.5, 12.5);  // waits for the navigation after it
  EXPECT_TRUE(r.link.Take().samples.empty());
  r.Nav(11.0, Vector3(1.5, 0, 3), 0.0);
  const VehicleArrivals a = r.link.Take();
  ASSERT_EQ(a.samples.size(), 1u);
  EXPECT_EQ(a.samples[0].seq, 42u);  // after the journal's 41
  EXPECT_NEAR(a.samples[0].p_W.x(), 0.75, 1e-2);
  EXPECT_EQ(a.samples[0].value, 12.5);
  EXPECT_EQ(a.samples[0].noise_variance, 0.04);
  EXPECT_DOUBLE_EQ(a.samples[0].t_s, 10.5);
  r.Ctd(2.0, 11.0);  // long before any navigation kept: not placed at a guess
  const VehicleArrivals b = r.link.Take();
  EXPECT_TRUE(b.samples.empty());
  ASSERT_EQ(b.rejects.size(), 1u);
  EXPECT_EQ(b.rejects[0],
            "vehicle 2 frontseat: BFCTD sample at t = 2 s: no navigation within 2 s (nearest at 10 s): not placed");
}

TEST(HuxleyLink, BadAndOutOfOrderLinesAreNamedRejects) {
  Rig r;
  r.link.Connected(0.0);
  r.Nav(20.0, Vector3(0, 0, 3), 0.0);
  r.link.Receive("$BFNVG,garbage*00", 20.1);
  r.Nav(15.0, Vector3(0, 0, 3), 0.0);
  const VehicleArrivals a = r.link.Take();
  EXPECT_EQ(a.navs.size(), 1u);
  ASSERT_GE(a.rejects.size(), 2u);
  EXPECT_NE(a.rejects[0].find("checksum"), std::string::npos) << a.rejects[0];
  EXPECT_EQ(a.rejects[1], "vehicle 2 frontseat: BFNVG at t = 15 s: before the last navigation (20 s): out of order");
}

TEST(HuxleyLink, TheFrontseatsStatusAndTheLinesOut) {
  Rig r;
  r.link.Connected(0.0);
  r.link.Receive(hx::Format(hx::Ctl{12 * 3600.0 + 1, true}), 1.0);
  r.link.Receive(hx::Format(hx::Mis{12 * 3600.0 + 1, "survey", "Running"}), 1.0);
  VehicleArrivals a = r.link.Take();
  EXPECT_TRUE(a.frontseat->backseat_control);
  EXPECT_TRUE(a.frontseat->mission_running);
  EXPECT_EQ(a.frontseat->heard_s, 1.0);
  ASSERT_FALSE(a.events.empty());
  EXPECT_EQ(a.events.back().text, "the frontseat handed control to the backseat");
  const auto out = r.link.Outgoing(2.0, Setpoints{M_PI, 4.5, 1.25}, true, "mapping");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].substr(0, 6), "$BPSTS");
  const auto rmb = hx::ParseRmb(*backseat::ParseSentence(out[1]).value);
  ASSERT_TRUE(rmb.value) << rmb.error;
  EXPECT_NEAR(rmb.value->heading_rad, M_PI, 1e-6);
  EXPECT_EQ(rmb.value->vertical, 4.5);
  EXPECT_EQ(rmb.value->speed, 1.25);
  EXPECT_EQ(r.link.Outgoing(2.5, std::nullopt, true, "mapping").size(), 0u);  // the heartbeat is 1 s
  EXPECT_EQ(r.link.Outgoing(3.0, std::nullopt, true, "mapping").size(), 1u);
  hx::Ack refused;
  refused.time_s = 12 * 3600.0 + 3;
  refused.acknowledged = "BPRMB";
  refused.status = hx::Ack::Status::kNotProcessed;
  refused.description = "the backseat does not have control";
  r.link.Receive(hx::Format(refused), 3.0);
  r.link.Receive(backseat::FormatSentence("BFSHT", {"120004.000"}), 4.0);
  a = r.link.Take();
  EXPECT_EQ(a.frontseat->fault, "the frontseat shuts the payload down");
  bool told = false;
  for (const auto& e : a.events)
    told = told || e.text == "the frontseat did not take the setpoints: the backseat does not have control";
  EXPECT_TRUE(told);
  r.link.Disconnected(5.0);
  EXPECT_FALSE(r.link.Take().frontseat->connected);
  EXPECT_TRUE(r.link.Outgoing(6.0, Setpoints{}, true, "").empty());  // nothing over a closed link
}

}  // namespace
}  // namespace auvmap::agent
