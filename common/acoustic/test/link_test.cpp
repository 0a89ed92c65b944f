#include "auvmap/acoustic/link.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "auvmap/common/fnv.hpp"

namespace auvmap::acoustic {
namespace {

PointMeasurement Sample(std::uint16_t origin, std::uint64_t seq) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = static_cast<double>(seq);
  const double a = 0.05 * static_cast<double>(seq);
  m.p_W = Vector3(20.0 + 10.0 * std::cos(a + origin), 20.0 + 10.0 * std::sin(a + origin), 2.5 + 0.5 * origin);
  m.p_cov = Matrix3::Identity() * (0.04 + 0.001 * static_cast<double>(seq % 5));
  m.p_cov(0, 1) = m.p_cov(1, 0) = 0.005;
  m.value = 10.0 + std::sin(0.1 * static_cast<double>(seq)) + 0.1 * origin;
  m.noise_variance = 0.01;
  return m;
}

// A stand-in for an origin's signature: a keyed hash spread over 64 bytes
// (the real one is Ed25519, in the I/O library).
std::array<std::uint8_t, 64> Tag(std::uint16_t origin, const std::vector<std::uint8_t>& input) {
  std::array<std::uint8_t, 64> sig{};
  std::uint64_t h = Fnv1a(input.data(), input.size()) ^ origin;
  for (std::size_t i = 0; i < sig.size(); ++i) {
    sig[i] = static_cast<std::uint8_t>(h >> (8 * (i % 8)));
    if (i % 8 == 7) h = h * 1099511628211ull + i;
  }
  return sig;
}

struct Member {
  std::uint16_t id;
  AcousticLink link;
  MeasurementLog log;
};

// Members take turns, one frame a slot, each frame heard by those in
// reach of the speaker (by default all); each takes one measurement a
// second.
using Hears = std::function<bool(std::uint16_t speaker, std::uint16_t listener)>;
void Fly(std::vector<Member>& fleet, double slot_s, double until_s, std::vector<std::string>& rejects,
         const Hears& hears = [](std::uint16_t, std::uint16_t) { return true; }) {
  std::uint64_t seq = 0;
  std::size_t turn = 0;
  for (double t = 0.0; t < until_s; t += slot_s) {
    while (static_cast<double>(seq + 1) <= t) {
      ++seq;
      for (Member& m : fleet) m.log.Add(Sample(m.id, seq));
    }
    Member& speaker = fleet[turn++ % fleet.size()];
    PlanSummary plan{t, 2.0, {Vector3(1, 2, 3), Vector3(2, 3, 3)}};
    const auto frame = speaker.link.NextFrame(t, speaker.log, plan);
    if (!frame) continue;
    for (Member& m : fleet) {
      if (&m == &speaker || !hears(speaker.id, m.id)) continue;
      LinkArrivals a = m.link.Receive(*frame, t + 1.0);
      for (const PointMeasurement& pm : a.measurements) {
        const PointMeasurement& truth = Sample(pm.origin, pm.seq);
        const QuantisationBounds q = BoundsOf(false, 1.0 / 16.0, 3, truth.noise_variance);
        EXPECT_TRUE(pm.quantised);
        EXPECT_LE(std::abs(pm.t_s - truth.t_s), q.time_s);
        EXPECT_LE((pm.p_W - truth.p_W).cwiseAbs().maxCoeff(), q.position_m);
        EXPECT_LE(std::abs(pm.value - truth.value), q.value);
        m.log.Add(pm);
      }
      rejects.insert(rejects.end(), a.rejects.begin(), a.rejects.end());
    }
  }
}

// Members 1..n, each signing its batches and checking every other's.
std::vector<Member> SignedFleet(const LinkConfig& c, std::uint16_t n) {
  std::vector<Member> fleet;
  for (std::uint16_t id = 1; id <= n; ++id) {
    fleet.push_back(Member{id, AcousticLink(id, c), {}});
    fleet.back().link.SetSigner([id](const std::vector<std::uint8_t>& in) { return Tag(id, in); });
    fleet.back().link.SetVerifier(
        [](std::uint16_t origin, const std::vector<std::uint8_t>& in, const std::array<std::uint8_t, 64>& sig) {
          return Tag(origin, in) == sig ? std::string() : std::string("signature does not verify");
        });
  }
  return fleet;
}

TEST(AcousticLink, AtAModemsRateEveryPeerHoldsMostOfTheOthersMeasurementsQuantisedAndSigned) {
  LinkConfig c;
  c.frame_bytes = 64;
  c.quantisation = Quantisation::ForSpacing(1.0);
  std::vector<Member> fleet = SignedFleet(c, 3);
  // 600 bit/s, 64-byte frames: 0.2 s + 0.85 s a frame, 0.1 s guard.
  std::vector<std::string> rejects;
  Fly(fleet, 1.15, 300.0, rejects);
  EXPECT_TRUE(rejects.empty()) << rejects.front();
  for (const Member& m : fleet)
    for (const Member& peer : fleet) {
      if (&m == &peer) continue;
      const std::size_t held = m.log.Range(SeqSpan{peer.id, 1, 300}, 1000, Held::kAny).size();
      EXPECT_GE(held, 270u) << m.id << " of " << peer.id;  // of 299; 290 measured
    }
  EXPECT_GT(fleet[0].link.counters().plans_sent, 5u);
  EXPECT_GT(fleet[0].link.counters().digests_sent, 3u);
}

// Three vehicles in a line: 1 hears 2, 2 hears 3, 1 and 3 are out of
// each other's range. 2 relays each one's batches to the other, as they
// came, so the origin's signature still verifies at the far end.
TEST(AcousticLink, BatchesCrossAVehicleInTheMiddleWithTheirOriginsSignature) {
  LinkConfig c;
  c.frame_bytes = 64;
  c.quantisation = Quantisation::ForSpacing(1.0);
  c.digest_interval_s = 20.0;
  std::vector<Member> fleet = SignedFleet(c, 3);
  std::vector<std::string> rejects;
  Fly(fleet, 1.15, 400.0, rejects, [](std::uint16_t a, std::uint16_t b) { return a == 2 || b == 2; });
  EXPECT_TRUE(rejects.empty()) << rejects.front();
  const std::size_t one_at_three = fleet[2].log.Range(SeqSpan{1, 1, 400}, 1000, Held::kAny).size();
  const std::size_t three_at_one = fleet[0].log.Range(SeqSpan{3, 1, 400}, 1000, Held::kAny).size();
  // Of 399, none heard directly. The middle has a third of the airtime
  // for three origins' data, its own first every other turn: 66 and 44
  // measured (a signed batch of about ten costs 2 to 3 frames of 64 bytes).
  EXPECT_GE(one_at_three, 33u);
  EXPECT_GE(three_at_one, 22u);
  EXPECT_GE(fleet[1].link.counters().relays_sent, 5u);
  EXPECT_EQ(fleet[0].link.counters().relays_sent + fleet[2].link.counters().relays_sent, 0u)
      << "the ends have no one to relay to";
  const LinkCounters& mid = fleet[1].link.counters();
  std::printf("in a line: 3 holds %zu of 1's 399 measurements, 1 holds %zu of 3's; the middle sent %llu frames: "
              "%llu relays, %llu own batches\n",
              one_at_three, three_at_one, static_cast<unsigned long long>(mid.frames_sent),
              static_cast<unsigned long long>(mid.relays_sent), static_cast<unsigned long long>(mid.batches_sent));
}

// A batch lost on the way: the receiver sees in the sender's digest what
// it lacks, asks for it, and the answer brings it.
TEST(AcousticLink, WhatALostFrameCarriedIsAskedForAndAnswered) {
  LinkConfig c;
  c.frame_bytes = 256;
  c.quantisation = Quantisation::ForSpacing(1.0);
  c.digest_interval_s = 10.0;
  AcousticLink a(1, c), b(2, c);
  MeasurementLog log_a, log_b;
  for (std::uint64_t s = 1; s <= 20; ++s) log_a.Add(Sample(1, s));
  const auto lost = a.NextFrame(20.0, log_a, std::nullopt);  // seqs 1 to 20 and a digest: never heard
  ASSERT_TRUE(lost);
  for (std::uint64_t s = 21; s <= 30; ++s) log_a.Add(Sample(1, s));
  // 30 s on: the next batch (21 to 30) and a digest (1 to 30) reach b.
  for (const auto& pm : b.Receive(*a.NextFrame(30.0, log_a, std::nullopt), 31.0).measurements) log_b.Add(pm);
  ASSERT_EQ(log_b.size(), 10u);
  // b asks a for 1 to 20; a answers with them, its own, signed afresh.
  const auto ask = b.NextFrame(32.0, log_b, std::nullopt);
  ASSERT_TRUE(ask);
  EXPECT_EQ(b.counters().asks_sent, 1u);
  EXPECT_TRUE(a.Receive(*ask, 33.0).rejects.empty());
  for (double t = 34.0; t < 40.0; t += 1.0)
    if (auto f = a.NextFrame(t, log_a, std::nullopt))
      for (const auto& pm : b.Receive(*f, t + 0.5).measurements) log_b.Add(pm);
  EXPECT_EQ(log_b.Contiguous(1, Held::kAny), 30u);
  EXPECT_GE(a.counters().answers_sent, 1u);
}

TEST(AcousticLink, ABatchWithAForeignSignatureIsDroppedAndNamed) {
  LinkConfig c;
  c.frame_bytes = 256;
  c.quantisation = Quantisation::ForSpacing(1.0);
  AcousticLink liar(2, c), honest(1, c);
  liar.SetSigner([](const std::vector<std::uint8_t>& in) { return Tag(3, in); });  // not its own key
  honest.SetVerifier([](std::uint16_t origin, const std::vector<std::uint8_t>& in, const std::array<std::uint8_t, 64>& sig) {
    return Tag(origin, in) == sig ? std::string() : std::string("signature does not verify");
  });
  MeasurementLog log;
  for (std::uint64_t s = 1; s <= 10; ++s) log.Add(Sample(2, s));
  const auto frame = liar.NextFrame(11.0, log, std::nullopt);
  ASSERT_TRUE(frame);
  const LinkArrivals a = honest.Receive(*frame, 12.0);
  EXPECT_TRUE(a.measurements.empty());
  ASSERT_FALSE(a.rejects.empty());
  EXPECT_NE(a.rejects[0].find("origin 2, seqs 1 to 10, from 2: signature does not verify"), std::string::npos)
      << a.rejects[0];
  EXPECT_EQ(honest.counters().batches_forged, 1u);
  EXPECT_NE(honest.Receive(*frame, 13.0).rejects.at(0).find("replayed"), std::string::npos);
}

TEST(AcousticLink, TheFreshestMeasurementsGoFirstWhenMoreWaitThanFit) {
  LinkConfig c;
  c.frame_bytes = 32;
  c.quantisation = Quantisation::ForSpacing(1.0);
  AcousticLink a(1, c), b(2, c);
  MeasurementLog log;
  for (std::uint64_t s = 1; s <= 100; ++s) log.Add(Sample(1, s));
  std::vector<PointMeasurement> got;
  for (int slot = 0; slot < 6 && got.empty(); ++slot) {
    const auto frame = a.NextFrame(100.0 + slot, log, std::nullopt);
    ASSERT_TRUE(frame);
    for (const auto& pm : b.Receive(*frame, 101.0 + slot).measurements) got.push_back(pm);
  }
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().seq, 100u);
  EXPECT_GT(got.front().seq, 50u);
}

}  // namespace
}  // namespace auvmap::acoustic

