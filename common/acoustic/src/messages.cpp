#include "auvmap/acoustic/messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "auvmap/common/demand.hpp"
#include "message_format.hpp"
#include "auvmap/common/knowledge.hpp"
#include "bit_stream.hpp"

namespace auvmap::acoustic {
namespace {

using internal::BitReader;
using internal::BitWidth;
using internal::BitWriter;
using internal::Zigzag;

constexpr double kTimeCodesPerS = 64.0;
constexpr double kPlanTimeCodesPerS = 4.0;
constexpr double kSigmaCodesPerOctave = 32.0;
constexpr double kDirectionCodes = 64.0;
constexpr std::int64_t kMaxCode = std::int64_t{1} << 40;  // keeps every difference within 42 bits
constexpr int kMaxWidth = 48;
constexpr std::size_t kChannels = 11;  // t, x, y, z, v, 3 log sigmas, 3 direction components

// |v| < bound, for any v (std::llabs of the lowest value is undefined).
bool Within(std::int64_t v, std::int64_t bound) { return v > -bound && v < bound; }

std::uint8_t TypeByte(MessageType t) { return static_cast<std::uint8_t>((kVersion << 4) | static_cast<int>(t)); }

// The same bits as another type of the same size (IEEE-754 floats on the
// wire).
template <typename To, typename From>
To BitCast(From from) {
  static_assert(sizeof(To) == sizeof(From), "same size");
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

// The codes of one quantised measurement, in channel order.
using Codes = std::array<std::int64_t, kChannels>;

// The direction components below the diagonal of a unit row, kept so the
// diagonal component stays >= 1/64 (the decoded covariance is then
// positive definite).
void KeepDiagonal(std::int64_t& a, std::int64_t& b) {
  const std::int64_t limit = static_cast<std::int64_t>(kDirectionCodes * kDirectionCodes) - 1;
  while (a * a + b * b > limit) {
    if (std::llabs(a) >= std::llabs(b))
      a += a > 0 ? -1 : 1;
    else
      b += b > 0 ? -1 : 1;
  }
}

std::int64_t SigmaCode(double s) { return std::llround(kSigmaCodesPerOctave * std::log2(s)); }

// Codes of m under steps q_p and q_v; nullopt when a code would leave the
// range the encoding carries.
std::optional<Codes> Quantise(const PointMeasurement& m, double q_p, double q_v) {
  Codes c{};
  const double t = m.t_s * kTimeCodesPerS;
  if (!(t >= 0.0 && t < static_cast<double>(kMaxCode))) return std::nullopt;
  c[0] = std::llround(t);
  for (int i = 0; i < 3; ++i) {
    const double x = m.p_W[i] / q_p;
    if (!(std::abs(x) < static_cast<double>(kMaxCode))) return std::nullopt;
    c[1 + i] = std::llround(x);
  }
  const double v = m.value / q_v;
  if (!(std::abs(v) < static_cast<double>(kMaxCode))) return std::nullopt;
  c[4] = std::llround(v);
  const Eigen::LLT<Matrix3> llt(m.p_cov);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Matrix3 L = llt.matrixL();
  const double s0 = L(0, 0), s1 = std::hypot(L(1, 0), L(1, 1)), s2 = L.row(2).norm();
  if (!(s0 > 0.0 && s1 > 0.0 && s2 > 0.0)) return std::nullopt;
  c[5] = SigmaCode(s0);
  c[6] = SigmaCode(s1);
  c[7] = SigmaCode(s2);
  std::int64_t c10 = std::llround(kDirectionCodes * L(1, 0) / s1), unused = 0;
  KeepDiagonal(c10, unused);
  std::int64_t c20 = std::llround(kDirectionCodes * L(2, 0) / s2), c21 = std::llround(kDirectionCodes * L(2, 1) / s2);
  KeepDiagonal(c20, c21);
  c[8] = c10;
  c[9] = c20;
  c[10] = c21;
  return c;
}

std::optional<std::string> CheckCodes(const Codes& c) {
  if (c[0] < 0 || c[0] >= kMaxCode) return Format("time code %lld: must be in [0, 2^40)", static_cast<long long>(c[0]));
  for (std::size_t k = 1; k < 5; ++k)
    if (!Within(c[k], kMaxCode))
      return Format("code %zu = %lld: must be within +-2^40", k, static_cast<long long>(c[k]));
  for (std::size_t k = 5; k < 8; ++k)
    if (!Within(c[k], 1025))
      return Format("log sigma code %lld: must be within +-1024", static_cast<long long>(c[k]));
  const std::int64_t limit = static_cast<std::int64_t>(kDirectionCodes * kDirectionCodes) - 1;
  for (std::size_t k = 8; k < kChannels; ++k)
    if (!Within(c[k], 64)) return Format("direction code %lld: must be within +-63", static_cast<long long>(c[k]));
  if (c[8] * c[8] > limit || c[9] * c[9] + c[10] * c[10] > limit)
    return Format("direction codes (%lld; %lld, %lld): each row's must have a square sum <= 4095",
                  static_cast<long long>(c[8]), static_cast<long long>(c[9]), static_cast<long long>(c[10]));
  return std::nullopt;
}

PointMeasurement Dequantise(const Codes& c, std::uint16_t origin, std::uint64_t seq, double q_p, double q_v,
                            double r32) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = static_cast<double>(c[0]) / kTimeCodesPerS;
  for (int i = 0; i < 3; ++i) m.p_W[i] = static_cast<double>(c[1 + i]) * q_p;
  m.value = static_cast<double>(c[4]) * q_v;
  m.noise_variance = r32 + q_v * q_v / 12.0;
  const double s0 = std::exp2(static_cast<double>(c[5]) / kSigmaCodesPerOctave);
  const double s1 = std::exp2(static_cast<double>(c[6]) / kSigmaCodesPerOctave);
  const double s2 = std::exp2(static_cast<double>(c[7]) / kSigmaCodesPerOctave);
  const double u10 = static_cast<double>(c[8]) / kDirectionCodes;
  const double u20 = static_cast<double>(c[9]) / kDirectionCodes, u21 = static_cast<double>(c[10]) / kDirectionCodes;
  Matrix3 L = Matrix3::Zero();
  L(0, 0) = s0;
  L(1, 0) = s1 * u10;
  L(1, 1) = s1 * std::sqrt(1.0 - u10 * u10);
  L(2, 0) = s2 * u20;
  L(2, 1) = s2 * u21;
  L(2, 2) = s2 * std::sqrt(1.0 - u20 * u20 - u21 * u21);
  const double rounding = q_p * q_p / 12.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) {
      double sum = 0.0;
      for (int k = 0; k <= j; ++k) sum += L(i, k) * L(j, k);
      if (i == j) sum += rounding;
      m.p_cov(i, j) = sum;
      m.p_cov(j, i) = sum;
    }
  return m;
}

double ValueStep(double r32, int value_shift) { return std::sqrt(r32) / std::ldexp(1.0, value_shift); }

// The quantised body after the header's fixed part, for codes[0..n).
void WriteCodes(BitWriter& w, const std::vector<Codes>& codes, std::size_t n) {
  const Codes& first = codes[0];
  w.Varint(static_cast<std::uint64_t>(first[0]));
  for (std::size_t k = 1; k < kChannels; ++k) w.Signed(first[k]);
  if (n == 1) return;
  std::int64_t time_base = std::numeric_limits<std::int64_t>::max();
  for (std::size_t j = 1; j < n; ++j) time_base = std::min(time_base, codes[j][0] - codes[j - 1][0]);
  std::array<int, kChannels> width{};
  for (std::size_t j = 1; j < n; ++j) {
    width[0] = std::max(width[0], BitWidth(static_cast<std::uint64_t>(codes[j][0] - codes[j - 1][0] - time_base)));
    for (std::size_t k = 1; k < kChannels; ++k)
      width[k] = std::max(width[k], BitWidth(Zigzag(codes[j][k] - codes[j - 1][k])));
  }
  w.Signed(time_base);
  for (int wk : width) w.Bits(static_cast<std::uint64_t>(wk), 6);
  for (std::size_t j = 1; j < n; ++j) {
    w.Bits(static_cast<std::uint64_t>(codes[j][0] - codes[j - 1][0] - time_base), width[0]);
    for (std::size_t k = 1; k < kChannels; ++k) w.Bits(Zigzag(codes[j][k] - codes[j - 1][k]), width[k]);
  }
}

void WriteExact(BitWriter& w, const PointMeasurement& m) {
  w.U64(BitCast<std::uint64_t>(m.t_s));
  for (int i = 0; i < 3; ++i) w.U64(BitCast<std::uint64_t>(m.p_W[i]));
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) w.U64(BitCast<std::uint64_t>(m.p_cov(i, j)));
  w.U64(BitCast<std::uint64_t>(m.value));
  w.U64(BitCast<std::uint64_t>(m.noise_variance));
}

