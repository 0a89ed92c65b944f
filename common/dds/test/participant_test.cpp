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
