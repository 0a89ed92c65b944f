// The frontseat emulator: what it sends (checked by parsing it back with
// the Huxley parsers and the local frame), who has control and when, the
// setpoints it takes and refuses, and each fault on the mission clock.
#include "auvmap/simulator/frontseat.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/backseat/huxley.hpp"
#include "auvmap/common/demand.hpp"

namespace auvmap::simulator {
namespace {

namespace hx = backseat::huxley;

struct Rig {
  explicit Rig(const std::string& faults = "")
      : frame(GeodeticOrigin{41.5, -70.67}),
        fs(3, frame, AutopilotParams{}, Setpoints{0.5, 3.0, 1.5},
           FrontseatConfig{5.0, 5.0, 1.5, ParseFrontseatFaults(faults, "--frontseat-faults")}) {
    truth.eta << 10, 20, 3, 0.01, -0.02, 1.25;
    truth.nu << 1.5, 0.05, -0.01, 0.001, 0.002, 0.03;
    nav.p_W = Vector3(10.4, 19.7, 3.05);
  }
  std::vector<std::string> StepAt(double t, std::vector<SampleRecord> samples = {}) {
    return fs.Step(t, nav, truth, samples);
  }
  LocalFrame frame;
  FrontseatEmulator fs;
  VehicleState truth;
  NavFix nav;
};

std::vector<backseat::Sentence> Parse(const std::vector<std::string>& lines, const std::string& address) {
  std::vector<backseat::Sentence> out;
  for (const auto& l : lines) {
    const auto p = backseat::ParseSentence(l);
    if (p.value && p.value->address() == address) out.push_back(*p.value);
  }
  return out;
}

std::string Rmb(double t, double heading_deg, double depth, double speed) {
  hx::Rmb r;
  r.time_s = t;
  r.heading_rad = hx::YawRadians(heading_deg);
  r.vertical = depth;
  r.speed = speed;
  return hx::Format(r);
}

TEST(Frontseat, NavigationVelocitiesAndSamplesGoOutInWireUnits) {
  Rig r;
  r.fs.Connected(0.0);
  SampleRecord s;
  s.t_s = 11.5;
  s.value = 12.25;
  s.nav.p_W = Vector3(10, 20, 3);
  const auto out = r.StepAt(12.0, {s});
  const auto nvg = Parse(out, "BFNVG");
  ASSERT_EQ(nvg.size(), 1u);
  const auto n = hx::ParseNvg(nvg[0]);
  ASSERT_TRUE(n.value) << n.error;
  const Vector3 p = r.frame.ToNed(n.value->lat_deg, n.value->lon_deg, n.value->depth_m);
  EXPECT_NEAR((p - r.nav.p_W).norm(), 0.0, 0.01);  // minutes to 6 decimals
  EXPECT_NEAR(n.value->heading_rad, 1.25, 1e-4);
  EXPECT_DOUBLE_EQ(n.value->time_s, 12.0);
  const auto nvr = hx::ParseNvr(Parse(out, "BFNVR").at(0));
  ASSERT_TRUE(nvr.value) << nvr.error;
  const Vector3 v = RotationZyx(0.01, -0.02, 1.25) * Vector3(1.5, 0.05, -0.01);
  EXPECT_NEAR(nvr.value->v_north_m_s, v.x(), 1e-4);
  EXPECT_NEAR(nvr.value->v_east_m_s, v.y(), 1e-4);
  EXPECT_NEAR(nvr.value->yaw_rate_rad_s, 0.03, 1e-5);
  const auto ctd = hx::ParseCtd(Parse(out, "BFCTD").at(0));
  ASSERT_TRUE(ctd.value) << ctd.error;
  EXPECT_NEAR(ctd.value->temperature_c, 12.25, 1e-6);
  EXPECT_DOUBLE_EQ(ctd.value->sample_s, 11.5);
  EXPECT_TRUE(r.StepAt(13.0).size() > 0);
  r.fs.Disconnected(13.5);
  EXPECT_TRUE(r.StepAt(14.0).empty());  // nothing goes out over a closed link
}

TEST(Frontseat, ControlNeedsALinkAndAHeartbeatAndSetpointsNeedControl) {
  Rig r;
  r.fs.Connected(0.0);
  r.fs.Receive(Rmb(0.5, 90, 5, 1.2), 0.5);
  auto out = r.StepAt(1.0);
  EXPECT_FALSE(r.fs.backseat_control());
  EXPECT_EQ(r.fs.setpoints().depth_m, 3.0);  // the frontseat's own
  auto ack = hx::ParseAck(Parse(out, "BFACK").at(0));
  ASSERT_TRUE(ack.value);
  EXPECT_EQ(ack.value->status, hx::Ack::Status::kNotProcessed);
  EXPECT_EQ(ack.value->description, "the backseat does not have control");

  r.fs.Receive(hx::Format(hx::Sts{1.5, true, "ok"}), 1.5);
  out = r.StepAt(2.0);
  EXPECT_TRUE(r.fs.backseat_control());
  const auto ctl = hx::ParseCtl(Parse(out, "BFCTL").at(0));
  ASSERT_TRUE(ctl.value);
  EXPECT_TRUE(ctl.value->backseat_control);
  r.fs.Receive(Rmb(2.5, 90, 150, 1.2), 2.5);  // deeper than the vehicle's 100 m
  out = r.StepAt(3.0);
  EXPECT_NEAR(r.fs.setpoints().heading_rad, M_PI / 2, 1e-9);
  EXPECT_EQ(r.fs.setpoints().depth_m, 100.0);
  ack = hx::ParseAck(Parse(out, "BFACK").at(0));
  EXPECT_EQ(ack.value->status, hx::Ack::Status::kProcessed);
  EXPECT_EQ(ack.value->description, "depth 150 m deeper than the maximum 100 m");
  EXPECT_EQ(r.fs.counters().clamped, 1u);

  hx::Rmb rudder;
  rudder.time_s = 3.5;
  rudder.rudder_mode = true;
  r.fs.Receive(hx::Format(rudder), 3.5);
  out = r.StepAt(4.0);
  ack = hx::ParseAck(Parse(out, "BFACK").at(0));
  EXPECT_EQ(ack.value->status, hx::Ack::Status::kInvalid);
  r.fs.Receive("$BPRMB,garbage*00", 4.5);
  EXPECT_EQ(r.fs.counters().malformed, 1u);

  // No heartbeat for more than 5 s: control taken back, the last setpoints held.
  r.StepAt(6.4);  // the last heartbeat at 1.5 s
  EXPECT_TRUE(r.fs.backseat_control());
  r.StepAt(6.6);
  EXPECT_FALSE(r.fs.backseat_control());
  EXPECT_EQ(r.fs.setpoints().depth_m, 100.0);
  bool logged = false;
  for (const auto& l : r.fs.TakeLog()) logged = logged || l.find("no heartbeat for 5 s") != std::string::npos;
  EXPECT_TRUE(logged);
}

TEST(Frontseat, FaultsOnTheMissionClock) {
  Rig r("refuse@0+10,takeback@20+5,drop@30,malformed@40,stale@50");
  r.fs.Connected(0.0);
  for (int t = 1; t <= 60; ++t) {
    r.fs.Receive(hx::Format(hx::Sts{t - 0.5, true, "ok"}), t - 0.5);
    const auto out = r.StepAt(t);
    const bool control = r.fs.backseat_control();
    const bool expected = (t >= 10 && t < 20) || t >= 25;  // refused until 10, taken back 20 to 25
    EXPECT_EQ(control, expected) << t;
    EXPECT_EQ(r.fs.TakeDrop(), t == 30) << t;
    if (t == 40) {
      int bad_checksum = 0, bad_heading = 0;
      for (const auto& l : out) {
        const auto p = backseat::ParseSentence(l);
        if (!p.value) ++bad_checksum;
        else if (p.value->address() == "BFNVG" && !hx::ParseNvg(*p.value).value) ++bad_heading;
      }
      EXPECT_EQ(bad_checksum, 1);
      EXPECT_EQ(bad_heading, 1);
    }
    if (t == 50) {
      const auto navs = Parse(out, "BFNVG");
      ASSERT_EQ(navs.size(), 2u);
      EXPECT_DOUBLE_EQ(hx::ParseNvg(navs[1]).value->time_s, 45.0);
    }
  }
}

TEST(Frontseat, TheFaultListsRules) {
  auto message = [](const std::string& spec) {
    try {
      ParseFrontseatFaults(spec, "--frontseat-faults");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(""), "accepted");
  EXPECT_EQ(message("drop@30,takeback@60+20"), "accepted");
  EXPECT_EQ(message("explode@3"),
            "--frontseat-faults = explode@3: the kind must be refuse, takeback, drop, malformed or stale");
  EXPECT_EQ(message("takeback@60"),
            "--frontseat-faults = takeback@60: takeback needs a duration: takeback@T+SECONDS, SECONDS > 0");
  EXPECT_EQ(message("drop@30+5"), "--frontseat-faults = drop@30+5: drop takes no duration");
  EXPECT_EQ(message("drop@-1"), "--frontseat-faults = drop@-1: the time must be seconds >= 0 of the mission");
  EXPECT_EQ(message("drop"), "--frontseat-faults = drop: must be KIND@T or KIND@T+DURATION");
}

}  // namespace
}  // namespace auvmap::simulator
