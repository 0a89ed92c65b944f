// The Huxley sentences: each field's unit converted at the wire (checked by
// hand against the conversions: 1 minute of arc is 1/60 degree, 1 uS/cm is
// 1e-4 S/m, 1 kPa is 1000 Pa), formatted and parsed back, and each bad
// field named.
#include "auvmap/backseat/huxley.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace auvmap::backseat::huxley {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Sentence Sent(const std::string& line) {
  const auto p = ParseSentence(line);
  EXPECT_TRUE(p.value) << p.error;
  return p.value.value_or(Sentence{});
}

TEST(Huxley, NavigationFromTheWireIsSiAndNed) {
  // 41 deg 31.4812' N, 70 deg 40.3391' W; heading 270 deg; pitch -5 deg.
  const std::string line = FormatSentence(
      "BFNVG", {"153000.50", "4131.4812", "N", "07040.3391", "W", "1", "12.5", "3.25", "270.0", "1.5", "-5.0",
                "153000.40"});
  const auto n = ParseNvg(Sent(line));
  ASSERT_TRUE(n.value) << n.error;
  EXPECT_DOUBLE_EQ(n.value->time_s, 15 * 3600 + 30 * 60 + 0.5);
  EXPECT_NEAR(n.value->lat_deg, 41.0 + 31.4812 / 60.0, 1e-12);
  EXPECT_NEAR(n.value->lon_deg, -(70.0 + 40.3391 / 60.0), 1e-12);
  EXPECT_EQ(n.value->position_quality, 1);
  EXPECT_EQ(n.value->altitude_m, 12.5);
  EXPECT_EQ(n.value->depth_m, 3.25);
  EXPECT_NEAR(n.value->heading_rad, 1.5 * 3.14159265358979323846, 1e-12);
  EXPECT_NEAR(n.value->roll_rad, 1.5 * kDeg, 1e-12);
  EXPECT_NEAR(n.value->pitch_rad, -5.0 * kDeg, 1e-12);
}

TEST(Huxley, EverySentenceFormatsAndParsesBack) {
  Nvg n;
  n.time_s = 3725.25;
  n.lat_deg = -33.8567844;
  n.lon_deg = 151.2152967;
  n.position_quality = 0;
  n.depth_m = 12.125;
  n.heading_rad = 0.75;
  n.roll_rad = -0.01;
  n.pitch_rad = 0.05;
  n.computed_s = 3725.2;
  const auto nb = ParseNvg(Sent(Format(n)));
  ASSERT_TRUE(nb.value) << nb.error;
  EXPECT_NEAR(nb.value->lat_deg, n.lat_deg, 1e-8);  // minutes to 6 decimals: 2 mm
  EXPECT_NEAR(nb.value->lon_deg, n.lon_deg, 1e-8);
  EXPECT_FALSE(nb.value->altitude_m);
  EXPECT_NEAR(nb.value->heading_rad, 0.75, 1e-3 * kDeg);
  EXPECT_NEAR(nb.value->computed_s, 3725.2, 1e-9);

  Nvr v{10.0, 1.25, -0.5, 0.125, 0.01, -0.02, 0.3};
  const auto vb = ParseNvr(Sent(Format(v)));
  ASSERT_TRUE(vb.value) << vb.error;
  EXPECT_NEAR(vb.value->v_north_m_s, 1.25, 1e-4);
  EXPECT_NEAR(vb.value->v_east_m_s, -0.5, 1e-4);
  EXPECT_NEAR(vb.value->v_down_m_s, 0.125, 1e-4);
  EXPECT_NEAR(vb.value->yaw_rate_rad_s, 0.3, 1e-4 * kDeg);

  Ctd c{20.0, 4.2913, 12.345678, 101325.0 + 30000.0, 19.9};
  const auto cb = ParseCtd(Sent(Format(c)));
  ASSERT_TRUE(cb.value) << cb.error;
  EXPECT_NEAR(cb.value->conductivity_s_m, 4.2913, 1e-7);
  EXPECT_NEAR(cb.value->temperature_c, 12.345678, 1e-6);
  EXPECT_NEAR(cb.value->pressure_pa, 131325.0, 1.0);
  // On the wire: 42913 uS/cm and 131.325 kPa.
  EXPECT_NE(Format(c).find(",42913.000,12.345678,131.325,"), std::string::npos) << Format(c);

  const auto ctl = ParseCtl(Sent(Format(Ctl{5.0, true})));
  ASSERT_TRUE(ctl.value);
  EXPECT_TRUE(ctl.value->backseat_control);
  const auto mis = ParseMis(Sent(Format(Mis{5.0, "survey, leg 2", "Running"})));
  ASSERT_TRUE(mis.value);
  EXPECT_TRUE(mis.value->running());
  EXPECT_EQ(mis.value->mission, "survey; leg 2");  // a comma cannot cross
  Ack a;
  a.time_s = 6.0;
  a.acknowledged = "BPRMB";
  a.command_time_s = 5.5;
  a.status = Ack::Status::kInvalid;
  a.description = "mode not supported";
  const auto ab = ParseAck(Sent(Format(a)));
  ASSERT_TRUE(ab.value) << ab.error;
  EXPECT_EQ(ab.value->acknowledged, "BPRMB");
  EXPECT_EQ(ab.value->status, Ack::Status::kInvalid);
  EXPECT_EQ(ab.value->description, "mode not supported");

  Rmb r;
  r.time_s = 7.0;
  r.heading_rad = YawRadians(350.0);
  r.vertical = 3.5;
  r.speed = 1.5;
  const std::string rmb = Format(r);
  EXPECT_NE(rmb.find("$BPRMB,000007.000,350.000,3.500,0,1.500,1,0*"), std::string::npos) << rmb;
  const auto rb = ParseRmb(Sent(rmb));
  ASSERT_TRUE(rb.value) << rb.error;
  EXPECT_TRUE(rb.value->HeadingDepthSpeed());
  EXPECT_NEAR(rb.value->heading_rad, 350.0 * kDeg, 1e-9);
  EXPECT_EQ(rb.value->vertical, 3.5);
  EXPECT_EQ(rb.value->speed, 1.5);
  Rmb rudder = r;
  rudder.rudder_mode = true;
  rudder.heading_rad = -10 * kDeg;
  rudder.speed_mode = false;
  rudder.speed = 900;
  const auto rr = ParseRmb(Sent(Format(rudder)));
  ASSERT_TRUE(rr.value) << rr.error;
  EXPECT_FALSE(rr.value->HeadingDepthSpeed());
  EXPECT_NEAR(rr.value->heading_rad, -10 * kDeg, 1e-9);
  EXPECT_EQ(rr.value->speed, 900.0);

  const auto sts = ParseSts(Sent(Format(Sts{8.0, false, "ctd: 3 bad lines"})));
  ASSERT_TRUE(sts.value);
  EXPECT_FALSE(sts.value->ok);
  EXPECT_EQ(sts.value->text, "ctd: 3 bad lines");
  const auto log = ParseLog(Sent(Format(Log{"NVG", true})));
  ASSERT_TRUE(log.value);
  EXPECT_EQ(log.value->sentence, "NVG");
  EXPECT_EQ(Sent(FormatShutdown(9.0)).address(), "BFSHT");
}

