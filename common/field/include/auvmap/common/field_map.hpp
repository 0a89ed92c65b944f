#pragma once
/// \file
/// FieldMap: the grid Kalman filter of one ocean variable (PAPER.md eq. 1-5).
///
/// Per cell r the map holds an estimate Theta(r) and its variance B(r).
/// Cells are treated as independent (a diagonal covariance), as in the paper.
///
/// Measurement update (eq. 4-5, with the corrected sign of eq. 5). A
/// measurement z with noise variance R taken at an uncertain position eta
/// updates every cell r with the probability P(eta = r) of PositionMass:
///
///     Theta(r) += P(r) * (z - Theta(r)) / (1 + R / B(r))
///     B(r)     -= P(r) * B(r)^2 / (B(r) + R)
///
/// This is the expected posterior of the mixture "with probability P the
/// sample was taken in r": each cell's innovation is z - Theta(r). It is not
/// commutative when P < 1, so UpdateBatch applies measurements in the
/// canonical order (t, origin, seq), and the map is the same whatever order
/// they arrived in.
///
/// Prediction (eq. 1). The map is carried with the known flow in information
/// form: the information I = 1/B and the information-weighted estimate
/// y = Theta / B are transported as conserved tracers with a finite-volume,
/// flux-form scheme (upwind-biased, with Koren's limiter: third order where
/// the field is smooth, monotone at fronts), sub-stepped to a Courant number
/// <= max_courant, plus explicit diffusion at `diffusivity_m2_s`, then the
/// process noise grows each variance by process_noise * dt (never above the
/// prior variance). Where the flow itself is uncertain (a forecast, not
/// the truth: flow_uncertainty_m_s = sigma_u > 0), each cell's variance
/// also grows with the displacement a horizontal velocity error of RMS
/// sigma_u (over both horizontal components) makes of a field of
/// horizontal gradient |grad_h Theta|. That displacement is Taylor's
/// (1921): an error persisting for tau = flow_error_time_s moves water
/// known for a time a by a variance sigma_u^2 a^2 while a << tau (a
/// frozen error), 2 sigma_u^2 tau a once a >> tau; so a cell whose
/// knowledge is a old gains
///
///     |grad_h Theta|^2 sigma_u^2 tau (1 - exp(-a / tau))  per second
///
/// (half the displacement lies along the gradient), integrated exactly
/// over the step. The age a of a cell's knowledge is its own: it grows
/// with time, is carried with the flow (semi-Lagrangian, back along the
/// cell's mean face velocity, trilinear between cells; water entering the
/// grid is new), and a measurement makes it the information-weighted mean
/// age of what the cell knew above the prior and of the new sample (age
/// 0). The gradient is the estimate's difference across the span the
/// water may have come from, one RMS displacement along each axis either
/// side of the cell (at least one cell; fewer at a wall or before land):
/// so it saturates as the error does, where the displacement outgrows the
/// field's features; applied after the transport. The water that came in
/// brings its own variance too: a quarter of the variance's curvature over
/// the same span (mirrored at a wall) adds to |grad_h Theta|^2, never below
/// zero, which at an edge of knowledge follows the share of water a
/// Gaussian displacement brings from beyond it. What the error takes is
/// knowledge above the prior: the estimate's departure from the prior mean
/// shrinks with the information above the prior's.
/// Why information form: knowledge moves with the water. In an
/// incompressible flow with closed boundaries the scheme conserves total
/// information to rounding, while interpolating B itself smears the few known
/// cells into the many unknown ones (PAPER.md, Pitfalls). The approximation
/// is optimistic at fronts: a cell that receives half of a known neighbour's
/// information counts as half known, with that neighbour's estimate; the
/// limiter keeps such fronts about two cells wide. Inflow through the grid's
/// boundary brings the prior (unknown water). Where the sampled flow has a
/// discrete divergence the scheme subtracts q * div so a uniform state stays
/// uniform. The variance stays positive and finite by construction. Values
/// of y below 2^-960 (about 1e-289) become zero, so water the prior flushed
/// in never leaves subnormal numbers behind (which are slow to compute).
///
/// Land (SetLand): cells that are no water, where the ocean-model file has
/// none. They stay at the prior, receive no measurement (a position's mass
/// on land is given to its water cells in proportion; none in water: the
/// measurement is refused, kOnLand), are reset to the prior after each
/// prediction, and count in no metric (RegionInformation, MeanVariance and
/// WaterCells are over water).
///
/// Thread safety: none; one map per thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "auvmap/common/aligned.hpp"
#include "auvmap/common/face_velocities.hpp"
#include "auvmap/common/frames.hpp"
#include "auvmap/common/grid3.hpp"
#include "auvmap/common/position_mass.hpp"