PointMeasurement ReadExact(BitReader& r, std::uint16_t origin, std::uint64_t seq) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = BitCast<double>(r.U64());
  for (int i = 0; i < 3; ++i) m.p_W[i] = BitCast<double>(r.U64());
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) m.p_cov(i, j) = m.p_cov(j, i) = BitCast<double>(r.U64());
  m.value = BitCast<double>(r.U64());
  m.noise_variance = BitCast<double>(r.U64());
  return m;
}

constexpr std::uint8_t kFlagExact = 1, kFlagSigned = 2;

void WriteBatchHeader(BitWriter& w, std::uint8_t flags, std::uint16_t origin, std::uint64_t first_seq,
                      std::size_t n) {
  w.Byte(TypeByte(MessageType::kBatch));
  w.Byte(flags);
  w.U16(origin);
  w.Varint(first_seq);
  w.Byte(static_cast<std::uint8_t>(n));
}

// How many of ms can share one batch with ms[0] (same origin, consecutive
// seqs, one float noise variance, quantisable), at most kMaxBatch.
std::size_t Shareable(const std::vector<PointMeasurement>& ms, bool exact, double q_p, int value_shift,
                      std::vector<Codes>& codes) {
  const float r32 = static_cast<float>(ms[0].noise_variance);
  const double q_v = ValueStep(r32, value_shift);
  std::size_t n = 0;
  for (; n < ms.size() && n < kMaxBatch; ++n) {
    const PointMeasurement& m = ms[n];
    if (m.origin != ms[0].origin || m.seq != ms[0].seq + n) break;
    if (exact) continue;
    if (static_cast<float>(m.noise_variance) != r32) break;
    const auto c = Quantise(m, q_p, q_v);
    if (!c) break;
    codes.push_back(*c);
  }
  return n;
}

