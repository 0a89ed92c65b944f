#pragma once
/// \file
/// Frames: what one acoustic modem packet carries, of a fixed size
/// (configurable: 32, 64 and 256 bytes are typical packet sizes of
/// acoustic modems; any size in [kMinFrame, kMaxFrame]). Layout, integers
/// big-endian:
///
///     byte 0       0xA0 | version
///     bytes 1-2    sender id
///     bytes 3-4    frame seq (per sender, wrapping at 2^16)
///     records      kind (1 byte), length (1 byte), body
///                  kind 1: a whole message (messages.hpp)
///                  kind 2: a fragment: message id (2 bytes), index,
///                          count (1 byte each), then the chunk
///                  kind 0: the end; every byte after it must be 0
///     last 2 bytes CRC-16/CCITT-FALSE of everything before
///
/// A modem drops packets it cannot decode, so the CRC is a second line:
/// it turns any corruption the modem lets through into a named reject. A
/// message longer than a frame's room is cut into fragments (at most 64)
/// and reassembled by the receiver; a message of which one fragment is
/// lost is lost (the repair protocol asks again). The frame seq lets a
/// receiver drop replayed or duplicated frames (ReplayGuard); it is not
/// authenticated: authenticity is in the batches' signatures.
///
/// Pure: no I/O. Thread safety: none.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace auvmap::acoustic {

constexpr std::size_t kMinFrame = 16;
constexpr std::size_t kMaxFrame = 2048;
constexpr std::size_t kFrameHeader = 5;
constexpr std::size_t kFrameTrailer = 2;
constexpr std::size_t kRecordHeader = 2;
constexpr std::size_t kFragmentHeader = 4;
constexpr std::size_t kMaxFragments = 64;

/// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF, no reflection;
/// "123456789" gives 0x29B1).
std::uint16_t Crc16(const std::uint8_t* data, std::size_t size);

/// \throws InputError unless size is in [kMinFrame, kMaxFrame].
void CheckFrameSize(std::size_t frame_bytes, const std::string& field);

struct Record {
  enum class Kind : std::uint8_t { kMessage = 1, kFragment = 2 };
  Kind kind = Kind::kMessage;
  std::uint16_t message_id = 0;  ///< fragments only
  std::uint8_t index = 0, count = 0;
  std::vector<std::uint8_t> body;  ///< the message, or the chunk
  /// Bytes it takes in a frame.
  std::size_t size() const { return kRecordHeader + (kind == Kind::kFragment ? kFragmentHeader : 0) + body.size(); }
};

struct Frame {
  std::uint16_t sender = 0;
  std::uint16_t seq = 0;
  std::vector<Record> records;
};

/// Room for records in a frame of this size.
inline std::size_t RecordRoom(std::size_t frame_bytes) { return frame_bytes - kFrameHeader - kFrameTrailer; }
/// The longest message that fits one record of a frame of this size.
std::size_t WholeMessageRoom(std::size_t frame_bytes);

/// The frame's bytes, padded to frame_bytes. \pre the records fit.
std::vector<std::uint8_t> EncodeFrame(const Frame& f, std::size_t frame_bytes);

/// A frame, or why the bytes are none (truncated, oversized, bad version,
/// CRC mismatch, a record beyond the end, bytes after the end marker).
struct DecodedFrame {
  std::optional<Frame> frame;
  std::string error;
};
DecodedFrame DecodeFrame(const std::vector<std::uint8_t>& bytes, std::size_t frame_bytes);

/// A message as records: one whole record when it fits `room` bytes of
/// records, else fragments of at most `room` bytes each. \pre the message
/// needs at most kMaxFragments fragments.
std::vector<Record> Split(const std::vector<std::uint8_t>& message, std::uint16_t message_id, std::size_t room);
/// How many fragments Split makes of a message of this size (1: whole).
std::size_t PiecesOf(std::size_t message_bytes, std::size_t room);

/// Drops frames seen before: per sender, a seq is new when it is ahead of
/// the newest one (by less than 2^15) or within the 64 behind it and not
/// yet seen.
class ReplayGuard {
 public:
  /// Empty when new (and records it), else why it is refused.
  std::string Check(std::uint16_t sender, std::uint16_t seq);

 private:
  struct Window {
    std::uint16_t newest = 0;
    std::uint64_t seen = 0;  // bit i: newest - i seen
  };
  std::map<std::uint16_t, Window> windows_;
};

/// Puts fragmented messages together again. A partial message is dropped
/// after timeout_s without a new fragment, and a sender may have at most
/// kMaxPartial partial messages (the oldest goes first).
class Reassembler {
 public:
  static constexpr std::size_t kMaxPartial = 8;
  explicit Reassembler(double timeout_s = 120.0) : timeout_s_(timeout_s) {}
  /// The whole message when `r` completes one (or is whole), nullopt
  /// otherwise; `error` is set for a fragment that contradicts the others.
  std::optional<std::vector<std::uint8_t>> Add(std::uint16_t sender, const Record& r, double t_s, std::string& error);
  std::uint64_t expired() const { return expired_; }

 private:
  struct Partial {
    std::uint8_t count = 0;
    std::vector<std::optional<std::vector<std::uint8_t>>> pieces;
    double last_t_s = 0.0;
  };
  void Expire(double t_s);
  double timeout_s_;
  std::map<std::pair<std::uint16_t, std::uint16_t>, Partial> partial_;  // (sender, message id)
  std::uint64_t expired_ = 0;
};

}  // namespace auvmap::acoustic
