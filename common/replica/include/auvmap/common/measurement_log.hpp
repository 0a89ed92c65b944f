#pragma once
/// \file
/// MeasurementLog: every measurement a participant holds, each once, keyed
/// by (origin, seq), with what anti-entropy needs: per origin the highest
/// seq held with no gaps below it (a Digest entry), the ranges a peer holds
/// that this log lacks (a RepairRequest), and ranges to answer with.
///
/// Sequence numbers start at 1 per origin. A measurement whose (origin, seq)
/// is already held is a duplicate when its content is the same and a
/// conflict when it differs (a bug or forgery upstream: the first one stays).
///
/// Thread safety: none.

#include <cstdint>
#include <map>
#include <vector>

#include "auvmap/common/field_map.hpp"

namespace auvmap {

/// Origin and the highest seq held contiguously from 1.
struct OriginSeq {
  std::uint16_t origin = 0;
  std::uint64_t seq = 0;      ///< the highest seq held with no gaps below it
  std::uint64_t highest = 0;  ///< the highest seq held at all (0: not known, take seq)
  bool operator==(const OriginSeq& o) const { return origin == o.origin && seq == o.seq && highest == o.highest; }
};

/// An inclusive range of one origin's sequence numbers.
struct SeqSpan {
  std::uint16_t origin = 0;
  std::uint64_t first = 0, last = 0;
  std::uint64_t count() const { return last - first + 1; }
  bool operator==(const SeqSpan& o) const { return origin == o.origin && first == o.first && last == o.last; }
};

enum class LogInsert { kNew, kDuplicate, kConflict, kBadSeq };

class MeasurementLog {
 public:
  /// Adds m unless (origin, seq) is held; seq 0 is refused (kBadSeq).
  LogInsert Add(const PointMeasurement& m);
  bool Has(std::uint16_t origin, std::uint64_t seq) const;
  const PointMeasurement* Find(std::uint16_t origin, std::uint64_t seq) const;

  /// Highest seq of `origin` held with every lower one held too (0: none).
  std::uint64_t Contiguous(std::uint16_t origin) const;
  /// Highest seq of `origin` held at all (0: none).
  std::uint64_t Highest(std::uint16_t origin) const;
  /// Contiguous() of every origin held, by origin.
  std::vector<OriginSeq> Progress() const;

  /// The ranges a peer holds (its Progress) that this log lacks, at most
  /// max_ranges of them and max_count measurements in all, oldest first
  /// per origin.
  std::vector<SeqSpan> Missing(const std::vector<OriginSeq>& peer, std::size_t max_ranges,
                               std::uint64_t max_count) const;
  /// The held measurements of a range, at most max_count, in seq order.
  std::vector<PointMeasurement> Range(const SeqSpan& span, std::size_t max_count) const;

  std::size_t size() const { return size_; }

 private:
  struct Origin {
    std::map<std::uint64_t, PointMeasurement> by_seq;
    std::uint64_t contiguous = 0;
  };
  std::map<std::uint16_t, Origin> origins_;
  std::size_t size_ = 0;
};

/// Same content (bit for bit) of two measurements.
bool SameMeasurement(const PointMeasurement& a, const PointMeasurement& b);

}  // namespace auvmap