std::vector<std::uint8_t> EncodeFirst(const std::vector<PointMeasurement>& ms, bool exact, double q_p, int value_shift,
                                      bool sign, const std::vector<Codes>& codes, std::size_t n) {
  std::vector<std::uint8_t> out;
  BitWriter w(out);
  const std::uint8_t flags = static_cast<std::uint8_t>((exact ? kFlagExact : 0) | (sign ? kFlagSigned : 0));
  WriteBatchHeader(w, flags, ms[0].origin, ms[0].seq, n);
  if (exact) {
    for (std::size_t j = 0; j < n; ++j) WriteExact(w, ms[j]);
    return out;
  }
  w.Byte(static_cast<std::uint8_t>(static_cast<std::int8_t>(std::ilogb(q_p))));
  w.Byte(static_cast<std::uint8_t>(value_shift));
  w.U32(BitCast<std::uint32_t>(static_cast<float>(ms[0].noise_variance)));
  WriteCodes(w, codes, n);
  return out;
}

// A reader over a whole message that names what went wrong.
struct Decoding {
  BitReader r;
  std::string error;
  bool Fail(std::string why) {
    if (error.empty()) error = std::move(why);
    return false;
  }
  bool Truncated(const char* where) { return r.overrun() ? Fail(Format("truncated in %s", where)) : true; }
};

