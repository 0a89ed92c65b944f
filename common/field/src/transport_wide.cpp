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

#include <algorithm>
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

// The sign bit of every lane.
AUVMAP_KERNEL_INLINE __m512i SignBits() { return _mm512_set1_epi64(static_cast<std::int64_t>(0x8000000000000000ull)); }

// The portable HalfSlope, lane by lane: with s the sign of dp,
// max(0, min(min(dm s, |dp|), (dm s + 2 |dp|) / 6)) s. Multiplying by
// s = +-1 is exact, so it is done on the sign bit: dm s is dm with dp's sign
// bit xor-ed in, and the result (never negative) takes dp's sign bit.
// vminpd(a, b) is a < b ? a : b and vmaxpd(m, 0) is m > 0 ? m : 0, the
// portable code's selects.
AUVMAP_KERNEL_INLINE V HalfSlope(V dm, V dp) {
  const __m512i sign = SignBits();
  const V a = Real(_mm512_ternarylogic_epi64(Bits(dm), Bits(dp), sign, 0x78));  // dm ^ (dp & sign)
  const V b = Real(_mm512_andnot_si512(sign, Bits(dp)));
  V m = _mm512_min_pd(a, b);
  // a + 2 b in one rounding, as the portable a + 2.0 * b: 2 b is exact (b
  // below 2^1023, as any difference of the map's values).
  const V t = Mul(_mm512_fmadd_pd(b, _mm512_set1_pd(2.0), a), _mm512_set1_pd(1.0 / 6.0));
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

AUVMAP_KERNEL_INLINE Faces FacesOf(V c) {
  Faces f;
  f.c = c;
  const __m512i sign = SignBits();
  f.k = Sub(_mm512_set1_pd(1.0), Real(_mm512_andnot_si512(sign, Bits(f.c))));
  f.pos = _mm512_cmp_pd_mask(f.c, _mm512_setzero_pd(), _CMP_GE_OQ);  // c >= 0
  return f;
}
template <bool kTail>
AUVMAP_KERNEL_INLINE Faces FacesOf(const double* c, M m) {
  return FacesOf(Load<kTail>(c, m));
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

// Flux<kKind> (kKind +1 or -1) with the upwind-side difference dm taken as
// zero outside keep_dm and the downwind-side difference dp outside keep_dp:
// EdgeFlux's value where a far or the downwind cell is missing.
template <int kKind>
AUVMAP_KERNEL_INLINE V EdgeAwareFlux(const Faces& f, V lo2, V lo1, V hi1, V hi2, M keep_dm, M keep_dp) {
  static_assert(kKind == 1 || kKind == -1);
  if constexpr (kKind > 0)
    return Mul(f.c, Add(lo1, Mul(f.k, HalfSlope(_mm512_maskz_sub_pd(keep_dm, lo1, lo2), _mm512_maskz_sub_pd(keep_dp, hi1, lo1)))));
  else
    return Mul(f.c, Add(hi1, Mul(f.k, HalfSlope(_mm512_maskz_sub_pd(keep_dm, hi1, hi2), _mm512_maskz_sub_pd(keep_dp, lo1, hi1)))));
}

// The fluxes through 8 faces whose lower cell lo1 is at p (its value
// already loaded); s is the axis stride.
template <int kKind, bool kTail>
AUVMAP_KERNEL_INLINE V FluxAt(const Faces& f, const double* p, V lo1, std::ptrdiff_t s, M m) {
  return Flux<kKind>(f, Load<kTail>(p - s, m), lo1, Load<kTail>(p + s, m), Load<kTail>(p + 2 * s, m));
}

// The fluxes through the faces above (along s) the 8 cells at p: taken
// from given + t where the faces' kind is kGivenFaces, else FluxAt's.
template <int kKind, bool kTail>
AUVMAP_KERNEL_INLINE V UpperFlux(const Faces& f, const double* p, V lo1, std::ptrdiff_t s, const double* given, int t,
                                 M m) {
  if constexpr (kKind == kGivenFaces)
    return Load<kTail>(given + t, m);
  else
    return FluxAt<kKind, kTail>(f, p, lo1, s, m);
}

AUVMAP_KERNEL_INLINE M TailMask(int left) { return static_cast<M>((1u << left) - 1u); }
// The lanes i < k of a vector, for any k.
AUVMAP_KERNEL_INLINE M Lanes(int k) { return static_cast<M>((1u << std::clamp(k, 0, 8)) - 1u); }

// Runs body<false>(t, all) over the full vectors of a row of n and
// body<true>(t, mask) over its partial last one.
template <typename Body>
AUVMAP_KERNEL_INLINE void ForRow(int n, Body&& body) {
  int t = 0;
  for (; t + 8 <= n; t += 8) body(std::false_type{}, t, M{kFull});
  if (t < n) body(std::true_type{}, t, TailMask(n - t));
}

// Calls f(std::integral_constant<int, kind>) for a run-time kind: +1, -1,
// or kOther for anything else (0, a row flowing both ways).
template <int kOther = 0, typename F>
AUVMAP_KERNEL_INLINE void WithKind(int kind, F&& f) {
  if (kind > 0)
    f(std::integral_constant<int, 1>{});
  else if (kind < 0)
    f(std::integral_constant<int, -1>{});
  else
    f(std::integral_constant<int, kOther>{});
}

// WithKind for a row of faces whose fluxes may be given (kGivenFaces).
template <int kOther = 0, typename F>
AUVMAP_KERNEL_INLINE void WithFaceKind(int kind, F&& f) {
  if (kind == kGivenFaces)
    f(std::integral_constant<int, kGivenFaces>{});
  else
    WithKind<kOther>(kind, f);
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
// the loop (unless their kind is kGivenFaces), both tracers sharing the
// faces. Every pointer is copied into a local first: the intrinsics' stores
// may alias anything in memory, the WideRow included, and would make the
// loop reread it.
//
// Unless kXKind is kGivenFaces the x faces are computed here too: the
// vector of cells t .. t + 7 computes its upper faces t + 1 .. t + 8 (the x
// fluxes FluxRow would give), and its lower ones are the previous vector's
// shifted by a lane; face 0's flux is given in fx[0], faces 1, n - 1 and n
// are boundary faces computed as EdgeFlux does. Loads reach from one cell
// before the row to 8 after it (the last vector's loads are whole ones),
// cells of the rows before and after that the caller makes sure exist (it
// computes the x faces of the grid's first and last rows); the row has at
// least 4 cells.
template <bool kVertical, int kXKind, int kYKind, int kZKind>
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
  const double* const gy0 = r.fy_given[0];
  const double* const gy1 = r.fy_given[1];
  const double* const gz0 = r.fz_given[0];
  const double* const gz1 = r.fz_given[1];
  double* const o0 = r.out[0];
  double* const o1 = r.out[1];
  const bool noise = r.growth > 0.0, last = r.last;
  const V growth = _mm512_set1_pd(r.growth), floor = _mm512_set1_pd(r.floor);
  const V smallest = _mm512_set1_pd(kSmallestEstimate);
  const __m512i sign = SignBits();
  // The x fluxes through the faces below the previous vector's cells, face
  // 0's in the last lane to begin with.
  V x_prev0 = _mm512_set1_pd(fx0[0]), x_prev1 = _mm512_set1_pd(fx1[0]);
  const double qb0 = r.qb[0], qb1 = r.qb[1];
  const double* const ahead0 = r.ahead[0];
  const double* const ahead1 = r.ahead[1];
  const double* const ahead2 = r.ahead[2];
  const double* const ahead3 = r.ahead[3];
  const double* const ahead4 = r.ahead[4];
  // Process noise, flush and store of the updated cells at..at + 7 (lanes
  // m; kTail as in Store). The loop applies them one vector late: the
  // division's long chain of one vector then overlaps the face fluxes of
  // the next, where in the same iteration it left the core waiting on it
  // (6% of the 3D current's step).
  auto finish = [=](auto tail, V info, V y, int at, M m) __attribute__((always_inline)) {
    constexpr bool kTail = decltype(tail)::value;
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
    Store<kTail>(o0 + at, info, m);
    Store<kTail>(o1 + at, y, m);
  };
  V pend_info = _mm512_setzero_pd(), pend_y = _mm512_setzero_pd();  // the vector before this one
  ForRow(n, [=, &x_prev0, &x_prev1, &pend_info, &pend_y](auto tail, int t, M m) __attribute__((always_inline)) {
    constexpr bool kTail = decltype(tail)::value;
    _mm_prefetch(reinterpret_cast<const char*>(ahead0 + t), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(ahead1 + t), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(ahead2 + t), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(ahead3 + t), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(ahead4 + t), _MM_HINT_T0);
    const Faces fy = FacesOf<kTail>(cyh + t, m);
    const V cx_hi = Load<kTail>(cx + t + 1, m);
    V div = Add(Sub(cx_hi, Load<kTail>(cx + t, m)), Sub(fy.c, Load<kTail>(cyl + t, m)));
    const V a = Load<kTail>(q0 + t, m), b = Load<kTail>(q1 + t, m);
    V xa_hi, xb_hi, xa_lo, xb_lo;  // the x fluxes above and below the cells
    if constexpr (kXKind == kGivenFaces) {
      (void)x_prev0;  // captured for the other kinds
      (void)x_prev1;
      xa_hi = Load<kTail>(fx0 + t + 1, m);
      xb_hi = Load<kTail>(fx1 + t + 1, m);
      xa_lo = Load<kTail>(fx0 + t, m);
      xb_lo = Load<kTail>(fx1 + t, m);
    } else {
      const Faces fx = FacesOf(cx_hi);
      if (t != 0 && t + 10 <= n) {
        xa_hi = FluxAt<kXKind, false>(fx, q0 + t, a, 1, m);
        xb_hi = FluxAt<kXKind, false>(fx, q1 + t, b, 1, m);
      } else {
        // EdgeFlux on the boundary faces (lane i's face is t + 1 + i): a
        // missing far cell makes the upwind difference zero (face 1 for
        // kXKind = +1, face n - 1 for -1), a missing near one the downwind
        // difference (face n, +1); water flowing in brings the prior (face
        // n, -1). Of the cells past the row only n and n + 1 are used.
        const M at_1 = t == 0 ? M{1} : M{0};
        const M at_n = static_cast<M>(Lanes(n - t) & ~static_cast<unsigned>(Lanes(n - t - 1)));
        const M at_n_1 = static_cast<M>(Lanes(n - t - 1) & ~static_cast<unsigned>(Lanes(n - t - 2)));
        const M keep_dm = static_cast<M>(~static_cast<unsigned>(kXKind > 0 ? at_1 : at_n_1));
        const M keep_dp = static_cast<M>(kXKind > 0 ? ~static_cast<unsigned>(at_n) : kFull);
        auto edge = [&](const double* q, V lo1, double qb) __attribute__((always_inline)) {
          const V flux = EdgeAwareFlux<kXKind>(fx, Load<false>(q + t - 1, m), lo1, Load<false>(q + t + 1, m),
                                               Load<false>(q + t + 2, m), keep_dm, keep_dp);
          if constexpr (kXKind > 0) return flux;
          return _mm512_mask_blend_pd(at_n, flux, Mul(fx.c, _mm512_set1_pd(qb)));
        };
        xa_hi = edge(q0, a, qb0);
        xb_hi = edge(q1, b, qb1);
      }
      xa_lo = Real(_mm512_alignr_epi64(Bits(xa_hi), Bits(x_prev0), 7));
      xb_lo = Real(_mm512_alignr_epi64(Bits(xb_hi), Bits(x_prev1), 7));
      x_prev0 = xa_hi;
      x_prev1 = xb_hi;
    }
    const V fya = UpperFlux<kYKind, kTail>(fy, q0 + t, a, sy, gy0, t, m);
    const V fyb = UpperFlux<kYKind, kTail>(fy, q1 + t, b, sy, gy1, t, m);
    V da = Sub(Sub(a, Sub(xa_hi, xa_lo)), Sub(fya, Load<kTail>(fy0 + t, m)));
    V db = Sub(Sub(b, Sub(xb_hi, xb_lo)), Sub(fyb, Load<kTail>(fy1 + t, m)));
    Store<kTail>(fy0 + t, fya, m);
    Store<kTail>(fy1 + t, fyb, m);
    if constexpr (kVertical) {
      const Faces fz = FacesOf<kTail>(czh + t, m);
      div = Add(div, Sub(fz.c, Load<kTail>(czl + t, m)));
      const V fza = UpperFlux<kZKind, kTail>(fz, q0 + t, a, sz, gz0, t, m);
      const V fzb = UpperFlux<kZKind, kTail>(fz, q1 + t, b, sz, gz1, t, m);
      da = Sub(da, Sub(fza, Load<kTail>(fz0 + t, m)));
      db = Sub(db, Sub(fzb, Load<kTail>(fz1 + t, m)));
      Store<kTail>(fz0 + t, fza, m);
      Store<kTail>(fz1 + t, fzb, m);
    }
    if (t != 0) finish(std::false_type{}, pend_info, pend_y, t - 8, M{kFull});
    pend_info = Add(da, Mul(a, div));
    pend_y = Add(db, Mul(b, div));
  });
  // The row's last vector, full or partial.
  if (const int at = (n - 1) / 8 * 8; n > 0) finish(std::true_type{}, pend_info, pend_y, at, Lanes(n - at));
}

template <bool kVertical>
void RowAvx512(const WideRow& r) {
  // The kernel computes x faces flowing one way only: any other row's are given.
  WithFaceKind<kGivenFaces>(r.x_kind, [&](auto x) {
    WithFaceKind(r.y_kind, [&](auto y) {
      WithFaceKind(kVertical ? r.z_kind : 1, [&](auto z) {
        RowBoth<kVertical, decltype(x)::value, decltype(y)::value, decltype(z)::value>(r);
      });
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
