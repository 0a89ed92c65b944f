// Agent messages: round trips of the core values, and the checks FromIdl
// makes that the IDL cannot (bounds Fast CDR does not enforce, ranges).
#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/dds/convert.hpp"

namespace auvmap::dds {
namespace {

TEST(AgentConvert, MeasurementRoundTripsBitForBit) {
  PointMeasurement m;
  m.origin = 4;
  m.seq = 77;
  m.t_s = 76.5;
  m.p_W = Vector3(1.0 / 3.0, 2.0, 3.0);
  m.p_cov << 0.3, 0.1, 0.0, 0.1, 0.2, 0.05, 0.0, 0.05, 0.01;
  m.value = 10.123456789;
  m.noise_variance = 0.01;
  EXPECT_TRUE(SameMeasurement(FromIdl(ToIdl(m)), m));
}

TEST(AgentConvert, DigestAndRequestCarryProgressAndRanges) {
  const std::vector<OriginSeq> progress = {{1, 10, 10}, {2, 0, 4}, {5, 99, 120}};
  const auto d = FromIdl(MakeDigest(3, 12, 0xabcdef, progress));
  ASSERT_TRUE(d.value);
  EXPECT_EQ(*d.value, progress);
  auto bad = MakeDigest(3, 12, 0, {{1, 10, 10}});
  bad.progress()[0].highest_seq(9);
  const auto rejected = FromIdl(bad);
  ASSERT_FALSE(rejected.value);
  EXPECT_EQ(rejected.error, "digest[agent 3].progress[origin 1].highest_seq = 9: must be >= contiguous_seq (10)");
  RepairAsk ask;
  ask.target = 2;
  ask.request_id = 9;
  ask.ranges = {{1, 4, 8}, {5, 1, 1}};
  const auto q = MakeRequest(3, ask);
  EXPECT_EQ(q.target_id(), 2);
  const auto back = FromIdl(q);
  ASSERT_TRUE(back.value);
  EXPECT_EQ(*back.value, ask.ranges);
}

TEST(AgentConvert, OversizeAndInvertedInputsAreRejectedWithMessages) {
  ::auvmap::RepairRequest q;
  q.requester_id(7);
  q.request_id(3);
  ::auvmap::SeqRange bad;
  bad.origin_id(1);
  bad.first_seq(9);
  bad.last_seq(4);
  q.ranges().push_back(bad);
  EXPECT_EQ(FromIdl(q).error, "repair_request[requester 7, id 3].ranges[0] = [9, 4]: must satisfy 1 <= first <= last");
  q.ranges().assign(65, bad);
  EXPECT_EQ(FromIdl(q).error, "repair_request[requester 7, id 3].ranges: 65 entries: must be at most 64");

  ::auvmap::MeasurementBatch b;
  b.responder_id(2);
  b.measurements().resize(300);
  EXPECT_EQ(FromIdl(b).error, "repair[responder 2].measurements: 300 entries: must be at most 256");

  ::auvmap::PlannedPath p = MakePlan(5, 1, 0.0, 1.0, "lawnmower", {Vector3(1, 2, 3)});
  p.waypoints()[0].p_W({NAN, 0, 0});
  EXPECT_EQ(FromIdl(p).error, "plan[agent 5].waypoints[0].p_W[0] = nan: must be finite and within 100 km");
  ::auvmap::Digest d = MakeDigest(1, 0, 0, {{0, 3}});
  EXPECT_EQ(FromIdl(d).error, "digest[agent 1].progress.origin_id = 0: must be >= 1");
}

TEST(AgentConvert, WeightsRoundTripWithTheirZones) {
  mission::MissionWeights w;
  w.revision = 3;
  w.alpha_info = 2.0;
  w.alpha_zone = 0.5;
  mission::Zone z;
  z.kind = mission::Zone::Kind::kForbidden;
  z.weight = 2.0;
  z.depth_min_m = 1.0;
  z.depth_max_m = 9.0;
  z.polygon = {{0, 0}, {10, 0}, {10, 5}};
  w.zones.push_back(z);
  const auto back = FromIdl(ToIdl(w));
  ASSERT_TRUE(back.value);
  EXPECT_EQ(back.value->revision, 3u);
  EXPECT_DOUBLE_EQ(back.value->alpha_info, 2.0);
  ASSERT_EQ(back.value->zones.size(), 1u);
  EXPECT_EQ(back.value->zones[0].kind, mission::Zone::Kind::kForbidden);
  EXPECT_EQ(back.value->zones[0].polygon, z.polygon);
  ::auvmap::MissionWeights big = ToIdl(w);
  big.zones().resize(17);
  EXPECT_EQ(FromIdl(big).error, "weights[revision 3].zones: 17 entries: must be at most 16");
}

TEST(AgentConvert, PlanKeepsItsWaypointsAndTimes) {
  const std::vector<Vector3> path = {Vector3(1, 2, 3), Vector3(2, 3, 3), Vector3(3, 4, 3)};
  const auto p = MakePlan(2, 40, 41.0, 1.0, "lawnmower", path);
  EXPECT_EQ(p.planner(), "lawnmower");
  EXPECT_DOUBLE_EQ(p.waypoints()[2].t_s(), 43.0);
  const auto back = FromIdl(p);
  ASSERT_TRUE(back.value);
  EXPECT_EQ(back.value->path, path);
  EXPECT_EQ(back.value->agent, 2);
}

}  // namespace
}  // namespace auvmap::dds
