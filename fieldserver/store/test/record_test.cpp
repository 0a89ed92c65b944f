// The mission record: round trips, idempotent writes, sharing the file
// with the measurement journal, reopening.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "auvmap/common/journal.hpp"
#include "auvmap/fieldserver/record.hpp"

namespace auvmap::fieldserver {
namespace {

std::string TempPath(const char* name) {
  const auto p = std::filesystem::temp_directory_path() / (std::string("auvmap-") + name + "-" +
                                                          std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove(p);
  std::filesystem::remove(p.string() + "-wal");
  std::filesystem::remove(p.string() + "-shm");
  return p.string();
}

TEST(MissionRecord, MetricsReplaceTheirStepAndSurviveReopening) {
  const std::string path = TempPath("record-metrics.sqlite");
  {
    MissionRecord r(path);
    MapMetrics m;
    m.step = 10;
    m.t_s = 10.0;
    m.information = 5.0;
    m.information_share = 0.5;
    r.PutMetrics(m);
    m.step = 0;
    m.t_s = 0.0;
    m.rmse = 0.25;
    r.PutMetrics(m);
    m.step = 10;
    m.t_s = 10.0;
    m.information = 7.0;  // re-evaluated with late measurements
    m.rmse.reset();
    m.consistency = 1.1;
    r.PutMetrics(m);
  }
  MissionRecord r(path);
  const auto rows = r.Metrics();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].step, 0u);
  EXPECT_DOUBLE_EQ(*rows[0].rmse, 0.25);
  EXPECT_FALSE(rows[0].consistency);
  EXPECT_EQ(rows[1].step, 10u);
  EXPECT_DOUBLE_EQ(rows[1].information, 7.0);
  EXPECT_FALSE(rows[1].rmse);
  EXPECT_DOUBLE_EQ(*rows[1].consistency, 1.1);
}

TEST(MissionRecord, PlansAreKeptOncePerAgentAndStepWithExactPositions) {
  const std::string path = TempPath("record-plans.sqlite");
  MissionRecord r(path);
  PlanRow p{3, 7, 8.0, 1.0, "nmpc", {Vector3(0.1, -2.5, 3.0), Vector3(1.0 / 3.0, 2.0, 3.5)}};
  r.PutPlans({p});
  PlanRow again = p;
  again.path.clear();
  r.PutPlans({again});  // a duplicate delivery changes nothing
  const auto plans = r.Plans();
  ASSERT_EQ(plans.size(), 1u);
  EXPECT_EQ(plans[0].planner, "nmpc");
  ASSERT_EQ(plans[0].path.size(), 2u);
  EXPECT_EQ(plans[0].path[1].x(), 1.0 / 3.0);  // bit for bit
  EXPECT_EQ(plans[0].path[0].y(), -2.5);
}

TEST(MissionRecord, AgentRowsKeepTheLatestAndTheChecksum) {
  const std::string path = TempPath("record-agents.sqlite");
  MissionRecord r(path);
  AgentRow a;
  a.agent = 2;
  a.own = 10;
  r.PutAgent(a);
  a.own = 12;
  a.has_checksum = true;
  a.checksum = 0xfedcba9876543210ULL;
  a.checksum_step = 40;
  r.PutAgent(a);
  const auto agents = r.Agents();
  ASSERT_EQ(agents.size(), 1u);
  EXPECT_EQ(agents.at(2).own, 12u);
  EXPECT_TRUE(agents.at(2).has_checksum);
  EXPECT_EQ(agents.at(2).checksum, 0xfedcba9876543210ULL);
  EXPECT_EQ(agents.at(2).checksum_step, 40u);
}

TEST(MissionRecord, SharesTheFileWithTheJournal) {
  const std::string path = TempPath("record-shared.sqlite");
  Journal j(path);
  MissionRecord r(path);
  PointMeasurement m;
  m.origin = 1;
  m.seq = 1;
  m.noise_variance = 0.01;
  EXPECT_TRUE(j.Append(m));
  MapMetrics row;
  row.step = 5;
  r.PutMetrics(row);
  EXPECT_EQ(j.Count(), 1u);
  EXPECT_EQ(r.Metrics().size(), 1u);
}

}  // namespace
}  // namespace auvmap::fieldserver