std::optional<Batch> DecodeBatch(Decoding& d, std::size_t size) {
  BitReader& r = d.r;
  Batch b;
  const std::uint8_t flags = r.Byte();
  b.origin = r.U16();
  b.first_seq = r.Varint();
  const std::size_t n = r.Byte();
  if (!d.Truncated("the batch header")) return std::nullopt;
  if ((flags & ~(kFlagExact | kFlagSigned)) != 0) {
    d.Fail(Format("batch flags = 0x%02x: only bits 0 (exact) and 1 (signed) are defined", flags));
    return std::nullopt;
  }
  if (b.origin == 0) {
    d.Fail("batch origin = 0: must be >= 1");
    return std::nullopt;
  }
  if (b.first_seq == 0 || b.first_seq > std::numeric_limits<std::uint64_t>::max() - kMaxBatch) {
    d.Fail(Format("batch first_seq = %llu: must be >= 1 and leave room for the batch",
                  static_cast<unsigned long long>(b.first_seq)));
    return std::nullopt;
  }
  if (n == 0) {
    d.Fail("batch count = 0: must be in [1, 255]");
    return std::nullopt;
  }
  b.exact = (flags & kFlagExact) != 0;
  if (b.exact) {
    for (std::size_t j = 0; j < n; ++j) b.measurements.push_back(ReadExact(r, b.origin, b.first_seq + j));
    if (!d.Truncated("the exact measurements")) return std::nullopt;
  } else {
    const int exponent = static_cast<std::int8_t>(r.Byte());
    b.value_shift = r.Byte();
    const float r32 = BitCast<float>(r.U32());
    if (!d.Truncated("the quantisation header")) return std::nullopt;
    if (exponent < kMinExponent || exponent > kMaxExponent) {
      d.Fail(Format("batch position step = 2^%d m: the exponent must be in [%d, %d]", exponent, kMinExponent,
                    kMaxExponent));
      return std::nullopt;
    }
    const double qp = std::ldexp(1.0, exponent);
    if (b.value_shift > 12) {
      d.Fail(Format("batch value shift = %d: must be in [0, 12]", b.value_shift));
      return std::nullopt;
    }
    if (!(r32 > 0.0f && std::isfinite(r32))) {
      d.Fail(Format("batch noise variance = %g: must be finite and > 0", static_cast<double>(r32)));
      return std::nullopt;
    }
    b.position_step_m = qp;
    const double q_v = ValueStep(r32, b.value_shift);
    Codes c{};
    c[0] = static_cast<std::int64_t>(r.Varint() & 0x7FFFFFFFFFFFFFFFull);
    for (std::size_t k = 1; k < kChannels; ++k) c[k] = r.Signed();
    if (!d.Truncated("the first measurement")) return std::nullopt;
    if (auto why = CheckCodes(c)) {
      d.Fail(Format("batch measurement 0: %s", why->c_str()));
      return std::nullopt;
    }
    std::vector<Codes> codes{c};
    if (n > 1) {
      const std::int64_t time_base = r.Signed();
      std::array<int, kChannels> width{};
      for (int& wk : width) wk = static_cast<int>(r.Bits(6));
      if (!d.Truncated("the channel widths")) return std::nullopt;
      for (int wk : width)
        if (wk > kMaxWidth) {
          d.Fail(Format("batch channel width = %d bits: must be <= %d", wk, kMaxWidth));
          return std::nullopt;
        }
      if (!Within(time_base, kMaxCode)) {
        d.Fail(Format("batch time step code = %lld: must be within +-2^40", static_cast<long long>(time_base)));
        return std::nullopt;
      }
      for (std::size_t j = 1; j < n; ++j) {
        c[0] += time_base + static_cast<std::int64_t>(r.Bits(width[0]));
        for (std::size_t k = 1; k < kChannels; ++k) c[k] += internal::Unzigzag(r.Bits(width[k]));
        if (auto why = CheckCodes(c)) {
          d.Fail(Format("batch measurement %zu: %s", j, why->c_str()));
          return std::nullopt;
        }
        codes.push_back(c);
      }
    }
    if (!d.Truncated("the quantised measurements")) return std::nullopt;
    for (std::size_t j = 0; j < n; ++j)
      b.measurements.push_back(Dequantise(codes[j], b.origin, b.first_seq + j, qp, q_v, r32));
  }
  r.Align();
  if ((flags & kFlagSigned) != 0) {
    std::array<std::uint8_t, 64> sig{};
    for (auto& byte : sig) byte = r.Byte();
    if (!d.Truncated("the signature")) return std::nullopt;
    b.signature = sig;
  }
  if (r.bytes_used() != size) {
    d.Fail(Format("%zu bytes after the end of the batch", size - r.bytes_used()));
    return std::nullopt;
  }
  for (std::size_t j = 0; j < n; ++j)
    if (auto why = CheckMeasurement(b.measurements[j])) {
      d.Fail(Format("batch measurement %zu: %s", j, why->c_str()));
      return std::nullopt;
    }
  return b;
}

