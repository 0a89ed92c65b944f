// The agent's converters carry every value of the IDL messages unchanged
// into the core's types (non-finite numbers too: the core names them), and
// a status goes out as the core reported it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "auvmap/agent/dds/agent_port.hpp"

namespace auvmap::agent::dds {
namespace {

TEST(AgentConvert, NavigationKeepsEveryNumberAndUnpacksTheCovariance) {
  ::auvmap::NavEstimate n;
  n.vehicle_id(4);
  n.step(17);
  n.t_s(17.0);
  n.p_W({1.5, -2.0, 3.25});
  n.p_cov({2.0, 0.5, 0.1, 1.0, 0.2, 0.01});
  n.euler_rad({0.1, -0.2, std::numeric_limits<double>::quiet_NaN()});
  n.nu_B({1.2, 0.01, -0.02, 0.001, 0.002, 0.03});
  const NavMessage m = FromIdl(n);
  EXPECT_EQ(m.vehicle_id, 4);
  EXPECT_EQ(m.step, 17u);
  EXPECT_EQ(m.p_W, Vector3(1.5, -2.0, 3.25));
  EXPECT_EQ(m.p_cov(0, 1), 0.5);
  EXPECT_EQ(m.p_cov(1, 0), 0.5);
  EXPECT_EQ(m.p_cov(0, 2), 0.1);
  EXPECT_EQ(m.p_cov(1, 2), 0.2);
  EXPECT_EQ(m.p_cov(2, 2), 0.01);
  EXPECT_TRUE(std::isnan(m.euler_rad[2]));
  EXPECT_EQ(m.nu_B[5], 0.03);
}

TEST(AgentConvert, SampleKeepsSeqValueAndPosition) {
  ::auvmap::SensorSample s;
  s.vehicle_id(2);
  s.seq(9);
  s.t_s(8.5);
  s.p_W({4, 5, 6});
  s.p_cov({0.25, 0, 0, 0.25, 0, 0.04});
  s.value(12.5);
  s.noise_variance(0.01);
  const OwnSample o = FromIdl(s);
  EXPECT_EQ(o.vehicle_id, 2);
  EXPECT_EQ(o.seq, 9u);
  EXPECT_EQ(o.t_s, 8.5);
  EXPECT_EQ(o.p_W, Vector3(4, 5, 6));
  EXPECT_EQ(o.p_cov(2, 2), 0.04);
  EXPECT_EQ(o.value, 12.5);
  EXPECT_EQ(o.noise_variance, 0.01);
}

TEST(AgentConvert, StatusCarriesCountsPercentilesAndAtMost64Characters) {
  StatusReport r;
  r.agent_id = 3;
  r.step = 120;
  r.t_s = 120.0;
  r.measurements_own = 100;
  r.measurements_peer = 300;
  r.rejected = 2;
  r.solves = 5;
  r.solve_ms_median = 12.0;
  r.solve_ms_p99 = 40.0;
  r.solve_ms_max = 45.0;
  r.state = std::string(80, 'x');
  const ::auvmap::AgentStatus st = ToIdl(r);
  EXPECT_EQ(st.agent_id(), 3);
  EXPECT_EQ(st.step(), 120u);
  EXPECT_EQ(st.measurements_own(), 100u);
  EXPECT_EQ(st.measurements_peer(), 300u);
  EXPECT_EQ(st.rejected(), 2u);
  EXPECT_EQ(st.solves(), 5u);
  EXPECT_EQ(st.solve_ms_median(), 12.0);
  EXPECT_EQ(st.solve_ms_p99(), 40.0);
  EXPECT_EQ(st.solve_ms_max(), 45.0);
  EXPECT_EQ(st.state().to_string().size(), 64u);
}

}  // namespace
}  // namespace auvmap::agent::dds
