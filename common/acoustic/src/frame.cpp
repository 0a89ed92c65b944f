#include "auvmap/acoustic/frame.hpp"

#include <algorithm>

#include "auvmap/common/demand.hpp"
#include "message_format.hpp"

namespace auvmap::acoustic {
namespace {
constexpr std::uint8_t kFrameMagic = 0xA0;
constexpr std::uint8_t kFrameVersion = 1;
constexpr std::size_t kMaxRecordBody = 255;
}  // namespace

std::uint16_t Crc16(const std::uint8_t* data, std::size_t size) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= static_cast<std::uint16_t>(data[i] << 8);
    for (int b = 0; b < 8; ++b)
      crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

void CheckFrameSize(std::size_t frame_bytes, const std::string& field) {
  if (frame_bytes < kMinFrame || frame_bytes > kMaxFrame)
    throw InputError(Format("%s = %zu: must be in [%zu, %zu] bytes", field.c_str(), frame_bytes, kMinFrame, kMaxFrame));
}

std::size_t WholeMessageRoom(std::size_t frame_bytes) {
  return std::min(kMaxRecordBody, RecordRoom(frame_bytes) - kRecordHeader);
}

std::vector<std::uint8_t> EncodeFrame(const Frame& f, std::size_t frame_bytes) {
  std::vector<std::uint8_t> out;
  out.reserve(frame_bytes);
  out.push_back(kFrameMagic | kFrameVersion);
  out.push_back(static_cast<std::uint8_t>(f.sender >> 8));
  out.push_back(static_cast<std::uint8_t>(f.sender));
  out.push_back(static_cast<std::uint8_t>(f.seq >> 8));
  out.push_back(static_cast<std::uint8_t>(f.seq));
  for (const Record& r : f.records) {
    const std::size_t len = r.size() - kRecordHeader;
    AUVMAP_DEMAND(len <= kMaxRecordBody && !r.body.empty());
    out.push_back(static_cast<std::uint8_t>(r.kind));
    out.push_back(static_cast<std::uint8_t>(len));
    if (r.kind == Record::Kind::kFragment) {
      out.push_back(static_cast<std::uint8_t>(r.message_id >> 8));
      out.push_back(static_cast<std::uint8_t>(r.message_id));
      out.push_back(r.index);
      out.push_back(r.count);
    }
    out.insert(out.end(), r.body.begin(), r.body.end());
  }
  AUVMAP_DEMAND(out.size() + kFrameTrailer <= frame_bytes);
  out.resize(frame_bytes - kFrameTrailer, 0);
  const std::uint16_t crc = Crc16(out.data(), out.size());
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  out.push_back(static_cast<std::uint8_t>(crc));
  return out;
}

DecodedFrame DecodeFrame(const std::vector<std::uint8_t>& bytes, std::size_t frame_bytes) {
  DecodedFrame d;
  if (bytes.size() < frame_bytes) {
    d.error = Format("frame of %zu bytes: truncated (frames are %zu bytes)", bytes.size(), frame_bytes);
    return d;
  }
  if (bytes.size() > frame_bytes) {
    d.error = Format("frame of %zu bytes: oversized (frames are %zu bytes)", bytes.size(), frame_bytes);
    return d;
  }
  const std::size_t end = frame_bytes - kFrameTrailer;
  const std::uint16_t crc = static_cast<std::uint16_t>((bytes[end] << 8) | bytes[end + 1]);
  const std::uint16_t want = Crc16(bytes.data(), end);
  if (crc != want) {
    d.error = Format("frame CRC = 0x%04x: the bytes give 0x%04x (corrupted)", crc, want);
    return d;
  }
  if ((bytes[0] & 0xF0) != kFrameMagic || (bytes[0] & 0x0F) != kFrameVersion) {
    d.error = Format("frame byte 0 = 0x%02x: must be 0x%02x (an auvmap frame of version %d)", bytes[0],
                     kFrameMagic | kFrameVersion, kFrameVersion);
    return d;
  }
  Frame f;
  f.sender = static_cast<std::uint16_t>((bytes[1] << 8) | bytes[2]);
  f.seq = static_cast<std::uint16_t>((bytes[3] << 8) | bytes[4]);
  if (f.sender == 0) {
    d.error = "frame sender = 0: must be >= 1";
    return d;
  }
  std::size_t pos = kFrameHeader;
  while (pos < end && bytes[pos] != 0) {
    if (pos + kRecordHeader > end) {
      d.error = Format("frame record at byte %zu: its header runs past the end", pos);
      return d;
    }
    Record r;
    const std::uint8_t kind = bytes[pos];
    const std::size_t len = bytes[pos + 1];
    if (kind != 1 && kind != 2) {
      d.error = Format("frame record at byte %zu: kind = %u: must be 1 (message) or 2 (fragment)", pos, kind);
      return d;
    }
    if (pos + kRecordHeader + len > end) {
      d.error = Format("frame record at byte %zu: length %zu runs past the end", pos, len);
      return d;
    }
    r.kind = static_cast<Record::Kind>(kind);
    std::size_t body = pos + kRecordHeader;
    if (r.kind == Record::Kind::kFragment) {
      if (len <= kFragmentHeader) {
        d.error = Format("frame fragment at byte %zu: length %zu leaves no chunk", pos, len);
        return d;
      }
      r.message_id = static_cast<std::uint16_t>((bytes[body] << 8) | bytes[body + 1]);
      r.index = bytes[body + 2];
      r.count = bytes[body + 3];
      if (r.count < 2 || r.count > kMaxFragments || r.index >= r.count) {
        d.error = Format("frame fragment %u of %u: count must be in [2, %zu] and the index below it", r.index, r.count,
                         kMaxFragments);
        return d;
      }
      body += kFragmentHeader;
    } else if (len == 0) {
      d.error = Format("frame record at byte %zu: an empty message", pos);
      return d;
    }
    r.body.assign(bytes.begin() + static_cast<std::ptrdiff_t>(body),
                  bytes.begin() + static_cast<std::ptrdiff_t>(pos + kRecordHeader + len));
    f.records.push_back(std::move(r));
    pos += kRecordHeader + len;
  }
  for (std::size_t i = pos; i < end; ++i)
    if (bytes[i] != 0) {
      d.error = Format("frame byte %zu = 0x%02x after the end marker: must be 0", i, bytes[i]);
      return d;
    }
  if (f.records.empty()) {
    d.error = "frame without a record";
    return d;
  }
  d.frame = std::move(f);
  return d;
}

std::size_t PiecesOf(std::size_t message_bytes, std::size_t room) {
  if (message_bytes + kRecordHeader <= room && message_bytes <= kMaxRecordBody) return 1;
  const std::size_t chunk = std::min(kMaxRecordBody, room) - kRecordHeader - kFragmentHeader;
  return (message_bytes + chunk - 1) / chunk;
}

std::vector<Record> Split(const std::vector<std::uint8_t>& message, std::uint16_t message_id, std::size_t room) {
  AUVMAP_DEMAND(!message.empty());
  std::vector<Record> out;
  const std::size_t pieces = PiecesOf(message.size(), room);
  if (pieces == 1) {
    out.push_back(Record{Record::Kind::kMessage, 0, 0, 0, message});
    return out;
  }
  AUVMAP_DEMAND(pieces <= kMaxFragments);
  const std::size_t chunk = std::min(kMaxRecordBody, room) - kRecordHeader - kFragmentHeader;
  for (std::size_t i = 0; i < pieces; ++i) {
    Record r{Record::Kind::kFragment, message_id, static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(pieces), {}};
    const std::size_t from = i * chunk, to = std::min(message.size(), from + chunk);
    r.body.assign(message.begin() + static_cast<std::ptrdiff_t>(from), message.begin() + static_cast<std::ptrdiff_t>(to));
    out.push_back(std::move(r));
  }
  return out;
}

std::string ReplayGuard::Check(std::uint16_t sender, std::uint16_t seq) {
  auto [it, fresh] = windows_.try_emplace(sender);
  Window& w = it->second;
  if (fresh) {
    w.newest = seq;
    w.seen = 1;
    return {};
  }
  const std::uint16_t ahead = static_cast<std::uint16_t>(seq - w.newest);
  if (ahead != 0 && ahead < 0x8000) {
    w.seen = ahead >= 64 ? 1 : (w.seen << ahead) | 1;
    w.newest = seq;
    return {};
  }
  const std::uint16_t behind = static_cast<std::uint16_t>(w.newest - seq);
  if (behind >= 64) return Format("frame seq %u of sender %u: stale (%u behind the newest, %u)", seq, sender, behind, w.newest);
  if ((w.seen >> behind) & 1u) return Format("frame seq %u of sender %u: replayed (seen before)", seq, sender);
  w.seen |= std::uint64_t{1} << behind;
  return {};
}

void Reassembler::Expire(double t_s) {
  for (auto it = partial_.begin(); it != partial_.end();) {
    if (t_s - it->second.last_t_s > timeout_s_) {
      ++expired_;
      it = partial_.erase(it);
    } else {
      ++it;
    }
  }
}

std::optional<std::vector<std::uint8_t>> Reassembler::Add(std::uint16_t sender, const Record& r, double t_s,
                                                          std::string& error) {
  if (r.kind == Record::Kind::kMessage) return r.body;
  Expire(t_s);
  const auto key = std::make_pair(sender, r.message_id);
  auto it = partial_.find(key);
  if (it == partial_.end()) {
    std::size_t held = 0;
    auto oldest = partial_.end();
    for (auto p = partial_.lower_bound({sender, 0}); p != partial_.end() && p->first.first == sender; ++p) {
      ++held;
      if (oldest == partial_.end() || p->second.last_t_s < oldest->second.last_t_s) oldest = p;
    }
    if (held >= kMaxPartial) {
      ++expired_;
      partial_.erase(oldest);
    }
    Partial p;
    p.count = r.count;
    p.pieces.resize(r.count);
    it = partial_.emplace(key, std::move(p)).first;
  }
  Partial& p = it->second;
  if (p.count != r.count) {
    error = Format("fragment %u of message %u from %u: count %u, its other fragments said %u", r.index, r.message_id,
                   sender, r.count, p.count);
    partial_.erase(it);
    return std::nullopt;
  }
  p.last_t_s = t_s;
  auto& slot = p.pieces[r.index];
  if (slot && *slot != r.body) {
    error = Format("fragment %u of message %u from %u: differs from the copy held", r.index, r.message_id, sender);
    partial_.erase(it);
    return std::nullopt;
  }
  slot = r.body;
  for (const auto& piece : p.pieces)
    if (!piece) return std::nullopt;
  std::vector<std::uint8_t> whole;
  for (const auto& piece : p.pieces) whole.insert(whole.end(), piece->begin(), piece->end());
  partial_.erase(it);
  return whole;
}

}  // namespace auvmap::acoustic