std::optional<PlanSummary> DecodePlan(Decoding& d) {
  BitReader& r = d.r;
  PlanSummary p;
  const std::uint64_t t0 = r.Varint(), spacing = r.Varint();
  const std::size_t n = r.Byte();
  if (!d.Truncated("the plan header")) return std::nullopt;
  if (t0 >= (std::uint64_t{1} << 40)) {
    d.Fail(Format("plan t0 code = %llu: must be < 2^40", static_cast<unsigned long long>(t0)));
    return std::nullopt;
  }
  if (spacing == 0 || spacing > 4 * 3600) {
    d.Fail(Format("plan spacing code = %llu: must be in [1, 14400] (quarter seconds)",
                  static_cast<unsigned long long>(spacing)));
    return std::nullopt;
  }
  if (n == 0 || n > kMaxWaypoints) {
    d.Fail(Format("plan waypoints = %zu: must be in [1, %zu]", n, kMaxWaypoints));
    return std::nullopt;
  }
  p.t0_s = static_cast<double>(t0) / kPlanTimeCodesPerS;
  p.spacing_s = static_cast<double>(spacing) / kPlanTimeCodesPerS;
  std::array<std::int64_t, 3> c{};
  for (std::size_t j = 0; j < n; ++j) {
    for (auto& ci : c) {
      const std::int64_t step = r.Signed();
      if (!Within(step, kMaxCode) || !Within(ci + step, kMaxCode)) {
        d.Fail(Format("plan waypoint %zu: code beyond +-2^40", j));
        return std::nullopt;
      }
      ci += step;
    }
    p.waypoints_W.emplace_back(static_cast<double>(c[0]) * kPlanPositionStep_m,
                               static_cast<double>(c[1]) * kPlanPositionStep_m,
                               static_cast<double>(c[2]) * kPlanPositionStep_m);
  }
  if (!d.Truncated("the waypoints")) return std::nullopt;
  return p;
}

bool ReadOrigin(Decoding& d, const char* what, std::uint16_t& origin, bool zero_ok) {
  const std::uint64_t o = d.r.Varint();
  if (d.r.overrun()) return d.Truncated(what);
  if (o > 65535 || (o == 0 && !zero_ok))
    return d.Fail(Format("%s = %llu: must be in [%d, 65535]", what, static_cast<unsigned long long>(o), zero_ok ? 0 : 1));
  origin = static_cast<std::uint16_t>(o);
  return true;
}

std::optional<std::vector<DigestEntry>> DecodeDigest(Decoding& d) {
  const std::uint64_t n = d.r.Varint();
  if (!d.Truncated("the digest header")) return std::nullopt;
  if (n > kMaxOrigins) {
    d.Fail(Format("digest origins = %llu: must be <= %zu", static_cast<unsigned long long>(n), kMaxOrigins));
    return std::nullopt;
  }
  std::vector<DigestEntry> out;
  for (std::uint64_t j = 0; j < n; ++j) {
    DigestEntry e;
    if (!ReadOrigin(d, "digest origin", e.origin, false)) return std::nullopt;
    e.contiguous = d.r.Varint();
    const std::uint64_t beyond = d.r.Varint();
    if (!d.Truncated("the digest entries")) return std::nullopt;
    if (beyond > std::numeric_limits<std::uint64_t>::max() - e.contiguous) {
      d.Fail(Format("digest origin %u: highest seq overflows", e.origin));
      return std::nullopt;
    }
    e.highest = e.contiguous + beyond;
    for (const DigestEntry& seen : out)
      if (seen.origin == e.origin) {
        d.Fail(Format("digest origin %u: listed twice", e.origin));
        return std::nullopt;
      }
    out.push_back(e);
  }
  return out;
}

std::optional<RepairAsk> DecodeRepair(Decoding& d) {
  RepairAsk a;
  if (!ReadOrigin(d, "repair target", a.target, true)) return std::nullopt;
  const std::size_t n = d.r.Byte();
  if (!d.Truncated("the repair header")) return std::nullopt;
  if (n == 0 || n > kMaxRanges) {
    d.Fail(Format("repair ranges = %zu: must be in [1, %zu]", n, kMaxRanges));
    return std::nullopt;
  }
  for (std::size_t j = 0; j < n; ++j) {
    RepairAsk::Range g;
    if (!ReadOrigin(d, "repair origin", g.origin, false)) return std::nullopt;
    g.first = d.r.Varint();
    const std::uint64_t extra = d.r.Varint();
    if (!d.Truncated("the repair ranges")) return std::nullopt;
    if (g.first == 0 || extra > std::numeric_limits<std::uint64_t>::max() - g.first) {
      d.Fail(Format("repair range %zu: first = %llu must be >= 1 and the range must not overflow", j,
                    static_cast<unsigned long long>(g.first)));
      return std::nullopt;
    }
    g.last = g.first + extra;
    a.ranges.push_back(g);
  }
  return a;
}

}  // namespace

