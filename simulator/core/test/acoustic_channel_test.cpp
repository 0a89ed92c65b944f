#include "auvmap/simulator/acoustic_channel.hpp"

#include <gtest/gtest.h>

#include <set>
#include <tuple>

namespace auvmap::simulator {
namespace {

CommsConfig Comms(const std::string& mac, double loss_at_range = 0.0) {
  CommsConfig c;
  c.enabled = true;
  c.range_m = 3000.0;
  c.loss_at_range = loss_at_range;
  c.modem.enabled = true;
  c.modem.mac = mac;
  c.modem.bit_rate_bps = 640.0;  // 64-byte frames of 0.8 s, plus 0.2 s acquisition
  c.modem.frame_bytes = 64;
  c.modem.acquisition_s = 0.2;
  c.modem.guard_s = 2.0;
  return c;
}

std::vector<std::uint8_t> Frame(std::uint8_t tag) { return std::vector<std::uint8_t>(64, tag); }

// Steps of 0.5 s to t_end, collecting every reception.
std::vector<Reception> RunTo(AcousticChannel& ch, const std::map<std::uint16_t, Vector3>& where, double t_end) {
  std::vector<Reception> all;
  for (double t = 0.0; t <= t_end + 1e-9; t += 0.5)
    for (Reception& r : ch.Advance(t, where)) all.push_back(std::move(r));
  return all;
}

TEST(AcousticChannel, TdmaDeliversEachFrameAfterItsSlotTheFrameTimeAndTheTravelTime) {
  AcousticChannel ch(Comms("tdma"), {1, 2}, 1);
  EXPECT_DOUBLE_EQ(ch.schedule().slot_s(), 3.0);
  const std::map<std::uint16_t, Vector3> where = {{1, Vector3(0, 0, 10)}, {2, Vector3(1500, 0, 10)}};
  ASSERT_TRUE(ch.Offer(1, Frame(1), 0.0));
  ASSERT_TRUE(ch.Offer(2, Frame(2), 0.0));
  const auto got = RunTo(ch, where, 10.0);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].from, 1);
  EXPECT_EQ(got[0].to, 2);
  EXPECT_DOUBLE_EQ(got[0].sent_s, 0.0);
  EXPECT_DOUBLE_EQ(got[0].t_s, 1.0 + 1.0);  // 1 s on the channel, 1500 m at 1500 m/s
  EXPECT_EQ(got[0].bytes, Frame(1));
  EXPECT_EQ(got[1].from, 2);
  EXPECT_DOUBLE_EQ(got[1].sent_s, 3.0);  // vehicle 2's slot
  EXPECT_DOUBLE_EQ(got[1].t_s, 5.0);
  EXPECT_EQ(ch.counters().delivered, 2u);
  EXPECT_EQ(ch.counters().lost_collision + ch.counters().lost_half_duplex, 0u);
}

TEST(AcousticChannel, AlohaFramesThatOverlapCollideAndAModemSendingCannotHear) {
  AcousticChannel ch(Comms("aloha"), {1, 2, 3}, 1);
  const std::map<std::uint16_t, Vector3> where = {
      {1, Vector3(0, 0, 10)}, {2, Vector3(0, 300, 10)}, {3, Vector3(0, 150, 10)}};
  ch.Offer(1, Frame(1), 0.0);
  ch.Offer(2, Frame(2), 0.0);
  EXPECT_TRUE(RunTo(ch, where, 5.0).empty());
  EXPECT_EQ(ch.counters().lost_collision, 2u);    // both at vehicle 3
  EXPECT_EQ(ch.counters().lost_half_duplex, 2u);  // 1 and 2 were sending
  // Apart in time, both are heard everywhere.
  ch.Offer(1, Frame(1), 10.0);
  ch.Offer(2, Frame(2), 20.0);
  std::vector<Reception> got;
  for (double t = 10.0; t <= 25.0; t += 0.5)
    for (Reception& r : ch.Advance(t, where)) got.push_back(std::move(r));
  EXPECT_EQ(got.size(), 4u);
}

TEST(AcousticChannel, EachFrameReachesEachModemAtMostOnce) {
  // Long travel times beside short ones, so receptions judged already are
  // kept for the collisions of others still under way.
  for (const std::string mac : {"tdma", "aloha"}) {
    CommsConfig c = Comms(mac);
    c.modem.guard_s = 0.1;
    AcousticChannel ch(c, {1, 2, 3, 4}, 3);
    const std::map<std::uint16_t, Vector3> where = {
        {1, Vector3(0, 0, 10)}, {2, Vector3(10, 0, 10)}, {3, Vector3(2000, 0, 10)}, {4, Vector3(0, 2900, 10)}};
    std::set<std::tuple<std::uint16_t, std::uint16_t, double>> seen;
    std::size_t got = 0;
    for (int i = 0; i < 400; ++i) {
      const double t = 0.25 * i;
      if (i % 8 == 0) ch.Offer(static_cast<std::uint16_t>(1 + (i / 8) % 4), Frame(static_cast<std::uint8_t>(i)), t);
      for (const Reception& r : ch.Advance(t, where)) {
        EXPECT_TRUE(seen.insert({r.from, r.to, r.sent_s}).second) << mac << ": " << r.from << " -> " << r.to << " at "
                                                                   << r.sent_s << " twice";
        ++got;
      }
    }
    EXPECT_GT(got, 20u) << mac;
    EXPECT_EQ(got, ch.counters().delivered) << mac;
  }
}

TEST(AcousticChannel, PacketLossGrowsWithRangeAndNothingIsHeardBeyondIt) {
  CommsConfig c = Comms("tdma", 0.6);
  c.modem.guard_s = 0.0;
  for (double d : {1500.0, 2700.0, 3100.0}) {
    AcousticChannel ch(c, {1, 2}, 7);
    const std::map<std::uint16_t, Vector3> where = {{1, Vector3::Zero()}, {2, Vector3(d, 0, 0)}};
    const int frames = 2000;
    for (int i = 0; i < frames; ++i) {
      ch.Offer(1, Frame(1), static_cast<double>(i) * 2.0);
      ch.Advance(static_cast<double>(i) * 2.0, where);
    }
    ch.Advance(frames * 2.0 + 10.0, where);
    const double heard = static_cast<double>(ch.counters().delivered) / frames;
    const double x = d / c.range_m;
    const double expect = d < c.range_m ? 1.0 - 0.6 * x * x : 0.0;
    EXPECT_NEAR(heard, expect, 0.035) << d;  // about 3 standard errors of 2000 draws
  }
}

TEST(AcousticChannel, AFullQueueAndAStrangerAreRefused) {
  AcousticChannel ch(Comms("tdma"), {1, 2}, 1);
  EXPECT_TRUE(ch.Offer(1, Frame(1), 0.0));
  EXPECT_TRUE(ch.Offer(1, Frame(2), 0.0));
  EXPECT_FALSE(ch.Offer(1, Frame(3), 0.0));
  EXPECT_FALSE(ch.Offer(9, Frame(3), 0.0));
  EXPECT_EQ(ch.counters().queue_full, 2u);
}

}  // namespace
}  // namespace auvmap::simulator
