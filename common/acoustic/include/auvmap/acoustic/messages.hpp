#pragma once
/// \file
/// The messages the fleet shares over an acoustic link, in a compact,
/// versioned binary encoding (version kVersion; every message begins with
/// its type byte). A message rides in one frame, or in fragments of several
/// (frame.hpp). Four types:
///
/// - **Batch**: consecutive measurements of one origin (seq first_seq ..
///   first_seq + n - 1), quantised or exact, with one Ed25519 signature of
///   the origin over the whole encoding (not one per measurement). Relays
///   forward a batch as it is, so the origin's signature still verifies.
/// - **PlanSummary**: a few waypoints of the sender's planned path.
/// - **DigestSummary**: per origin, the highest seq the sender holds with no
///   gaps, and how far beyond it it holds some.
/// - **RepairAsk**: seq ranges the sender lacks, asked of one peer or of
///   anyone.
///
/// Quantisation of a batch (Quantisation; each bound is what a decoded
/// measurement m' may differ from the measurement m that was encoded):
///
///     time      t' = round(64 t) / 64                 |t' - t| <= 1/128 s
///     position  p'_i = round(p_i / q_p) q_p           |p'_i - p_i| <= q_p / 2
///     value     v' = round(v / q_v) q_v               |v' - v| <= q_v / 2
///               q_v = sqrt(R32) / 2^value_shift
///     noise     R' = R32 + q_v^2 / 12                 R32 = R rounded to float
///     position  P = L L^T (Cholesky); row i of L = s_i u_i, s_i = sqrt(P_ii),
///     covariance  u_i a unit vector. s'_i = 2^(round(32 log2 s_i) / 32):
///               |s'_i / s_i - 1| <= 2^(1/64) - 1 (1.1%); the components
///               of u_i below the diagonal to steps of 1/64 (error <= 1/128,
///               1/64 where the diagonal one must be kept >= 1/64);
///               P' = L' L'^T + (q_p^2 / 12) I.
///
/// The q_v^2/12 and q_p^2/12 terms are the variance of the rounding itself
/// (uniform over one step): the decoded measurement states its error
/// honestly, so a map fed quantised measurements stays consistent. P' is
/// positive definite by construction. q_p is a power of two chosen from the
/// grid (about 1/16 of the smallest spacing, Quantisation::ForSpacing) and q_v
/// from the sensor's noise (default sqrt(R) / 8): the rounding adds R/768
/// to the noise and (q_p^2/12) to the position variance. An exact batch
/// carries the IEEE-754 doubles and decodes bit for bit.
///
/// Encoding of a quantised batch: the first measurement's codes as
/// varints, then per channel (time, x, y, z, value, the three log sigmas,
/// the three direction components) a bit width, and for each further
/// measurement the zigzag difference of each code from the one before, in
/// that width; time differences are taken from the batch's smallest one,
/// so a steady sampling rate costs no bits. Typical cost on the vortex
/// mission: about 6 bytes a measurement and 30 bytes a batch, plus the 64
/// bytes of the signature.
///
/// Decoding rejects, with a reason naming the field, the value and the
/// rule: an unknown type or version, a truncated or overlong body, counts
/// out of range, non-finite or out-of-range values, and measurements that
/// fail CheckMeasurement. Pure: no I/O.

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/field_map.hpp"