const char* ToString(MessageType t) {
  switch (t) {
    case MessageType::kBatch: return "batch";
    case MessageType::kPlan: return "plan";
    case MessageType::kDigest: return "digest";
    case MessageType::kRepair: return "repair";
  }
  return "unknown";
}

Quantisation Quantisation::ForSpacing(double smallest_spacing_m, int position_shift) {
  Quantisation q;
  q.position_exponent = std::clamp(std::ilogb(smallest_spacing_m) - position_shift, kMinExponent, kMaxExponent);
  return q;
}

void Quantisation::ValidateOrThrow(const std::string& prefix) const {
  if (exact) return;
  if (position_exponent < kMinExponent || position_exponent > kMaxExponent)
    throw InputError(Format("%s.position_exponent = %d: must be in [%d, %d] (steps of 2^%d to 2^%d m)", prefix.c_str(),
                            position_exponent, kMinExponent, kMaxExponent, kMinExponent, kMaxExponent));
  if (value_shift < 0 || value_shift > 12)
    throw InputError(Format("%s.value_shift = %d: must be in [0, 12]", prefix.c_str(), value_shift));
}

QuantisationBounds BoundsOf(bool exact, double position_step_m, int value_shift, double noise_variance) {
  if (exact) return {};
  // (position_step_m is a power of two, exact as a double.)
  const float r32 = static_cast<float>(noise_variance);
  // A half step, and a relative 1e-12 for the rounding of the products
  // themselves (code * step is rounded once).
  QuantisationBounds b;
  b.time_s = 0.5 / kTimeCodesPerS * (1.0 + 1e-12);
  b.position_m = 0.5 * position_step_m * (1.0 + 1e-12);
  b.value = 0.5 * ValueStep(r32, value_shift) * (1.0 + 1e-12);
  return b;
}

std::vector<std::uint8_t> BatchSigningInput(const std::vector<std::uint8_t>& signed_part) {
  constexpr std::size_t kTag = sizeof kBatchSignatureTag - 1;
  std::vector<std::uint8_t> out(kTag + signed_part.size());
  for (std::size_t i = 0; i < kTag; ++i) out[i] = static_cast<std::uint8_t>(kBatchSignatureTag[i]);
  std::copy(signed_part.begin(), signed_part.end(), out.begin() + static_cast<std::ptrdiff_t>(kTag));
  return out;
}

EncodedBatch EncodeBatch(const std::vector<PointMeasurement>& ms, const Quantisation& q, std::size_t max_bytes,
                         bool sign) {
  AUVMAP_DEMAND(!ms.empty());
  const std::size_t reserve = sign ? 64 : 0;
  if (max_bytes <= reserve) return {};
  const std::size_t budget = max_bytes - reserve;
  const double q_p = q.position_step_m();
  std::vector<Codes> codes;
  bool exact = q.exact;
  std::size_t n = Shareable(ms, exact, q_p, q.value_shift, codes);
  if (n == 0) {  // the first one cannot be quantised: send it exact
    exact = true;
    n = Shareable(ms, exact, q_p, q.value_shift, codes);
  }
  // The encoding grows with n: the longest prefix within the budget.
  std::size_t lo = 0, hi = n;
  std::vector<std::uint8_t> best;
  while (lo < hi) {
    const std::size_t mid = (lo + hi + 1) / 2;
    std::vector<std::uint8_t> bytes = EncodeFirst(ms, exact, q_p, q.value_shift, sign, codes, mid);
    if (bytes.size() <= budget) {
      lo = mid;
      best = std::move(bytes);
    } else {
      hi = mid - 1;
    }
  }
  return {std::move(best), lo};
}

std::vector<std::uint8_t> FinishBatch(const std::vector<std::uint8_t>& signed_part,
                                      const std::optional<std::array<std::uint8_t, 64>>& signature) {
  std::vector<std::uint8_t> out = signed_part;
  AUVMAP_DEMAND(out.size() > 1);
  AUVMAP_DEMAND(((out[1] & kFlagSigned) != 0) == signature.has_value());
  if (signature) out.insert(out.end(), signature->begin(), signature->end());
  return out;
}

