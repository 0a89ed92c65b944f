#pragma once
// Bit-level writing and reading for the acoustic messages: fields of a
// given width, most significant bit first, LEB128 varints and zigzag
// signed integers. The reader never reads past its end: a read beyond it
// sets overrun() and returns 0, so a decoder checks once at the end of a
// section instead of after every field.

#include <cstdint>
#include <vector>

namespace auvmap::acoustic::internal {

/// Zigzag: 0, -1, 1, -2, ... -> 0, 1, 2, 3, ...
inline std::uint64_t Zigzag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
inline std::int64_t Unzigzag(std::uint64_t u) {
  return static_cast<std::int64_t>(u >> 1) ^ -static_cast<std::int64_t>(u & 1);
}
/// Bits needed for an unsigned value (0 for 0).
inline int BitWidth(std::uint64_t u) {
  int w = 0;
  while (u != 0) {
    ++w;
    u >>= 1;
  }
  return w;
}

class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void Bits(std::uint64_t v, int width) {
    for (int i = width - 1; i >= 0; --i) Bit((v >> i) & 1u);
  }
  void Byte(std::uint8_t b) { Bits(b, 8); }
  void U16(std::uint16_t v) { Bits(v, 16); }
  void U32(std::uint32_t v) { Bits(v, 32); }
  void U64(std::uint64_t v) { Bits(v, 64); }
  void Varint(std::uint64_t v) {
    do {
      const std::uint8_t low = v & 0x7Fu;
      v >>= 7;
      Byte(static_cast<std::uint8_t>(low | (v != 0 ? 0x80u : 0u)));
    } while (v != 0);
  }
  void Signed(std::int64_t v) { Varint(Zigzag(v)); }

 private:
  void Bit(std::uint64_t b) {
    if (used_ == 0) out_.push_back(0);
    if (b) out_.back() |= static_cast<std::uint8_t>(0x80u >> used_);
    used_ = (used_ + 1) & 7;
  }
  std::vector<std::uint8_t>& out_;
  int used_ = 0;  // bits used of the last byte (0: it is full or there is none)
};

class BitReader {
 public:
  BitReader(const std::uint8_t* data, std::size_t size) : data_(data), bits_(size * 8) {}
  std::uint64_t Bits(int width) {
    std::uint64_t v = 0;
    for (int i = 0; i < width; ++i) v = (v << 1) | Bit();
    return v;
  }
  std::uint8_t Byte() { return static_cast<std::uint8_t>(Bits(8)); }
  std::uint16_t U16() { return static_cast<std::uint16_t>(Bits(16)); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Bits(32)); }
  std::uint64_t U64() { return Bits(64); }
  /// At most 10 bytes (64 bits); a longer one overruns.
  std::uint64_t Varint() {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const std::uint8_t b = Byte();
      v |= static_cast<std::uint64_t>(b & 0x7Fu) << shift;
      if ((b & 0x80u) == 0) return v;
    }
    overrun_ = true;
    return 0;
  }
  std::int64_t Signed() { return Unzigzag(Varint()); }
  /// Skips to the next byte boundary.
  void Align() { pos_ = (pos_ + 7) / 8 * 8; }
  bool overrun() const { return overrun_; }
  std::size_t bytes_used() const { return (pos_ + 7) / 8; }
  std::size_t bits_left() const { return pos_ < bits_ ? bits_ - pos_ : 0; }

 private:
  std::uint64_t Bit() {
    if (pos_ >= bits_) {
      overrun_ = true;
      return 0;
    }
    const std::uint64_t b = (data_[pos_ / 8] >> (7 - pos_ % 8)) & 1u;
    ++pos_;
    return b;
  }
  const std::uint8_t* data_;
  std::size_t bits_;
  std::size_t pos_ = 0;
  bool overrun_ = false;
};

}  // namespace auvmap::acoustic::internal
