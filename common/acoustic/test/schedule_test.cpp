#include "auvmap/acoustic/schedule.hpp"

#include <gtest/gtest.h>

namespace auvmap::acoustic {
namespace {

CommsConfig Modem(const std::string& mac) {
  CommsConfig c;
  c.enabled = true;
  c.range_m = 1500.0;
  c.modem.enabled = true;
  c.modem.mac = mac;
  c.modem.bit_rate_bps = 640.0;
  c.modem.frame_bytes = 64;
  c.modem.acquisition_s = 0.2;
  return c;
}

TEST(ModemSchedule, TdmaSlotsAreAFrameAndTheRangesTravelTimeInIdOrder) {
  const ModemSchedule s(Modem("tdma"), {3, 1, kFieldServerId, 2});
  EXPECT_DOUBLE_EQ(s.frame_s(), 0.2 + 8.0 * 64 / 640.0);  // 1.0 s
  EXPECT_DOUBLE_EQ(s.guard_s(), 1.0);                       // 1500 m at 1500 m/s
  EXPECT_DOUBLE_EQ(s.slot_s(), 2.0);
  EXPECT_DOUBLE_EQ(s.cycle_s(), 8.0);
  EXPECT_EQ(s.members().front(), 1);
  EXPECT_EQ(s.members().back(), kFieldServerId);
  EXPECT_DOUBLE_EQ(s.NextSlot(1, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(s.NextSlot(1, 0.1), 8.0);
  EXPECT_DOUBLE_EQ(s.NextSlot(2, 0.1), 2.0);
  EXPECT_DOUBLE_EQ(s.NextSlot(3, 4.0), 4.0);
  EXPECT_DOUBLE_EQ(s.NextSlot(kFieldServerId, 7.0), 14.0);
  EXPECT_FALSE(s.Member(9));
}

TEST(ModemSchedule, AlohaSendsAtOnce) {
  const ModemSchedule s(Modem("aloha"), {1, 2});
  EXPECT_FALSE(s.tdma());
  EXPECT_DOUBLE_EQ(s.NextSlot(2, 3.25), 3.25);
}

}  // namespace
}  // namespace auvmap::acoustic