namespace auvmap {

/// The transport's row kernels: AVX-512 ones where the CPU has them or the
/// portable ones. Both give the same map bit for bit.
enum class TransportKernels { kPortable, kWide };
/// Whether this build and this CPU can run the wide kernels.
bool WideTransportKernelsAvailable();

/// How one map runs its transport on this machine. Every setting gives the
/// same map bit for bit; the settings exist for speed and so that tests and
/// benchmarks can compare. A scenario file does not set them: the I/O
/// library's LoadScenario fills l2_cache_bytes from the host.
struct TransportTuning {
  /// kWide runs the wide kernels where the CPU has them, else the portable.
  TransportKernels kernels = TransportKernels::kWide;
  /// Rows per slab in which the transport goes through a grid with vertical
  /// motion; 0 sizes the slab so its planes fit in half of l2_cache_bytes.
  int slab_rows = 0;
  /// The core's L2 cache, bytes (the default: the smallest of current
  /// vehicle-class cores).
  std::size_t l2_cache_bytes = std::size_t{512} << 10;
};

struct FieldMapConfig {
  double prior_mean = 0.0;         ///< Theta of an unknown cell, field units
  double prior_variance = 100.0;   ///< B of an unknown cell ("unknown" map), units^2
  double process_noise = 0.0;      ///< variance growth per second, units^2/s
  double diffusivity_m2_s = 0.0;   ///< diffusion of the carried map, m^2/s
  double max_courant = 0.5;        ///< sub-step bound (sum over axes of |u| dt / h)
  /// The stated 1-sigma error of the flow the map is carried with, m/s
  /// (0: the flow is known); see the file comment.
  double flow_uncertainty_m_s = 0.0;
  /// How long a flow error goes on displacing the same water, s (its
  /// Lagrangian time); 0: the time it takes to move the water one cell (the
  /// smaller horizontal spacing over flow_uncertainty_m_s).
  double flow_error_time_s = 0.0;
  PositionMassOptions position_mass;
  TransportTuning transport;

  /// \throws InputError naming the field, value and rule.
  void ValidateOrThrow(const std::string& prefix = "map") const;
};

/// One measurement with its uncertain position (the core type behind the
/// `Measurement` message).
struct PointMeasurement {
  std::uint16_t origin = 0;
  std::uint64_t seq = 0;
  double t_s = 0.0;
  Vector3 p_W = Vector3::Zero();        ///< estimated position, NED, m
  Matrix3 p_cov = Matrix3::Identity();  ///< its covariance, m^2
  double value = 0.0;                   ///< z, field units
  double noise_variance = 1.0;          ///< R, units^2
  /// The origin's Ed25519 signature (signing.hpp), passed on unchanged by
  /// relays; all zero when unsigned. The map does not read it.
  std::array<std::uint8_t, 64> signature{};
  /// Decoded from a quantised acoustic batch (common/acoustic): held until
  /// the exact measurement arrives, which replaces it. The map does not
  /// read it.
  bool quantised = false;
};

/// Whether m carries a signature (any byte not zero).
inline bool IsSigned(const PointMeasurement& m) {
  for (std::uint8_t b : m.signature)
    if (b != 0) return true;
  return false;
}

/// The canonical order of measurements: time, then origin, then seq.
bool CanonicalBefore(const PointMeasurement& a, const PointMeasurement& b);

enum class UpdateStatus { kApplied, kRejected };

enum class RejectReason {
  kNone,
  kNotFinite,
  kBadNoiseVariance,
  kOutsideGrid,
  kBadCovariance,
  kNoMassInside,
  kOnLand,
};

const char* ToString(RejectReason r);

/// What an update did, as data (the caller decides what to log).
struct UpdateResult {
  UpdateStatus status = UpdateStatus::kApplied;
  RejectReason reason = RejectReason::kNone;
  std::string message;          ///< empty when applied
  std::size_t cells_touched = 0;
  double predicted_value = 0.0;  ///< sum_r P(r) Theta(r) before the update
  bool ok() const { return status == UpdateStatus::kApplied; }
};

/// What a prediction did.
struct PredictResult {
  int substeps = 0;
  double courant = 0.0;  ///< per sub-step
};

/// The flow of one prediction step, prepared once: every face's Courant
/// number u dt / h per sub-step and the number of sub-steps (bounded by the
/// map's max_courant and, with diffusion, by a diffusion number of 0.5).
/// For a steady flow build it once and pass it to every Predict: building it
/// reads every face and allocates three Courant arrays, which costs several
/// transport sub-steps.
class FlowStep {
 public:
  /// \pre faces on the map's grid, dt_s >= 0 and finite; config valid.
  FlowStep(const FaceVelocities& faces, double dt_s, const FieldMapConfig& config);

