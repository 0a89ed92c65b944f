#include "auvmap/acoustic/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "auvmap/common/knowledge.hpp"

namespace auvmap::acoustic {
namespace {

// A vehicle's measurements along a wandering path at 1 Hz, with a position
// covariance that grows and is reset, as dead reckoning with fixes gives.
std::vector<PointMeasurement> Track(std::size_t n, std::uint16_t origin = 2, std::uint64_t first_seq = 41,
                                    unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<PointMeasurement> out;
  Vector3 p(12.3, 4.56, 2.5);
  double heading = 0.7, value = 10.2;
  for (std::size_t i = 0; i < n; ++i) {
    PointMeasurement m;
    m.origin = origin;
    m.seq = first_seq + i;
    m.t_s = 100.0 + static_cast<double>(i);
    heading += 0.1 * g(rng);
    p += Vector3(1.4 * std::cos(heading), 1.4 * std::sin(heading), 0.05 * g(rng));
    m.p_W = p;
    // Growing for 7 s, then reset by a fix; the axes' correlation turns
    // with the heading.
    const double s = 0.2 + 0.02 * static_cast<double>(i % 7);
    Matrix3 a;
    a << s, 0.0, 0.0, 0.3 * s * std::cos(heading), s * 1.1, 0.0, 0.1 * s * std::sin(heading), 0.05 * s, 0.05;
    m.p_cov = a * a.transpose();
    value += 0.05 * g(rng);
    m.value = value;
    m.noise_variance = 0.01;
    out.push_back(m);
  }
  return out;
}

void ExpectWithinBounds(const PointMeasurement& in, const PointMeasurement& out, const Batch& b) {
  const QuantisationBounds q = BoundsOf(b.exact, b.position_step_m, b.value_shift, in.noise_variance);
  EXPECT_EQ(out.origin, in.origin);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_LE(std::abs(out.t_s - in.t_s), q.time_s);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(out.p_W[i] - in.p_W[i]), q.position_m);
  EXPECT_LE(std::abs(out.value - in.value), q.value);
  // The noise gains the rounding's variance; the covariance's sigmas stay
  // within 1.1% (plus the rounding's q_p^2/12).
  const double q_v = 2.0 * q.value / (1.0 + 1e-12);
  EXPECT_NEAR(out.noise_variance, static_cast<float>(in.noise_variance) + q_v * q_v / 12.0, 1e-15);
  const double rounding = b.position_step_m * b.position_step_m / 12.0;
  for (int i = 0; i < 3; ++i) {
    const double ratio = std::sqrt(out.p_cov(i, i) - rounding) / std::sqrt(in.p_cov(i, i));
    EXPECT_NEAR(ratio, 1.0, std::exp2(1.0 / 64.0) - 1.0 + 1e-12);
  }
  EXPECT_EQ(CheckMeasurement(out), std::nullopt);
}

TEST(Batch, QuantisedRoundTripStaysWithinTheDocumentedBounds) {
  const auto ms = Track(60);
  const Quantisation q = Quantisation::ForSpacing(1.0);
  const EncodedBatch e = EncodeBatch(ms, q, 4096, false);
  ASSERT_EQ(e.count, 60u);
  // About 6 bytes a measurement on a path like the vortex mission's.
  EXPECT_LT(e.signed_part.size(), 60u * 7u + 30u);
  const Message m = DecodeMessage(FinishBatch(e.signed_part, std::nullopt));
  ASSERT_TRUE(m.ok()) << m.error;
  ASSERT_TRUE(m.batch);
  EXPECT_EQ(m.batch->origin, 2);
  EXPECT_EQ(m.batch->first_seq, 41u);
  EXPECT_FALSE(m.batch->signature);
  EXPECT_EQ(m.batch->signed_part, e.signed_part);
  ASSERT_EQ(m.batch->measurements.size(), 60u);
  for (std::size_t i = 0; i < ms.size(); ++i) ExpectWithinBounds(ms[i], m.batch->measurements[i], *m.batch);
}

TEST(Batch, ExactRoundTripIsBitForBit) {
  const auto ms = Track(3);
  Quantisation q;
  q.exact = true;
  const EncodedBatch e = EncodeBatch(ms, q, 4096, true);
  ASSERT_EQ(e.count, 3u);
  std::array<std::uint8_t, 64> sig{};
  sig.fill(0x5A);
  const Message m = DecodeMessage(FinishBatch(e.signed_part, sig));
  ASSERT_TRUE(m.ok()) << m.error;
  ASSERT_TRUE(m.batch && m.batch->signature);
  EXPECT_EQ(*m.batch->signature, sig);
  EXPECT_TRUE(m.batch->exact);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    PointMeasurement expect = ms[i];
    EXPECT_TRUE(SameMeasurement(m.batch->measurements[i], expect));
  }
}

TEST(Batch, FillsTheRoomItIsGivenAndSplitsWhereABatchMustEnd) {
  auto ms = Track(40);
  const Quantisation q = Quantisation::ForSpacing(1.0);
  for (std::size_t room : {40u, 57u, 247u}) {
    const EncodedBatch e = EncodeBatch(ms, q, room + 64, true);
    ASSERT_GE(e.count, 1u) << room;
    EXPECT_LE(e.signed_part.size(), room);
    if (e.count < ms.size()) {  // one more would not have fitted
      std::vector<PointMeasurement> more(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(e.count + 1));
      EXPECT_EQ(EncodeBatch(more, q, e.signed_part.size() + 64, true).count, e.count);
    }
  }
  EXPECT_EQ(EncodeBatch(ms, q, 64, true).count, 0u);  // no room beside the signature
  ms[10].noise_variance = 0.02;  // another noise variance starts another batch
  EXPECT_EQ(EncodeBatch(ms, q, 4096, false).count, 10u);
  ms[5].seq = 1000;  // and so does a gap
  EXPECT_EQ(EncodeBatch(ms, q, 4096, false).count, 5u);
}

