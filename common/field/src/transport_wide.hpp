// The transport's row kernels written for AVX-512 (internal to the
// library). They compute exactly what the portable kernels in
// field_map.cpp compute, operation for operation and in the same order, so
// the map is bit for bit the same whichever kernels run; they only do it
// with fewer instructions: the upwind direction is chosen per vector of 8
// faces (one branch where the flow goes one way, a blend only where it
// turns), the limiter's sign handling is done on the sign bits, and the y
// and z face fluxes of a row are computed in the same loop that combines
// them into the cells.
#pragma once

#include <cstddef>

namespace auvmap::internal {

// The smallest information-weighted estimate y the transport keeps; smaller
// magnitudes become zero. With a zero prior mean, water the prior flushes
// in leaves upwind tails that decay toward zero and would end subnormal,
// which x86 cores compute about a hundred times slower (a 3D current whose
// box had been flushed ran 2.4 times slower). 2^-960 is about 1e-289: the
// estimate it stands for, y / I, is zero in any unit, and the arithmetic on
// values at least this large stays in the normal range.
inline constexpr double kSmallestEstimate = 0x1p-960;

// Whether this build has the wide kernels and this CPU can run them.
bool WideKernelsAvailable();

// Fluxes (c times Koren's face value) of both tracers through n faces in a
// row: face t lies between cells base + t - s and base + t of q0 and q1, the
// cells base + t - 2 s and base + t + s existing too. kind: +1 when every
// c >= 0, -1 when every c < 0, else 0 (FlowStep keeps it per row of faces).
void WideFluxRow(int kind, int n, const double* c, const double* q0, const double* q1, std::ptrdiff_t base,
                 std::ptrdiff_t s, double* out0, double* out1);

// The kind of a row of faces whose fluxes the caller computed (the faces
// next to the grid's boundary, where EdgeFlux's rules apply).
inline constexpr int kGivenFaces = 2;

// One row of n cells, with y motion. fy and fz hold the fluxes of the
// faces on the row's lower side (y, and z with vertical motion); the kernel
// computes those of the faces on its upper side (or takes them from
// fy_given and fz_given where their kind is kGivenFaces), combines both
// with the row's x fluxes into the finite-volume update of both tracers
// (out), and leaves the upper faces' fluxes in fy and fz for the next row
// and plane. Faces it computes are interior: two rows or planes on either
// side exist.
struct WideRow {
  int n = 0;
  const double* q[2] = {nullptr, nullptr};  // the row's first cell per tracer
  std::ptrdiff_t sy = 0, sz = 0;            // strides to the next row and plane
  const double* cx = nullptr;               // n + 1 x faces
  const double* cy_lo = nullptr;
  const double* cy_hi = nullptr;
  const double* cz_lo = nullptr;  // vertical only
  const double* cz_hi = nullptr;  // vertical only
  const double* fx[2] = {nullptr, nullptr};
  double* fy[2] = {nullptr, nullptr};
  double* fz[2] = {nullptr, nullptr};  // vertical only
  const double* fy_given[2] = {nullptr, nullptr};
  const double* fz_given[2] = {nullptr, nullptr};
  double* out[2] = {nullptr, nullptr};
  // Of the faces above and below, as WideFluxRow's kind, or kGivenFaces.
  int y_kind = 0, z_kind = 0;
  // The x faces' kind: +1 or -1 for the kernel to compute the x faces
  // 1 .. n itself (n >= 4, a cell before the row and 8 after it readable;
  // fx then holds only face 0's flux and qb the values of inflowing water), or
  // kGivenFaces: fx holds all n + 1 fluxes.
  int x_kind = 0;
  double qb[2] = {0.0, 0.0};
  // Process noise applied to the updated row when growth > 0 (NoiseRow in
  // field_map.cpp: information never below floor).
  double growth = 0.0, floor = 0.0;
  // Whether nothing follows (no diffusion): then the kernel also sets the
  // y of magnitude below kSmallestEstimate to zero (FlushRow).
  bool last = false;
  // Rows of n to prefetch over the loop (those the next rows will need).
  const double* ahead[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
};
void WideRowUpdate(const WideRow& r, bool vertical);

}  // namespace auvmap::internal