  const Grid3& grid() const { return grid_; }
  double dt_s() const { return dt_s_; }
  int substeps() const { return substeps_; }
  double courant() const { return courant_; }  ///< largest per sub-step

 private:
  friend class FieldMap;
  void CellShifts(const FaceVelocities& faces, double dt_s);
  Grid3 grid_;
  double dt_s_ = 0.0;
  int substeps_ = 0;
  double courant_ = 0.0;
  double diffusivity_m2_s_ = 0.0;
  double max_courant_ = 0.0;
  bool moves_[3] = {false, false, false};  // any non-zero face velocity per axis
  // An axis whose Courant numbers are the same in every layer (the extruded
  // cavity, a uniform current) keeps one layer of them, so they stay in
  // cache instead of streaming past with the map; an axis without motion
  // keeps none.
  bool layered_[3] = {true, true, true};
  // Per sub-step, in FaceVelocities' order, each row of faces (along x)
  // padded with zeros to whole cache lines, as the map's rows.
  AlignedVector<double> cx_, cy_, cz_;
  // With a flow uncertainty: per cell, in cell order, the displacement
  // over the whole step in cells along each axis by the mean of its two
  // faces' velocities (where the age of its knowledge comes from).
  std::vector<float> cell_shift_;
  // Per row of faces in those arrays (a row runs along x): +1 when every
  // face flows toward +axis (c >= 0), -1 when every face flows toward
  // -axis, 0 for both; the wide kernels choose their loop by it.
  std::vector<signed char> kx_, ky_, kz_;
};

class FieldMap {
 public:
  /// \throws InputError when the config is invalid.
  FieldMap(const Grid3& grid, const FieldMapConfig& config);

  const Grid3& grid() const { return grid_; }
  const FieldMapConfig& config() const { return config_; }
  /// The kernels the transport runs: config().transport.kernels where this
  /// CPU has them, else kPortable.
  TransportKernels kernels() const {
    return config_.transport.kernels == TransportKernels::kWide && WideTransportKernelsAvailable()
               ? TransportKernels::kWide
               : TransportKernels::kPortable;
  }

  double Estimate(std::size_t cell) const { return y_[Slot(cell)] / info_[Slot(cell)]; }
  double Variance(std::size_t cell) const { return 1.0 / info_[Slot(cell)]; }
  double Information(std::size_t cell) const { return info_[Slot(cell)]; }
  /// The age of a cell's knowledge, s (tracked with a flow uncertainty
  /// only, else 0; see the file comment).
  double KnowledgeAge(std::size_t cell) const { return age_.empty() ? 0.0 : age_[Slot(cell)]; }

  /// Marks land: land[cell] != 0 (one per cell, in the grid's order); an
  /// empty vector, no land. Land cells go to the prior.
  /// \pre land.empty() or land.size() == grid().size().
  void SetLand(const std::vector<std::uint8_t>& land);
  bool IsLand(std::size_t cell) const { return !land_.empty() && land_[cell] != 0; }
  /// Cells of water (all without land).
  std::size_t WaterCells() const { return grid_.size() - land_cells_.size(); }

