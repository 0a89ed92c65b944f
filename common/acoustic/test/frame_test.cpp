#include "auvmap/acoustic/frame.hpp"

#include <gtest/gtest.h>

#include <string>

namespace auvmap::acoustic {
namespace {

std::vector<std::uint8_t> Bytes(std::size_t n, std::uint8_t start = 1) {
  std::vector<std::uint8_t> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(start + i * 7);
  return b;
}

TEST(Crc16, MatchesThePublishedCheckValue) {
  const std::string check = "123456789";  // CRC-16/CCITT-FALSE's check: 0x29B1
  EXPECT_EQ(Crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0x29B1);
}

TEST(Frame, RoundTripsMessagesAndFragmentsAtEveryModemSize) {
  for (std::size_t size : {32u, 64u, 256u}) {
    Frame f;
    f.sender = 3;
    f.seq = 65535;
    f.records.push_back(Record{Record::Kind::kMessage, 0, 0, 0, Bytes(5)});
    f.records.push_back(Record{Record::Kind::kFragment, 513, 1, 3, Bytes(RecordRoom(size) - 7 - 2 - 4)});
    const auto bytes = EncodeFrame(f, size);
    ASSERT_EQ(bytes.size(), size);
    const DecodedFrame d = DecodeFrame(bytes, size);
    ASSERT_TRUE(d.frame) << d.error;
    EXPECT_EQ(d.frame->sender, 3);
    EXPECT_EQ(d.frame->seq, 65535);
    ASSERT_EQ(d.frame->records.size(), 2u);
    EXPECT_EQ(d.frame->records[0].body, Bytes(5));
    EXPECT_EQ(d.frame->records[1].message_id, 513);
    EXPECT_EQ(d.frame->records[1].index, 1);
    EXPECT_EQ(d.frame->records[1].count, 3);
    EXPECT_EQ(d.frame->records[1].body, f.records[1].body);
  }
}

TEST(Frame, RejectsTruncatedOversizedCorruptedAndForeignFramesWithAReason) {
  Frame f;
  f.sender = 2;
  f.records.push_back(Record{Record::Kind::kMessage, 0, 0, 0, Bytes(10)});
  const auto good = EncodeFrame(f, 64);
  auto cut = good;
  cut.pop_back();
  EXPECT_NE(DecodeFrame(cut, 64).error.find("truncated"), std::string::npos);
  auto big = good;
  big.push_back(0);
  EXPECT_NE(DecodeFrame(big, 64).error.find("oversized"), std::string::npos);
  for (std::size_t bit = 0; bit < 64 * 8; ++bit) {  // every single bit flip
    auto flipped = good;
    flipped[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    const DecodedFrame d = DecodeFrame(flipped, 64);
    EXPECT_FALSE(d.frame) << "bit " << bit;
    EXPECT_NE(d.error.find("CRC"), std::string::npos) << d.error;
  }
  // Valid CRC, wrong content: the structural checks name the rule.
  auto reseal = [](std::vector<std::uint8_t> b) {
    const std::uint16_t crc = Crc16(b.data(), b.size() - 2);
    b[b.size() - 2] = static_cast<std::uint8_t>(crc >> 8);
    b[b.size() - 1] = static_cast<std::uint8_t>(crc);
    return b;
  };
  auto version = good;
  version[0] = 0xA2;
  EXPECT_NE(DecodeFrame(reseal(version), 64).error.find("version"), std::string::npos);
  auto past = good;
  past[6] = 200;  // the record's length beyond the frame
  EXPECT_NE(DecodeFrame(reseal(past), 64).error.find("past the end"), std::string::npos);
  auto trailing = good;
  trailing[40] = 9;
  EXPECT_NE(DecodeFrame(reseal(trailing), 64).error.find("after the end marker"), std::string::npos);
  auto kind = good;
  kind[5] = 7;
  EXPECT_NE(DecodeFrame(reseal(kind), 64).error.find("kind = 7"), std::string::npos);
}

TEST(Frame, SplitAndReassembleInAnyOrderWithDuplicates) {
  const auto message = Bytes(300);
  for (std::size_t size : {32u, 64u, 256u}) {
    const auto records = Split(message, 77, RecordRoom(size));
    EXPECT_EQ(records.size(), PiecesOf(message.size(), RecordRoom(size)));
    for (const Record& r : records) EXPECT_LE(r.size(), RecordRoom(size));
    Reassembler re;
    std::string error;
    std::optional<std::vector<std::uint8_t>> whole;
    for (std::size_t i = records.size(); i-- > 0;) {
      EXPECT_FALSE(whole);
      whole = re.Add(4, records[i], 1.0, error);
      if (i == records.size() - 1 && records.size() > 1) {
        EXPECT_FALSE(re.Add(4, records[i], 1.0, error));  // a duplicate
      }
    }
    EXPECT_TRUE(error.empty()) << error;
    ASSERT_TRUE(whole);
    EXPECT_EQ(*whole, message);
  }
  const auto small = Split(Bytes(10), 1, RecordRoom(64));
  ASSERT_EQ(small.size(), 1u);
  EXPECT_EQ(small[0].kind, Record::Kind::kMessage);
}

TEST(Frame, ReassemblyForgetsStaleAndBoundsPartialMessages) {
  const auto records = Split(Bytes(100), 5, RecordRoom(32));
  ASSERT_GT(records.size(), 2u);
  Reassembler re(10.0);
  std::string error;
  EXPECT_FALSE(re.Add(1, records[0], 0.0, error));
  for (std::size_t i = 1; i < records.size(); ++i) EXPECT_FALSE(re.Add(1, records[i], 20.0, error));  // the first expired
  EXPECT_EQ(re.expired(), 1u);
  for (std::uint16_t id = 100; id < 100 + Reassembler::kMaxPartial + 3; ++id) {
    Record r = records[0];
    r.message_id = id;
    re.Add(2, r, 30.0, error);
  }
  EXPECT_GE(re.expired(), 4u);
  Record liar = records[1];
  liar.count = static_cast<std::uint8_t>(liar.count + 1);
  EXPECT_FALSE(re.Add(1, liar, 20.0, error));
  EXPECT_NE(error.find("its other fragments said"), std::string::npos) << error;
}

TEST(ReplayGuard, RefusesReplayedAndStaleFramesAndFollowsTheWrap) {
  ReplayGuard g;
  EXPECT_EQ(g.Check(1, 65530), "");
  EXPECT_EQ(g.Check(1, 65535), "");
  EXPECT_EQ(g.Check(1, 2), "");  // across the wrap
  EXPECT_EQ(g.Check(1, 65533), "");  // late but not seen
  EXPECT_NE(g.Check(1, 65533).find("replayed"), std::string::npos);
  EXPECT_NE(g.Check(1, 2).find("replayed"), std::string::npos);
  EXPECT_EQ(g.Check(1, 200), "");
  EXPECT_NE(g.Check(1, 3).find("stale"), std::string::npos);
  EXPECT_EQ(g.Check(2, 3), "");  // another sender's own window
}

}  // namespace
}  // namespace auvmap::acoustic
