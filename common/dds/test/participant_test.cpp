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

template <typename W, typename R>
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
  WaitMatched<decltype(sample_w), decltype(sample_r)>(sample_w);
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
