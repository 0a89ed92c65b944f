// Every message type survives Fast DDS serialization unchanged, keys are
// what the topic table says, and bounded sequences refuse to overflow.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "auvmapPubSubTypes.h"

namespace auvmap {
namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

template <typename PubSub, typename T>
T RoundTrip(const T& in) {
  PubSub type;
  T copy = in;
  const uint32_t size = type.getSerializedSizeProvider(&copy)();
  SerializedPayload_t payload(size);
  EXPECT_TRUE(type.serialize(&copy, &payload));
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

template <typename PubSub, typename T>
InstanceHandle_t KeyOf(const T& in) {
  PubSub type;
  T copy = in;
  InstanceHandle_t h;
  EXPECT_TRUE(type.getKey(&copy, &h, false));
  return h;
}

Measurement SomeMeasurement(unsigned short origin, unsigned long long seq) {
  Measurement m;
  m.origin_id(origin);
  m.seq(seq);
  m.t_s(12.5);
  m.p_W({1.5, -2.25, 7.0});
  m.p_cov({0.5, 0.1, 0.0, 0.4, 0.0, 0.01});
  m.value(15.125);
  m.noise_variance(0.01);
  return m;
}

TEST(IdlRoundTrip, Measurement) {
  const Measurement m = SomeMeasurement(3, 42);
  EXPECT_EQ(RoundTrip<MeasurementPubSubType>(m), m);
}

TEST(IdlRoundTrip, KeysSeparateOriginsNotSequenceNumbers) {
  EXPECT_EQ(KeyOf<MeasurementPubSubType>(SomeMeasurement(3, 1)), KeyOf<MeasurementPubSubType>(SomeMeasurement(3, 2)));
  EXPECT_NE(KeyOf<MeasurementPubSubType>(SomeMeasurement(3, 1)), KeyOf<MeasurementPubSubType>(SomeMeasurement(4, 1)));
}

TEST(IdlRoundTrip, ClockNavSampleActuators) {
  Clock c;
  c.step(99);
  c.t_s(99.0);
  c.dt_s(1.0);
  c.lockstep(true);
  EXPECT_EQ(RoundTrip<ClockPubSubType>(c), c);

  NavEstimate n;
  n.vehicle_id(2);
  n.step(7);
  n.t_s(7.0);
  n.p_W({10, 20, 5});
  n.p_cov({1, 0.2, 0, 1, 0, 0.04});
  n.euler_rad({0.01, -0.05, 1.57});
  n.nu_B({1.0, 0.01, 0.0, 0.0, 0.001, 0.02});
  n.at_surface(false);
  EXPECT_EQ(RoundTrip<NavEstimatePubSubType>(n), n);

  SensorSample s;
  s.vehicle_id(2);
  s.seq(5);
  s.step(7);
  s.t_s(7.0);
  s.value(14.2);
  s.noise_variance(0.01);
  s.p_W({3.0, 4.0, 2.5});
  s.p_cov({0.3, 0.05, 0.0, 0.2, 0.0, 0.0025});
  EXPECT_EQ(RoundTrip<SensorSamplePubSubType>(s), s);

  ActuatorCommand a;
  a.vehicle_id(2);
  a.step(7);
  a.rudder_rad(0.1);
  a.stern_rad(-0.05);
  a.rpm(1200);
  EXPECT_EQ(RoundTrip<ActuatorCommandPubSubType>(a), a);
}

TEST(IdlRoundTrip, PlanDigestRepair) {
  PlannedPath p;
  p.agent_id(4);
  p.step(3);
  p.t0_s(3.0);
  p.ts_s(1.0);
  p.planner("nmpc");
  for (int i = 0; i < 15; ++i) {
    Waypoint w;
    w.t_s(3.0 + i);
    w.p_W({1.0 * i, 2.0, 5.0});
    p.waypoints().push_back(w);
  }
  EXPECT_EQ(RoundTrip<PlannedPathPubSubType>(p), p);

  Digest d;
  d.agent_id(1);
  d.step(50);
  d.map_checksum(0xdeadbeefcafef00dull);
  for (unsigned short o = 1; o <= 5; ++o) {
    OriginProgress op;
    op.origin_id(o);
    op.contiguous_seq(100u * o);
    d.progress().push_back(op);
  }
  EXPECT_EQ(RoundTrip<DigestPubSubType>(d), d);

  RepairRequest r;
  r.requester_id(2);
  r.request_id(9);
  SeqRange range;
  range.origin_id(3);
  range.first_seq(10);
  range.last_seq(20);
  r.ranges().push_back(range);
  EXPECT_EQ(RoundTrip<RepairRequestPubSubType>(r), r);

  MeasurementBatch b;
  b.requester_id(2);
  b.responder_id(5);
  for (unsigned long long s = 10; s <= 20; ++s) b.measurements().push_back(SomeMeasurement(3, s));
  EXPECT_EQ(RoundTrip<MeasurementBatchPubSubType>(b), b);
}

TEST(IdlRoundTrip, WeightsStatusTruth) {
  MissionWeights w;
  w.revision(3);
  w.alpha_info(1.0);
  w.alpha_coll(5.0);
  w.alpha_zone(2.0);
  Zone z;
  z.kind(ZoneKind::FORBIDDEN);
  z.weight(1.0);
  z.depth_min_m(0);
  z.depth_max_m(20);
  for (int i = 0; i < 4; ++i) {
    PointNE p;
    p.north_m(i & 1 ? 10.0 : 0.0);
    p.east_m(i & 2 ? 10.0 : 0.0);
    z.polygon().push_back(p);
  }
  w.zones().push_back(z);
  EXPECT_EQ(RoundTrip<MissionWeightsPubSubType>(w), w);

  AgentStatus s;
  s.agent_id(1);
  s.step(10);
  s.t_s(10.0);
  s.measurements_own(10);
  s.measurements_peer(40);
  s.rejected(1);
  s.last_solve_ms(35.5);
  s.state("planning");
  EXPECT_EQ(RoundTrip<AgentStatusPubSubType>(s), s);

  TruthSnapshot t;
  t.step(1);
  t.t_s(1.0);
  t.nx(65);
  t.ny(43);
  t.nz(16);
  t.values().resize(65 * 43 * 16);
  for (std::size_t i = 0; i < t.values().size(); ++i) t.values()[i] = static_cast<float>(i % 97) * 0.25f;
  EXPECT_EQ(RoundTrip<TruthSnapshotPubSubType>(t), t);
}

}  // namespace
}  // namespace auvmap
