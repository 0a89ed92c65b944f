// The simulator's messages carry the core values unchanged, and a received
// command is unpacked as sent (the CommandBoard judges it).
#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/simulator/dds/convert.hpp"

namespace auvmap::simulator::dds {
namespace {

TEST(SimulatorConvert, NavigationEstimateCarriesMeanCovarianceAndAttitude) {
  NavFix f;
  f.p_W = Vector3(1.5, -2.0, 3.25);
  f.p_cov << 2.0, 0.5, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.01;
  f.at_surface = true;
  VehicleState s;
  s.eta << 1, 2, 3, 0.1, -0.2, 1.3;
  s.nu << 1.2, 0.01, -0.02, 0.001, 0.002, 0.03;
  const auto n = MakeNav(7, 42, 42.0, f, s);
  EXPECT_EQ(n.vehicle_id(), 7);
  EXPECT_EQ(n.step(), 42u);
  EXPECT_EQ(n.p_W(), (std::array<double, 3>{1.5, -2.0, 3.25}));
  EXPECT_EQ(n.p_cov(), (std::array<double, 6>{2.0, 0.5, 0.0, 1.0, 0.0, 0.01}));
  EXPECT_EQ(n.euler_rad(), (std::array<double, 3>{0.1, -0.2, 1.3}));
  EXPECT_DOUBLE_EQ(n.nu_B()[5], 0.03);
  EXPECT_TRUE(n.at_surface());
}

TEST(SimulatorConvert, SampleCarriesItsPositionEstimate) {
  SampleRecord r;
  r.vehicle_id = 3;
  r.seq = 11;
  r.t_s = 10.02;
  r.value = 12.5;
  r.noise_variance = 0.01;
  r.nav.p_W = Vector3(4, 5, 6);
  r.nav.p_cov = Matrix3::Identity() * 0.25;
  const auto m = ToIdl(r, 11);
  EXPECT_EQ(m.vehicle_id(), 3);
  EXPECT_EQ(m.seq(), 11u);
  EXPECT_EQ(m.step(), 11u);
  EXPECT_DOUBLE_EQ(m.t_s(), 10.02);
  EXPECT_DOUBLE_EQ(m.value(), 12.5);
  EXPECT_EQ(m.p_W(), (std::array<double, 3>{4, 5, 6}));
  EXPECT_EQ(m.p_cov(), (std::array<double, 6>{0.25, 0, 0, 0.25, 0, 0.25}));
}

TEST(SimulatorConvert, CommandIsUnpackedAsSentEvenWhenBad) {
  ::auvmap::ActuatorCommand c;
  c.vehicle_id(65535);
  c.step(9);
  c.rudder_rad(std::nan(""));
  c.stern_rad(-0.1);
  c.rpm(1e9);
  const ReceivedCommand r = FromIdl(c);
  EXPECT_EQ(r.vehicle_id, 65535);
  EXPECT_EQ(r.step, 9u);
  EXPECT_TRUE(std::isnan(r.rudder_rad));
  EXPECT_DOUBLE_EQ(r.rpm, 1e9);
}

TEST(SimulatorConvert, SetpointsAreUnpackedAsSent) {
  ::auvmap::SetpointCommand c;
  c.vehicle_id(4);
  c.step(12);
  c.heading_rad(1.25);
  c.depth_m(std::nan(""));
  c.speed_m_s(1.5);
  const ReceivedCommand r = FromIdl(c);
  EXPECT_EQ(r.vehicle_id, 4);
  EXPECT_EQ(r.step, 12u);
  ASSERT_TRUE(r.setpoints.has_value());
  EXPECT_DOUBLE_EQ(r.setpoints->heading_rad, 1.25);
  EXPECT_TRUE(std::isnan(r.setpoints->depth_m));
  EXPECT_DOUBLE_EQ(r.setpoints->speed_m_s, 1.5);
}

TEST(SimulatorConvert, TruthSnapshotIsTheMapGridInCellOrder) {
  const Grid3 g({3, 2, 2}, Vector3(1, 1, 1), Vector3::Zero());
  std::vector<double> v(g.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 10.0 + 0.5 * static_cast<double>(i);
  const auto t = MakeTruth(4, 40.0, g, v);
  EXPECT_EQ(t.nx(), 3u);
  EXPECT_EQ(t.ny(), 2u);
  EXPECT_EQ(t.nz(), 2u);
  ASSERT_EQ(t.values().size(), 12u);
  EXPECT_FLOAT_EQ(t.values()[g.Linear({2, 1, 1})], 10.0f + 0.5f * 11.0f);
}

}  // namespace
}  // namespace auvmap::simulator::dds
