// Two participants in one process on their own domain, localhost only:
// samples cross the middleware with the topic QoS (keep-all samples, a
// transient-local clock for late joiners); covariances pack and unpack.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "auvmap/common/demand.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmap/dds/participant.hpp"

namespace auvmap::dds {
namespace {

constexpr int kDomain = 57;

template <typename W>
void WaitMatched(W& w, int n = 1) {
  for (int i = 0; i < 200 && w.matched() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(w.matched(), n);
}

TEST(Participant, KeepAllSamplesArriveInOrderAndTheClockWaitsForLateJoiners) {
  Participant a(kDomain, "test-a", TransportProfile::kLocalhost);
  auto clock_w = a.MakeWriter<auvmap::Clock>();
  auvmap::Clock c;
  c.step(41);
  c.t_s(41.0);
  ASSERT_TRUE(clock_w.Write(c));
  c.step(42);
  ASSERT_TRUE(clock_w.Write(c));
  auto sample_w = a.MakeWriter<auvmap::SensorSample>();

  Participant b(kDomain, "test-b", TransportProfile::kLocalhost);
  auto clock_r = b.MakeReader<auvmap::Clock>();
  auto sample_r = b.MakeReader<auvmap::SensorSample>();
  WaitMatched(sample_w);
  for (unsigned long long i = 1; i <= 200; ++i) {
    auvmap::SensorSample s;
    s.vehicle_id(3);
    s.seq(i);
    ASSERT_TRUE(sample_w.Write(s));
  }
  std::vector<auvmap::SensorSample> got;
  for (int i = 0; i < 250 && got.size() < 200; ++i) {
    sample_r.Wait(0.02);
    sample_r.TakeAll(got);
  }
  ASSERT_EQ(got.size(), 200u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].seq(), i + 1);
  std::vector<auvmap::Clock> clocks;
  for (int i = 0; i < 100 && clocks.empty(); ++i) {
    clock_r.Wait(0.05);
    clock_r.TakeAll(clocks);
  }
  ASSERT_EQ(clocks.size(), 1u);  // keep last 1, delivered to the late joiner
  EXPECT_EQ(clocks[0].step(), 42u);
}

// What a withdrawn identity's participant writes is dropped from the
// withdrawal on, by the subject its identity token named (one-line form)
// against the list's (RFC 2253); the others' is not.
TEST(RemoteIdentities, AWithdrawnSubjectsWritersAreDroppedAndCounted) {
  using eprosima::fastrtps::rtps::GUID_t;
  RemoteIdentities ids;
  GUID_t a, b, unknown;
  a.guidPrefix.value[0] = 1;
  b.guidPrefix.value[0] = 2;
  unknown.guidPrefix.value[0] = 3;
  ids.Set(a.guidPrefix, "/CN=00aa");
  ids.Set(b.guidPrefix, "/CN=00bb");
  EXPECT_FALSE(ids.Drop(a, "auvmap/measurement"));
  EXPECT_EQ(ids.Withdraw({"CN=00aa", "CN=00cc"}), 1u);  // 00cc: not discovered (yet)
  EXPECT_TRUE(ids.Drop(a, "auvmap/measurement"));
  EXPECT_TRUE(ids.Drop(a, "auvmap/digest"));
  EXPECT_TRUE(ids.Drop(a, "auvmap/digest"));
  EXPECT_FALSE(ids.Drop(b, "auvmap/measurement"));
  EXPECT_FALSE(ids.Drop(unknown, "auvmap/measurement"));
  ids.Set(unknown.guidPrefix, "/CN=00cc");  // a withdrawn identity that joins later
  EXPECT_TRUE(ids.Drop(unknown, "auvmap/measurement"));
  const std::map<std::string, std::uint64_t> want{{"auvmap/digest", 2}, {"auvmap/measurement", 2}};
  EXPECT_EQ(ids.dropped(), want);
  static_assert(kKeptFromWithdrawn<auvmap::PlannedPath> && !kKeptFromWithdrawn<auvmap::Measurement>);
}

// A writer in vehicle 2's partition floods plans under vehicle 1's id.
// One reader of every partition keeps 4 plans per vehicle id, so the
// flood pushes vehicle 1's real plan out before it is taken; split
// readers keep it, and hand the forgeries on as written in vehicle 2's.
TEST(VehicleReaders, AFloodInOnePartitionCannotPushAnotherVehiclesPlanOut) {
  Participant real(kDomain + 1, "test-real", TransportProfile::kLocalhost);
  Participant forger(kDomain + 1, "test-forger", TransportProfile::kLocalhost);
  Participant peer(kDomain + 1, "test-peer", TransportProfile::kLocalhost);
  auto whole = peer.MakeVehicleReaders<auvmap::PlannedPath>({1, 2}, false);
  auto split = peer.MakeVehicleReaders<auvmap::PlannedPath>({1, 2}, true);
  EXPECT_EQ(whole.readers(), 1u);
  EXPECT_EQ(split.readers(), 2u);
  auto real_w = real.MakeWriter<auvmap::PlannedPath>(VehiclePartition(1));
  auto forged_w = forger.MakeWriter<auvmap::PlannedPath>(VehiclePartition(2));
  WaitMatched(real_w, 2);
  WaitMatched(forged_w, 2);
  auvmap::PlannedPath p;
  p.agent_id(1);
  p.step(7);
  ASSERT_TRUE(real_w.Write(p));
  ASSERT_TRUE(real_w.WaitForAcks(5.0));
  for (int i = 0; i < 20; ++i) {
    p.step(1000 + i);
    ASSERT_TRUE(forged_w.Write(p));
  }
  ASSERT_TRUE(forged_w.WaitForAcks(5.0));
  auto take = [](VehicleReaders<auvmap::PlannedPath>& r) {
    std::vector<Sourced<auvmap::PlannedPath>> got;
    r.TakeAllSourced(got);
    return got;
  };
  const auto from_whole = take(whole), from_split = take(split);
  auto real_plans = [](const std::vector<Sourced<auvmap::PlannedPath>>& got) {
    int n = 0;
    for (const auto& g : got) n += g.sample.step() == 7 && g.writer_vehicle == std::uint16_t{1};
    return n;
  };
  EXPECT_EQ(from_whole.size(), 4u);
  EXPECT_EQ(real_plans(from_whole), 0);  // pushed out
  EXPECT_EQ(from_split.size(), 5u);
  EXPECT_EQ(real_plans(from_split), 1);
  for (const auto& g : from_split) {
    if (g.sample.step() != 7) {
      EXPECT_EQ(g.writer_vehicle, std::uint16_t{2});
    }
  }
}

TEST(Convert, CovariancePacksItsUpperTriangle) {
  Matrix3 c;
  c << 4, 1, 0.5, 1, 3, 0.25, 0.5, 0.25, 2;
  const auto u = PackCovariance(c);
  EXPECT_EQ(u, (std::array<double, 6>{4, 1, 0.5, 3, 0.25, 2}));
  EXPECT_EQ(UnpackCovariance(u), c);
}

TEST(Transport, NamesAreChecked) {
  EXPECT_EQ(ParseTransport("localhost"), TransportProfile::kLocalhost);
  try {
    ParseTransport("udp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--transport = udp: must be default or localhost");
  }
}

}  // namespace
}  // namespace auvmap::dds