namespace auvmap::acoustic {

constexpr std::uint8_t kVersion = 1;

enum class MessageType : std::uint8_t { kBatch = 1, kPlan = 2, kDigest = 3, kRepair = 4 };
/// "batch", "plan", "digest", "repair".
const char* ToString(MessageType t);

/// The most measurements in one batch, ranges in one ask, origins in one
/// digest and waypoints in one plan summary.
constexpr std::size_t kMaxBatch = 255;
constexpr std::size_t kMaxRanges = 32;
constexpr std::size_t kMaxOrigins = 255;
constexpr std::size_t kMaxWaypoints = 16;

/// Position steps are powers of two, q_p = 2^e m, e in this range.
constexpr int kMinExponent = -14;
constexpr int kMaxExponent = 6;

struct Quantisation {
  bool exact = false;          ///< true: doubles, bit for bit
  int position_exponent = -4;  ///< q_p = 2^position_exponent m
  int value_shift = 3;         ///< q_v = sqrt(R) / 2^value_shift, 0..12
  double position_step_m() const { return std::ldexp(1.0, position_exponent); }
  /// q_p = the largest power of two at most the smallest spacing /
  /// 2^position_shift (1/16 m for 1 m cells).
  static Quantisation ForSpacing(double smallest_spacing_m, int position_shift = 4);
  /// \throws InputError naming the field under `prefix`.
  void ValidateOrThrow(const std::string& prefix = "quantisation") const;
};

/// The bounds of the header above for one decoded batch.
struct QuantisationBounds {
  double time_s = 0.0, position_m = 0.0, value = 0.0;
};
/// |t'-t|, |p'_i-p_i| and |v'-v| may not exceed these for a batch with
/// position step q_p (as sent, a float) and noise R (as sent).
QuantisationBounds BoundsOf(bool exact, double position_step_m, int value_shift, double noise_variance);

struct Batch {
  std::uint16_t origin = 0;
  std::uint64_t first_seq = 0;
  bool exact = false;
  double position_step_m = 0.0;  ///< q_p as sent, a power of two (0 when exact)
  int value_shift = 0;
  /// Decoded, seq first_seq + i; their signature fields are all zero (the
  /// batch's signature covers them together).
  std::vector<PointMeasurement> measurements;
  std::optional<std::array<std::uint8_t, 64>> signature;
  /// The encoding up to the signature: what the signature covers (after
  /// kBatchSignatureTag).
  std::vector<std::uint8_t> signed_part;
  std::uint64_t last_seq() const { return first_seq + measurements.size() - 1; }
};

/// Prepended to a batch's signed part before signing or verifying, so a
/// batch signature can never pass for a measurement's.
constexpr char kBatchSignatureTag[] = "auvmap-acoustic-batch-v1";
/// The bytes an origin signs for a batch.
std::vector<std::uint8_t> BatchSigningInput(const std::vector<std::uint8_t>& signed_part);

/// An encoded batch: the signed part and how many of the given
/// measurements it holds.
struct EncodedBatch {
  std::vector<std::uint8_t> signed_part;
  std::size_t count = 0;
};

/// Encodes the longest prefix of `ms` that fits in `max_bytes` (with room
/// for the signature when `sign`) and can share one batch: one origin,
/// consecutive seqs, one noise variance (as a float), at most kMaxBatch. A
/// first measurement that cannot be quantised (a code out of range) goes
/// exact. \pre ms is not empty and ms[0] passes CheckMeasurement; count is
/// 0 when not even one measurement fits.
EncodedBatch EncodeBatch(const std::vector<PointMeasurement>& ms, const Quantisation& q, std::size_t max_bytes,
                         bool sign);
/// The message: the signed part and, when given, the signature.
std::vector<std::uint8_t> FinishBatch(const std::vector<std::uint8_t>& signed_part,
                                      const std::optional<std::array<std::uint8_t, 64>>& signature);

struct PlanSummary {
  double t0_s = 0.0;       ///< time of the first waypoint, to 1/4 s
  double spacing_s = 0.0;  ///< between waypoints, to 1/4 s, > 0
  std::vector<Vector3> waypoints_W;  ///< NED, to position_step_m
};
/// Plans are sent to steps of this size (bound: half of it).
constexpr double kPlanPositionStep_m = 0.25;
std::vector<std::uint8_t> EncodePlan(const PlanSummary& p);

struct DigestEntry {
  std::uint16_t origin = 0;
  std::uint64_t contiguous = 0;  ///< the highest seq held with none missing below
  std::uint64_t highest = 0;     ///< >= contiguous
};
std::vector<std::uint8_t> EncodeDigest(const std::vector<DigestEntry>& entries);

struct RepairAsk {
  std::uint16_t target = 0;  ///< 0: anyone holding them
  struct Range {
    std::uint16_t origin = 0;
    std::uint64_t first = 0, last = 0;
  };
  std::vector<Range> ranges;
};
std::vector<std::uint8_t> EncodeRepair(const RepairAsk& a);

/// One decoded message, or why it is none.
struct Message {
  MessageType type = MessageType::kBatch;
  std::optional<Batch> batch;
  std::optional<PlanSummary> plan;
  std::optional<std::vector<DigestEntry>> digest;
  std::optional<RepairAsk> repair;
  std::string error;  ///< empty when decoded
  bool ok() const { return error.empty(); }
};
Message DecodeMessage(const std::vector<std::uint8_t>& bytes);

}  // namespace auvmap::acoustic