std::vector<std::uint8_t> EncodePlan(const PlanSummary& p) {
  AUVMAP_DEMAND(!p.waypoints_W.empty() && p.waypoints_W.size() <= kMaxWaypoints);
  std::vector<std::uint8_t> out;
  BitWriter w(out);
  w.Byte(TypeByte(MessageType::kPlan));
  w.Varint(static_cast<std::uint64_t>(std::llround(std::max(0.0, p.t0_s) * kPlanTimeCodesPerS)));
  w.Varint(static_cast<std::uint64_t>(std::clamp<long long>(std::llround(p.spacing_s * kPlanTimeCodesPerS), 1, 14400)));
  w.Byte(static_cast<std::uint8_t>(p.waypoints_W.size()));
  std::array<std::int64_t, 3> last{};
  for (const Vector3& wp : p.waypoints_W)
    for (int i = 0; i < 3; ++i) {
      const std::int64_t c = std::llround(wp[i] / kPlanPositionStep_m);
      w.Signed(c - last[i]);
      last[i] = c;
    }
  return out;
}

std::vector<std::uint8_t> EncodeDigest(const std::vector<DigestEntry>& entries) {
  AUVMAP_DEMAND(entries.size() <= kMaxOrigins);
  std::vector<std::uint8_t> out;
  BitWriter w(out);
  w.Byte(TypeByte(MessageType::kDigest));
  w.Varint(entries.size());
  for (const DigestEntry& e : entries) {
    AUVMAP_DEMAND(e.origin != 0 && e.highest >= e.contiguous);
    w.Varint(e.origin);
    w.Varint(e.contiguous);
    w.Varint(e.highest - e.contiguous);
  }
  return out;
}

std::vector<std::uint8_t> EncodeRepair(const RepairAsk& a) {
  AUVMAP_DEMAND(!a.ranges.empty() && a.ranges.size() <= kMaxRanges);
  std::vector<std::uint8_t> out;
  BitWriter w(out);
  w.Byte(TypeByte(MessageType::kRepair));
  w.Varint(a.target);
  w.Byte(static_cast<std::uint8_t>(a.ranges.size()));
  for (const RepairAsk::Range& g : a.ranges) {
    AUVMAP_DEMAND(g.origin != 0 && g.first >= 1 && g.last >= g.first);
    w.Varint(g.origin);
    w.Varint(g.first);
    w.Varint(g.last - g.first);
  }
  return out;
}

Message DecodeMessage(const std::vector<std::uint8_t>& bytes) {
  Message m;
  if (bytes.empty()) {
    m.error = "empty message";
    return m;
  }
  const int version = bytes[0] >> 4, type = bytes[0] & 0x0F;
  if (version != kVersion) {
    m.error = Format("message version = %d: this build reads version %d", version, kVersion);
    return m;
  }
  if (type < 1 || type > 4) {
    m.error = Format("message type = %d: must be 1 (batch), 2 (plan), 3 (digest) or 4 (repair)", type);
    return m;
  }
  m.type = static_cast<MessageType>(type);
  Decoding d{BitReader(bytes.data() + 1, bytes.size() - 1), {}};
  switch (m.type) {
    case MessageType::kBatch: m.batch = DecodeBatch(d, bytes.size() - 1); break;
    case MessageType::kPlan: m.plan = DecodePlan(d); break;
    case MessageType::kDigest: m.digest = DecodeDigest(d); break;
    case MessageType::kRepair: m.repair = DecodeRepair(d); break;
  }
  if (d.error.empty() && m.type != MessageType::kBatch && d.r.bytes_used() != bytes.size() - 1)
    d.Fail(Format("%zu bytes after the end of the %s", bytes.size() - 1 - d.r.bytes_used(), ToString(m.type)));
  if (!d.error.empty()) {
    m.error = Format("%s: %s", ToString(m.type), d.error.c_str());
    m.batch.reset();
    m.plan.reset();
    m.digest.reset();
    m.repair.reset();
  } else if (m.batch) {
    const std::size_t body = bytes.size() - (m.batch->signature ? 64 : 0);
    m.batch->signed_part.assign(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(body));
  }
  return m;
}

}  // namespace auvmap::acoustic