TEST(Huxley, HeadingsWrapToACompass) {
  EXPECT_DOUBLE_EQ(HeadingDegrees(-0.5 * 3.14159265358979323846), 270.0);
  EXPECT_NEAR(HeadingDegrees(2 * 3.14159265358979323846 + 0.1), 0.1 / kDeg, 1e-9);
  EXPECT_DOUBLE_EQ(YawRadians(360.0), 0.0);
  EXPECT_NEAR(YawRadians(90.0), 0.5 * 3.14159265358979323846, 1e-15);
}

TEST(Huxley, LatitudesAndLongitudesAtTheirEdges) {
  EXPECT_EQ(FormatLatitude(-0.5).first, "0030.000000");
  EXPECT_EQ(FormatLatitude(-0.5).second, "S");
  EXPECT_EQ(FormatLongitude(179.9999999999).first, "18000.000000");  // the minutes' rounding carries
  EXPECT_EQ(ParseLatitude("9000.0000", "N"), 90.0);
  EXPECT_FALSE(ParseLatitude("9100.0000", "N"));
  EXPECT_FALSE(ParseLatitude("4060.0000", "N"));
  EXPECT_FALSE(ParseLatitude("4030.0000", "E"));
  EXPECT_FALSE(ParseLongitude("18030.0000", "E"));
  EXPECT_FALSE(ParseLongitude("07030.0x00", "W"));
}

TEST(Huxley, EachBadFieldIsNamed) {
  auto nvg = [](std::vector<std::string> f) { return ParseNvg(Sentence{"BF", "NVG", std::move(f)}).error; };
  const std::vector<std::string> good = {"153000.50", "4131.4812", "N", "07040.3391", "W", "1", "", "3.25",
                                         "270.0", "1.5", "-5.0", "153000.40"};
  EXPECT_EQ(nvg(good), "");
  auto with = [&](std::size_t pos, const std::string& v) {
    auto f = good;
    f[pos - 1] = v;
    return nvg(f);
  };
  EXPECT_EQ(with(9, "361"), "BFNVG field 9 (heading, deg) = '361': must be in [0, 360]");
  EXPECT_EQ(with(8, "deep"), "BFNVG field 8 (depth, m) = 'deep': must be a decimal number");
  EXPECT_EQ(with(3, "X"), "BFNVG fields 2, 3 (latitude) = '4131.4812', 'X': must be ddmm.mmmm within 90 degrees and N or S");
  EXPECT_EQ(with(1, "25"), "BFNVG field 1 (time) = '25': must be a time of day hhmmss or hhmmss.ss");
  EXPECT_EQ(nvg({"153000.50"}), "BFNVG: 1 fields: must have at least 12");
  EXPECT_EQ(ParseNvg(Sentence{"BF", "NVR", good}).error, "BFNVR: not a BFNVG sentence");
  EXPECT_EQ(ParseCtd(Sentence{"BF", "CTD", {"1", "2", "3", "4", "5"}}).error,
            "BFCTD field 1 (time) = '1': must be a time of day hhmmss or hhmmss.ss");
  EXPECT_EQ(ParseCtl(Sentence{"BF", "CTL", {"000001", "2"}}).error,
            "BFCTL field 2 (backseat control) = '2': must be in [0, 1]");
  EXPECT_EQ(ParseRmb(Sentence{"BP", "RMB", {"000001", "10", "3", "0", "1", "1", "7"}}).error,
            "BPRMB field 7 (heading or rudder) = '7': must be in [0, 1]");
  EXPECT_EQ(ParseLog(Sentence{"BP", "LOG", {"NVG", "YES"}}).error,
            "BPLOG field 2 (on or off) = 'YES': must be ON or OFF");
}

}  // namespace
}  // namespace auvmap::backseat::huxley
