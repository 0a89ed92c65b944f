#include "auvmap/common/comms.hpp"

#include <gtest/gtest.h>

namespace auvmap {
namespace {

CommsConfig Config() {
  CommsConfig c;
  c.enabled = true;
  c.range_m = 100.0;
  c.loss_at_range = 0.4;
  return c;
}

TEST(Comms, LossGrowsWithTheSquareOfDistanceAndEndsAtRange) {
  const CommsConfig c = Config();
  EXPECT_DOUBLE_EQ(LinkLoss(0.0, c), 0.0);
  EXPECT_DOUBLE_EQ(LinkLoss(50.0, c), 0.1);
  EXPECT_DOUBLE_EQ(LinkLoss(99.999999, c), 0.4 * 0.99999998000000010);
  EXPECT_DOUBLE_EQ(LinkLoss(100.0, c), 1.0);
  EXPECT_DOUBLE_EQ(LinkLoss(1e6, c), 1.0);
}

TEST(Comms, TableHoldsEveryOrderedPairSymmetricallyAndTheShoreWhenPlaced) {
  CommsConfig c = Config();
  const std::vector<std::pair<std::uint16_t, Vector3>> v = {
      {1, Vector3(0, 0, 5)}, {2, Vector3(50, 0, 5)}, {3, Vector3(0, 200, 5)}};
  LinkTable t = LinkTable::Compute(v, c, 7, 7.0);
  EXPECT_EQ(t.loss.size(), 6u);
  EXPECT_DOUBLE_EQ(t.Loss(1, 2), 0.1);
  EXPECT_DOUBLE_EQ(t.Loss(2, 1), 0.1);
  EXPECT_DOUBLE_EQ(t.Loss(1, 3), 1.0);
  EXPECT_DOUBLE_EQ(t.Loss(1, kFieldServerId), 0.0);  // no shore position: lossless
  c.has_shore = true;
  c.shore_m = Vector3(0, 0, 0);
  t = LinkTable::Compute(v, c, 7, 7.0);
  EXPECT_EQ(t.loss.size(), 12u);
  EXPECT_NEAR(t.Loss(kFieldServerId, 2), 0.4 * (2525.0 / 10000.0), 1e-12);
  EXPECT_DOUBLE_EQ(t.Loss(3, kFieldServerId), 1.0);
}

TEST(Comms, WithModemsTheTableIsTheIpPathUpAtTheSurfaceAndInFullLinkWindows) {
  CommsConfig c = Config();
  c.modem.enabled = true;
  c.full_link_windows.push_back(FullLinkWindow{100.0, 130.0});
  c.has_shore = true;
  const std::vector<std::pair<std::uint16_t, Vector3>> v = {
      {1, Vector3(0, 0, 5)}, {2, Vector3(50, 0, 0.2)}, {3, Vector3(0, 20, 0.1)}};
  LinkTable t = LinkTable::Compute(v, c, 7, 7.0);
  EXPECT_DOUBLE_EQ(t.Loss(1, 2), 1.0);  // submerged: acoustic only
  EXPECT_DOUBLE_EQ(t.Loss(2, 3), 0.0);  // both at the surface: radio
  EXPECT_DOUBLE_EQ(t.Loss(3, kFieldServerId), 0.0);
  EXPECT_DOUBLE_EQ(t.Loss(kFieldServerId, 1), 1.0);
  t = LinkTable::Compute(v, c, 110, 110.0);
  for (const auto& [pair, share] : t.loss) EXPECT_DOUBLE_EQ(share, 0.0);
  EXPECT_DOUBLE_EQ(LinkTable::Compute(v, c, 130, 130.0).Loss(1, 2), 1.0);  // the window ends
}

TEST(Comms, VehiclesOnIpLinksHearEachOtherAndTheShoreAlways) {
  CommsConfig c = Config();
  c.modem.enabled = true;
  c.has_shore = true;
  c.ip_vehicles = {2, 3};
  const std::vector<std::pair<std::uint16_t, Vector3>> v = {
      {1, Vector3(0, 0, 5)}, {2, Vector3(50, 0, 8)}, {3, Vector3(0, 20, 0.1)}};
  const LinkTable t = LinkTable::Compute(v, c, 7, 7.0);
  EXPECT_DOUBLE_EQ(t.Loss(2, 3), 0.0);  // both on IP, one of them submerged
  EXPECT_DOUBLE_EQ(t.Loss(kFieldServerId, 2), 0.0);
  EXPECT_DOUBLE_EQ(t.Loss(1, 2), 1.0);  // vehicle 1 is acoustic
  EXPECT_DOUBLE_EQ(t.Loss(1, kFieldServerId), 1.0);
  EXPECT_TRUE(c.IpUp(7.0, 1, 0.1, 3, 0.2));  // acoustic, at the surface with another
  EXPECT_FALSE(c.IpUp(7.0, 1, 5.0, 3, 0.2));
}

TEST(Comms, GateLosesTheLinksShareAtRandom) {
  const CommsConfig c = Config();
  ReceiveGate gate(2, 42);
  gate.SetLinks(LinkTable::Compute({{1, Vector3(0, 0, 0)}, {2, Vector3(50, 0, 0)}}, c, 0, 0.0));
  int admitted = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) admitted += gate.Admit(1, 100, i * 0.001) ? 1 : 0;
  // Binomial(20000, 0.9): sd 42; six sd either side.
  EXPECT_NEAR(admitted, 0.9 * n, 260);
  EXPECT_EQ(gate.lost_to_range() + gate.admitted(), static_cast<std::uint64_t>(n));
  EXPECT_TRUE(gate.Admit(2, 100, 0.0));  // its own messages
  ReceiveGate far(3, 1);
  far.SetLinks(LinkTable::Compute({{1, Vector3(0, 0, 0)}, {3, Vector3(0, 150, 0)}}, c, 0, 0.0));
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(far.Admit(1, 10, 0.0));
  EXPECT_TRUE(far.Admit(9, 10, 0.0));  // a pair the table does not hold
}

TEST(Comms, GateHoldsEachSenderToItsBudgetPerSimulatedSecond) {
  CommsConfig c = Config();
  c.loss_at_range = 0.0;
  c.bandwidth_bytes_s = 1000.0;
  ReceiveGate gate(2, 1);
  gate.SetLinks(LinkTable::Compute({{1, Vector3(0, 0, 0)}, {2, Vector3(10, 0, 0)}}, c, 0, 0.0));
  // 100 simulated seconds of a sender offering 3000 bytes a second in
  // 100-byte messages: the receiver hears one second's burst plus 1000/s.
  std::uint64_t bytes = 0;
  for (int i = 0; i < 3000; ++i)
    if (gate.Admit(1, 100, i / 30.0)) bytes += 100;
  EXPECT_NEAR(static_cast<double>(bytes), 1000.0 + 1000.0 * (2999.0 / 30.0), 200.0);
  EXPECT_GT(gate.lost_to_bandwidth(), 1900u);
  EXPECT_EQ(gate.lost_to_range(), 0u);
}

}  // namespace
}  // namespace auvmap
