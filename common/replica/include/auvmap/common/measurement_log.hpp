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
/// Precision: a quantised measurement (one decoded from an acoustic batch)
/// is held until the exact one arrives and replaces it (kUpgraded); a
/// quantised copy of one held exact is a duplicate. The anti-entropy over
/// the full-rate path counts only exact ones as held (Held::kExact, the
/// default), so after a surfacing the peers send the exact measurements of
/// everything held quantised, once; the acoustic path counts both.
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

enum class LogInsert { kNew, kDuplicate, kConflict, kBadSeq, kUpgraded };

/// Which measurements count as held: exact ones only, or quantised too.
enum class Held { kExact, kAny };

class MeasurementLog {
 public:
  /// Adds m unless (origin, seq) is held; seq 0 is refused (kBadSeq). An
  /// exact m replaces a quantised one held (kUpgraded; the one replaced is
  /// copied to `replaced` when given).
  LogInsert Add(const PointMeasurement& m, PointMeasurement* replaced = nullptr);
  /// Removes (origin, seq); false when it is not held. The contiguous
  /// marks fall back below it.
  bool Remove(std::uint16_t origin, std::uint64_t seq);
  bool Has(std::uint16_t origin, std::uint64_t seq) const;
  const PointMeasurement* Find(std::uint16_t origin, std::uint64_t seq) const;

  /// Highest seq of `origin` held with every lower one held too (0: none).
  std::uint64_t Contiguous(std::uint16_t origin, Held held = Held::kExact) const;
  /// Highest seq of `origin` held at all (0: none).
  std::uint64_t Highest(std::uint16_t origin) const;
  /// Contiguous() of every origin held, by origin.
  std::vector<OriginSeq> Progress(Held held = Held::kExact) const;

  /// The ranges a peer holds (its Progress) that this log lacks, at most
  /// max_ranges of them and max_count measurements in all, oldest first
  /// per origin.
  std::vector<SeqSpan> Missing(const std::vector<OriginSeq>& peer, std::size_t max_ranges, std::uint64_t max_count,
                               Held held = Held::kExact) const;
  /// The held measurements of a range, at most max_count, in seq order.
  std::vector<PointMeasurement> Range(const SeqSpan& span, std::size_t max_count, Held held = Held::kExact) const;

  std::size_t size() const { return size_; }
  /// How many of them are quantised.
  std::size_t quantised() const { return quantised_; }
  /// Per origin: how many of its measurements are held, and how many of
  /// those quantised.
  struct OriginHeld {
    std::uint16_t origin = 0;
    std::size_t held = 0, quantised = 0;
  };
  std::vector<OriginHeld> HeldByOrigin() const;

 private:
  struct Origin {
    std::map<std::uint64_t, PointMeasurement> by_seq;
    std::uint64_t contiguous = 0;        // any precision
    std::uint64_t contiguous_exact = 0;  // exact ones only
  };
  static bool Counts(const PointMeasurement& m, Held held) { return held == Held::kAny || !m.quantised; }
  std::map<std::uint16_t, Origin> origins_;
  std::size_t size_ = 0, quantised_ = 0;
};

/// Same content (bit for bit) of two measurements.
bool SameMeasurement(const PointMeasurement& a, const PointMeasurement& b);

}  // namespace auvmap