namespace auvmap::acoustic {
namespace {

TEST(AcousticLink, APlanSummaryGoesWholeInOneSmallFrameWithFewerWaypoints) {
  LinkConfig c;
  c.frame_bytes = 32;
  c.quantisation = Quantisation::ForSpacing(1.0);
  AcousticLink a(1, c), b(2, c);
  PlanSummary plan{40.0, 1.0, {}};
  for (int i = 0; i < 8; ++i) plan.waypoints_W.push_back(Vector3(10.0 + 3.7 * i, 20.0 - 2.1 * i, 2.5 + 0.1 * i));
  const auto frame = a.NextFrame(40.0, MeasurementLog{}, plan);
  ASSERT_TRUE(frame);
  const LinkArrivals got = b.Receive(*frame, 41.0);
  ASSERT_EQ(got.plans.count(1), 1u);
  const PlanSummary& p = got.plans.at(1);
  EXPECT_LT(p.waypoints_W.size(), 8u);
  EXPECT_GE(p.waypoints_W.size(), 2u);
  // Every other waypoint dropped each time: the spacing doubles with it.
  EXPECT_EQ(p.spacing_s * static_cast<double>(p.waypoints_W.size()), 8.0);
  EXPECT_LE((p.waypoints_W[1] - plan.waypoints_W[static_cast<std::size_t>(p.spacing_s)]).norm(), 0.25);
}

}  // namespace
}  // namespace auvmap::acoustic
