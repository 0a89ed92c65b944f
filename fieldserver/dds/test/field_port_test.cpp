// The field server's status converter keeps every value the agent sent.
#include <gtest/gtest.h>

#include "auvmap/fieldserver/dds/field_port.hpp"

namespace auvmap::fieldserver::dds {
namespace {

TEST(FieldServerConvert, StatusBecomesTheAgentsRowWithoutAChecksum) {
  ::auvmap::AgentStatus st;
  st.agent_id(4);
  st.step(77);
  st.t_s(77.0);
  st.measurements_own(70);
  st.measurements_peer(210);
  st.rejected(3);
  st.solves(60);
  st.solve_ms_median(11.5);
  st.solve_ms_p99(30.25);
  st.solve_ms_max(41.0);
  st.state("planning, 3 peers live");
  const AgentRow a = FromIdl(st);
  EXPECT_EQ(a.agent, 4);
  EXPECT_EQ(a.step, 77u);
  EXPECT_EQ(a.t_s, 77.0);
  EXPECT_EQ(a.own, 70u);
  EXPECT_EQ(a.peer, 210u);
  EXPECT_EQ(a.rejected, 3u);
  EXPECT_EQ(a.solves, 60u);
  EXPECT_EQ(a.solve_ms_median, 11.5);
  EXPECT_EQ(a.solve_ms_p99, 30.25);
  EXPECT_EQ(a.solve_ms_max, 41.0);
  EXPECT_EQ(a.state, "planning, 3 peers live");
  EXPECT_FALSE(a.has_checksum);
}

}  // namespace
}  // namespace auvmap::fieldserver::dds
