#include "transport_wide.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(AUVMAP_NO_CLONES)
#define AUVMAP_WIDE 1
#include <immintrin.h>
#if !defined(__clang__)
// GCC 12's vminpd and vmaxpd intrinsics pass an undefined vector as the
// merge source no lane takes, which -Wmaybe-uninitialized reports.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#else
#define AUVMAP_WIDE 0
#endif

#include <cstdint>
#include <cstdlib>
#include <type_traits>

namespace auvmap::internal {

#if AUVMAP_WIDE

// Everything up to the pop is compiled for AVX-512F (lambdas included) and
// only called after WideKernelsAvailable() said the CPU has it.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f")
#endif

namespace {

#define AUVMAP_KERNEL_INLINE __attribute__((always_inline)) inline

using V = __m512d;
using M = __mmask8;

constexpr unsigned kFull = 0xFF;

// Full vectors load and store without a mask; only a row's last, partial
// vector is masked (kTail).
template <bool kTail>
AUVMAP_KERNEL_INLINE V Load(const double* p, M m) {
  if constexpr (kTail)
    return _mm512_maskz_loadu_pd(m, p);
  else
    return _mm512_loadu_pd(p);
}
template <bool kTail>
AUVMAP_KERNEL_INLINE void Store(double* p, V v, M m) {
  if constexpr (kTail)
    _mm512_mask_storeu_pd(p, m, v);
  else
    _mm512_storeu_pd(p, v);
}
AUVMAP_KERNEL_INLINE V Add(V a, V b) { return _mm512_add_pd(a, b); }
AUVMAP_KERNEL_INLINE V Sub(V a, V b) { return _mm512_sub_pd(a, b); }
AUVMAP_KERNEL_INLINE V Mul(V a, V b) { return _mm512_mul_pd(a, b); }
AUVMAP_KERNEL_INLINE __m512i Bits(V v) { return _mm512_castpd_si512(v); }
AUVMAP_KERNEL_INLINE V Real(__m512i v) { return _mm512_castsi512_pd(v); }

// The portable HalfSlope, lane by lane: with s the sign of dp,
// max(0, min(min(dm s, |dp|), (dm s + 2 |dp|) / 6)) s. Multiplying by
// s = +-1 is exact, so it is done on the sign bit: dm s is dm with dp's sign
// bit xor-ed in, and the result (never negative) takes dp's sign bit.
// vminpd(a, b) is a < b ? a : b and vmaxpd(m, 0) is m > 0 ? m : 0, the
// portable code's selects.
AUVMAP_KERNEL_INLINE V HalfSlope(V dm, V dp) {
  const __m512i sign = _mm512_set1_epi64(static_cast<std::int64_t>(0x8000000000000000ull));
  const V a = Real(_mm512_ternarylogic_epi64(Bits(dm), Bits(dp), sign, 0x78));  // dm ^ (dp & sign)
  const V b = Real(_mm512_andnot_si512(sign, Bits(dp)));
  V m = _mm512_min_pd(a, b);
  const V t = Mul(Add(a, Add(b, b)), _mm512_set1_pd(1.0 / 6.0));
  m = _mm512_min_pd(t, m);
  m = _mm512_max_pd(m, _mm512_setzero_pd());
  return Real(_mm512_ternarylogic_epi64(Bits(m), Bits(dp), sign, 0xF8));  // m | (dp & sign)
}

// One axis's faces for a vector of 8: the Courant numbers, 1 - |c| and which
// lanes flow toward +axis.
struct Faces {
  V c, k;
  M pos;
};

template <bool kTail>
AUVMAP_KERNEL_INLINE Faces FacesOf(const double* c, M m) {
  Faces f;
  f.c = Load<kTail>(c, m);
  const __m512i sign = _mm512_set1_epi64(static_cast<std::int64_t>(0x8000000000000000ull));
  f.k = Sub(_mm512_set1_pd(1.0), Real(_mm512_andnot_si512(sign, Bits(f.c))));
  f.pos = _mm512_cmp_pd_mask(f.c, _mm512_setzero_pd(), _CMP_GE_OQ);  // c >= 0
  return f;
}

// c times the face value (FaceValue in field_map.cpp) from the cells lo2 lo1
// | face | hi1 hi2. kKind: +1 every face of the row flows toward +axis, -1
// every face toward -axis, 0 either.
template <int kKind>
AUVMAP_KERNEL_INLINE V Flux(const Faces& f, V lo2, V lo1, V hi1, V hi2) {
  if constexpr (kKind > 0) {
    return Mul(f.c, Add(lo1, Mul(f.k, HalfSlope(Sub(lo1, lo2), Sub(hi1, lo1)))));
  } else if constexpr (kKind < 0) {
    return Mul(f.c, Add(hi1, Mul(f.k, HalfSlope(Sub(hi1, hi2), Sub(lo1, hi1)))));
  } else {
    const V qu = _mm512_mask_blend_pd(f.pos, hi1, lo1);
    const V qd = _mm512_mask_blend_pd(f.pos, lo1, hi1);
    const V quu = _mm512_mask_blend_pd(f.pos, hi2, lo2);
    return Mul(f.c, Add(qu, Mul(f.k, HalfSlope(Sub(qu, quu), Sub(qd, qu)))));
  }
}

// The fluxes through 8 faces whose lower cell lo1 is at p (its value
// already loaded); s is the axis stride.
template <int kKind, bool kTail>
AUVMAP_KERNEL_INLINE V FluxAt(const Faces& f, const double* p, V lo1, std::ptrdiff_t s, M m) {
  return Flux<kKind>(f, Load<kTail>(p - s, m), lo1, Load<kTail>(p + s, m), Load<kTail>(p + 2 * s, m));
}

AUVMAP_KERNEL_INLINE M TailMask(int left) { return static_cast<M>((1u << left) - 1u); }

// Runs body<false>(t, all) over the full vectors of a row of n and
// body<true>(t, mask) over its partial last one.
template <typename Body>
AUVMAP_KERNEL_INLINE void ForRow(int n, Body&& body) {
  int t = 0;
  for (; t + 8 <= n; t += 8) body(std::false_type{}, t, M{kFull});
  if (t < n) body(std::true_type{}, t, TailMask(n - t));
}

// Calls f(std::integral_constant<int, kind>) for a run-time kind.
template <typename F>
AUVMAP_KERNEL_INLINE void WithKind(int kind, F&& f) {
  if (kind > 0)
    f(std::integral_constant<int, 1>{});
  else if (kind < 0)
    f(std::integral_constant<int, -1>{});
  else
    f(std::integral_constant<int, 0>{});
}

template <int kKind>
void FluxRowOf(int n, const double* c, const double* a, const double* b, std::ptrdiff_t s, double* out0,
               double* out1) {
  ForRow(n, [=](auto tail, int t, M m) __attribute__((always_inline)) {
    constexpr bool kTail = decltype(tail)::value;
    const Faces f = FacesOf<kTail>(c + t, m);
    Store<kTail>(out0 + t, FluxAt<kKind, kTail>(f, a + t, Load<kTail>(a + t, m), s, m), m);
    Store<kTail>(out1 + t, FluxAt<kKind, kTail>(f, b + t, Load<kTail>(b + t, m), s, m), m);
  });
}

void FluxRowAvx512(int kind, int n, const double* c, const double* q0, const double* q1, std::ptrdiff_t base,
                   std::ptrdiff_t s, double* out0, double* out1) {
  WithKind(kind, [&](auto row_kind) {
    FluxRowOf<decltype(row_kind)::value>(n, c, q0 + base - s, q1 + base - s, s, out0, out1);
  });
}

// CombineRowOf in field_map.cpp with the faces above the row computed in
// the loop, both tracers sharing the faces. Every pointer is copied into a
// local first: the intrinsics' stores may alias anything in memory, the
// WideRow included, and would make the loop reread it.
template <bool kVertical, int kYKind, int kZKind>
void RowBoth(const WideRow& r) {
  const int n = r.n;
  const double* const q0 = r.q[0];
  const double* const q1 = r.q[1];
  const std::ptrdiff_t sy = r.sy, sz = r.sz;
  const double* const cx = r.cx;
  const double* const cyl = r.cy_lo;
  const double* const cyh = r.cy_hi;
  const double* const czl = r.cz_lo;
  const double* const czh = r.cz_hi;
  const double* const fx0 = r.fx[0];
  const double* const fx1 = r.fx[1];
  double* const fy0 = r.fy[0];
  double* const fy1 = r.fy[1];
  double* const fz0 = r.fz[0];
  double* const fz1 = r.fz[1];
  double* const o0 = r.out[0];
  double* const o1 = r.out[1];
  const bool noise = r.growth > 0.0, last = r.last;
  const V growth = _mm512_set1_pd(r.growth), floor = _mm512_set1_pd(r.floor);
  const V smallest = _mm512_set1_pd(kSmallestEstimate);
  const __m512i sign = _mm512_set1_epi64(static_cast<std::int64_t>(0x8000000000000000ull));
  ForRow(n, [=](auto tail, int t, M m) __attribute__((always_inline)) {
    constexpr bool kTail = decltype(tail)::value;
    const Faces fy = FacesOf<kTail>(cyh + t, m);
    V div = Add(Sub(Load<kTail>(cx + t + 1, m), Load<kTail>(cx + t, m)), Sub(fy.c, Load<kTail>(cyl + t, m)));
    const V a = Load<kTail>(q0 + t, m), b = Load<kTail>(q1 + t, m);
    const V fya = FluxAt<kYKind, kTail>(fy, q0 + t, a, sy, m);
    const V fyb = FluxAt<kYKind, kTail>(fy, q1 + t, b, sy, m);
    V da = Sub(Sub(a, Sub(Load<kTail>(fx0 + t + 1, m), Load<kTail>(fx0 + t, m))), Sub(fya, Load<kTail>(fy0 + t, m)));
    V db = Sub(Sub(b, Sub(Load<kTail>(fx1 + t + 1, m), Load<kTail>(fx1 + t, m))), Sub(fyb, Load<kTail>(fy1 + t, m)));
    Store<kTail>(fy0 + t, fya, m);
    Store<kTail>(fy1 + t, fyb, m);
    if constexpr (kVertical) {
      const Faces fz = FacesOf<kTail>(czh + t, m);
      div = Add(div, Sub(fz.c, Load<kTail>(czl + t, m)));
      const V fza = FluxAt<kZKind, kTail>(fz, q0 + t, a, sz, m);
      const V fzb = FluxAt<kZKind, kTail>(fz, q1 + t, b, sz, m);
      da = Sub(da, Sub(fza, Load<kTail>(fz0 + t, m)));
      db = Sub(db, Sub(fzb, Load<kTail>(fz1 + t, m)));
      Store<kTail>(fz0 + t, fza, m);
      Store<kTail>(fz1 + t, fzb, m);
    }
    V info = Add(da, Mul(a, div)), y = Add(db, Mul(b, div));
    if (noise) {
      // NoiseRow in field_map.cpp.
      const V g = Add(_mm512_set1_pd(1.0), Mul(growth, info));
      const V inv = _mm512_div_pd(_mm512_set1_pd(1.0), Mul(info, g));
      const V keep_factor = Mul(info, inv);
      const V next = Mul(info, keep_factor);
      const V floor_factor = Mul(floor, Mul(g, inv));
      const M keep = _mm512_cmp_pd_mask(next, floor, _CMP_GE_OQ);
      y = Mul(y, _mm512_mask_blend_pd(keep, floor_factor, keep_factor));
      info = _mm512_mask_blend_pd(keep, floor, next);
    }
    if (last) {
      // FlushRow in field_map.cpp.
      const M tiny = _mm512_cmp_pd_mask(Real(_mm512_andnot_si512(sign, Bits(y))), smallest, _CMP_LT_OQ);
      y = _mm512_mask_blend_pd(tiny, y, _mm512_setzero_pd());
    }
    Store<kTail>(o0 + t, info, m);
    Store<kTail>(o1 + t, y, m);
  });
}

template <bool kVertical>
void RowAvx512(const WideRow& r) {
  WithKind(r.y_kind, [&](auto y_kind) {
    WithKind(kVertical ? r.z_kind : 1, [&](auto z_kind_c) {
      RowBoth<kVertical, decltype(y_kind)::value, decltype(z_kind_c)::value>(r);
    });
  });
}

}  // namespace

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

bool WideKernelsAvailable() {
  static const bool available = __builtin_cpu_supports("avx512f");
  return available;
}

void WideFluxRow(int kind, int n, const double* c, const double* q0, const double* q1, std::ptrdiff_t base,
                 std::ptrdiff_t s, double* out0, double* out1) {
  FluxRowAvx512(kind, n, c, q0, q1, base, s, out0, out1);
}

void WideRowUpdate(const WideRow& r, bool vertical) {
  if (vertical)
    RowAvx512<true>(r);
  else
    RowAvx512<false>(r);
}

#else

// Never called: the transport asks WideKernelsAvailable() first.
bool WideKernelsAvailable() { return false; }
void WideFluxRow(int, int, const double*, const double*, const double*, std::ptrdiff_t, std::ptrdiff_t, double*,
                 double*) {
  std::abort();
}
void WideRowUpdate(const WideRow&, bool) { std::abort(); }

#endif

}  // namespace auvmap::internal