TEST(Batch, AMeasurementBeyondTheCodesGoesExact) {
  auto ms = Track(2);
  ms[0].value = 1e300;
  const EncodedBatch e = EncodeBatch(ms, Quantisation::ForSpacing(1.0), 4096, false);
  const Message m = DecodeMessage(FinishBatch(e.signed_part, std::nullopt));
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_TRUE(m.batch->exact);
  EXPECT_EQ(m.batch->measurements[0].value, 1e300);
}

TEST(Batch, SigningInputIsTaggedSoItCannotPassForAnotherMessage) {
  const std::vector<std::uint8_t> part = {1, 2, 3};
  const auto in = BatchSigningInput(part);
  ASSERT_EQ(in.size(), sizeof kBatchSignatureTag - 1 + 3);
  EXPECT_EQ(std::string(in.begin(), in.begin() + sizeof kBatchSignatureTag - 1), kBatchSignatureTag);
}

TEST(Plan, RoundTripsToItsStep) {
  PlanSummary p;
  p.t0_s = 123.25;
  p.spacing_s = 3.0;
  p.waypoints_W = {{1.1, 2.2, 3.3}, {-4.0, 40.7, 2.6}, {39.9, 0.1, 3.49}};
  const Message m = DecodeMessage(EncodePlan(p));
  ASSERT_TRUE(m.ok()) << m.error;
  ASSERT_TRUE(m.plan);
  EXPECT_EQ(m.plan->t0_s, 123.25);
  EXPECT_EQ(m.plan->spacing_s, 3.0);
  ASSERT_EQ(m.plan->waypoints_W.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(m.plan->waypoints_W[i][k] - p.waypoints_W[i][k]), 0.125 + 1e-12);
}

TEST(Digest, RoundTrips) {
  const std::vector<DigestEntry> d = {{1, 300, 305}, {2, 0, 0}, {65535, 1ull << 40, (1ull << 40) + 3}};
  const Message m = DecodeMessage(EncodeDigest(d));
  ASSERT_TRUE(m.ok()) << m.error;
  ASSERT_EQ(m.digest->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ((*m.digest)[i].origin, d[i].origin);
    EXPECT_EQ((*m.digest)[i].contiguous, d[i].contiguous);
    EXPECT_EQ((*m.digest)[i].highest, d[i].highest);
  }
}

TEST(Repair, RoundTrips) {
  RepairAsk a;
  a.target = 0;
  a.ranges = {{3, 1, 90}, {4, 200, 200}};
  const Message m = DecodeMessage(EncodeRepair(a));
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_EQ(m.repair->target, 0);
  ASSERT_EQ(m.repair->ranges.size(), 2u);
  EXPECT_EQ(m.repair->ranges[0].last, 90u);
  EXPECT_EQ(m.repair->ranges[1].first, 200u);
}

TEST(Messages, EveryTruncationAndAnyTrailingByteIsRejectedWithAReason) {
  const auto batch = EncodeBatch(Track(20), Quantisation::ForSpacing(1.0), 4096, false).signed_part;
  PlanSummary p{10.0, 2.0, {{1, 2, 3}, {4, 5, 6}}};
  RepairAsk a{2, {{3, 1, 9}}};
  for (const auto& good : {batch, EncodePlan(p), EncodeDigest({{1, 5, 6}}), EncodeRepair(a)}) {
    ASSERT_TRUE(DecodeMessage(good).ok());
    for (std::size_t n = 0; n < good.size(); ++n) {
      const Message m = DecodeMessage(std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
      EXPECT_FALSE(m.ok()) << n;
      EXPECT_FALSE(m.error.empty());
    }
    auto longer = good;
    longer.push_back(0);
    const Message m = DecodeMessage(longer);
    EXPECT_FALSE(m.ok());
    EXPECT_NE(m.error.find("after the end"), std::string::npos) << m.error;
  }
  EXPECT_NE(DecodeMessage({0x21}).error.find("version = 2"), std::string::npos);
  EXPECT_NE(DecodeMessage({0x19}).error.find("type = 9"), std::string::npos);
}

TEST(Messages, OutOfRangeFieldsAreNamed) {
  auto digest = EncodeDigest({{1, 5, 6}});
  digest[2] = 0;  // origin 0
  EXPECT_NE(DecodeMessage(digest).error.find("digest origin = 0"), std::string::npos) << DecodeMessage(digest).error;
  auto twice = EncodeDigest({{1, 5, 6}, {1, 7, 7}});
  EXPECT_NE(DecodeMessage(twice).error.find("listed twice"), std::string::npos);
  auto batch = EncodeBatch(Track(3), Quantisation::ForSpacing(1.0), 4096, false).signed_part;
  batch[1] = 0x80;  // an undefined flag
  EXPECT_NE(DecodeMessage(batch).error.find("flags"), std::string::npos);
  PlanSummary p{10.0, 2.0, {{1, 2, 3}}};
  auto plan = EncodePlan(p);
  plan[3] = 0;  // no waypoint
  EXPECT_NE(DecodeMessage(plan).error.find("plan waypoints = 0"), std::string::npos) << DecodeMessage(plan).error;
}

}  // namespace
}  // namespace auvmap::acoustic