  /// Sets one cell (tests, initial conditions). \throws InputError when the
  /// variance is not finite and > 0 or the estimate is not finite.
  void SetCell(std::size_t cell, double estimate, double variance);

  /// Applies one measurement (eq. 4-5). A measurement whose numbers are not
  /// finite, whose noise variance is not > 0, whose position is outside the
  /// grid or whose covariance is not symmetric positive definite is rejected
  /// with a reason; the map is then unchanged.
  UpdateResult Update(const PointMeasurement& m);

  /// Applies measurements in the canonical order (t, origin, seq). Returns
  /// one result per input, in the input's order.
  std::vector<UpdateResult> UpdateBatch(const std::vector<PointMeasurement>& batch);

  /// Carries the map over dt_s with the flow (eq. 1); see the file comment.
  /// \pre faces.grid == grid(), dt_s >= 0 and finite.
  PredictResult Predict(const FaceVelocities& faces, double dt_s);
  /// The same with a prepared step (no per-call pass over the faces).
  /// \pre step built on grid() with this map's config.
  PredictResult Predict(const FlowStep& step);

  /// The estimate and information of every cell, without the scratch
  /// buffers: what a checkpoint needs.
  struct State {
    std::vector<double> info, y;
    std::vector<double> age;  ///< with a flow uncertainty only
  };
  State SaveState() const;
  /// The same into `into`, reusing its buffers (no allocation once sized).
  void SaveState(State& into) const;
  /// \pre the state was saved from a map on the same grid.
  void RestoreState(const State& s);

  /// Region information (eq. 12) as a metric: sum over cells of
  /// min(1/B, 1/r_ref). Best attainable: size() / r_ref.
  double RegionInformation(double r_ref) const;
  double MeanVariance() const;

  /// A 64-bit digest of the estimates and variances (FNV-1a over each value
  /// rounded to 40 mantissa bits, in cell order): equal for maps built from
  /// the same inputs on any machine, and robust to last-bit rounding.
  std::uint64_t Checksum() const;

 private:
  // One transport sub-step; the last one also applies `growth` (q dt of
  // the process noise) so the map is read and written once per sub-step.
  void Transport(const FlowStep& step, double growth);
  // The knowledge's age carried with the step's flow (see the file comment).
  void CarryAge(const FlowStep& step);
  // The variance a flow uncertainty adds over dt_s, and the age's growth
  // (see the file comment).
  void FlowUncertaintyNoise(double dt_s);
  // Land cells back to the prior.
  void ResetLand();
  // Drops land cells from masses_, giving their mass to the water cells in
  // proportion; false when (almost) all of it is on land.
  bool WaterMassOnly();
  // Where a cell's values are kept: each row of nx cells is padded to whole
  // cache lines (stride_, LinedDoubles), so every row's vectors load
  // without splitting lines. The pads hold the prior and are never used.
  std::size_t Slot(std::size_t cell) const { return stride_ == nx_ ? cell : cell + cell / nx_ * (stride_ - nx_); }
  // Calls f(cell, slot) with the first cell of every row, in order, and
  // where it is kept.
  template <typename F>
  void ForEachRow(F&& f) const {
    for (std::size_t cell = 0, slot = 0; cell < grid_.size(); cell += nx_, slot += stride_) f(cell, slot);
  }

  Grid3 grid_;
  FieldMapConfig config_;
  std::size_t nx_ = 1, stride_ = 1;  // cells per row, and slots
  AlignedVector<double> info_;  // I = 1/B
  AlignedVector<double> y_;     // y = Theta / B
  // The transport updates the map in place: each row's new values wait in
  // this ring (per tracer) until no later row reads the row's old values,
  // then the rows a later slab reads (see Transport).
  AlignedVector<double> ring_;
  AlignedVector<double> scratch_;  // face fluxes of one row and two planes
  PositionMass mass_;
  std::vector<CellMass> masses_;
  // With a flow uncertainty: the age of each cell's knowledge, s, kept as
  // info_ is.
  std::vector<double> age_;
  std::vector<double> scratch_theta_, scratch_var_, scratch_age_;  // FlowUncertaintyNoise's, CarryAge's
  std::vector<std::uint8_t> land_;       // empty: no land
  std::vector<std::size_t> land_cells_;  // the land cells, in order
};

}  // namespace auvmap
