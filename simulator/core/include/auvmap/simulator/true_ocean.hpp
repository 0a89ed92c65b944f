#pragma once
/// \file
/// TrueOcean: the simulated truth of the mapped variable.
///
/// The field Theta(p, t) lives on the truth grid, the map grid refined
/// `refine` times per axis (cell values at cell centres), starts from the
/// scenario's initial field and obeys
///
///     dTheta/dt + u . grad(Theta) = kappa laplace(Theta)
///
/// in the scenario's flow u, stepped on the truth's own time step
/// (field.time_step_s) independently of any agent's map:
///
/// - advection: semi-Lagrangian. Each cell centre x is traced back over dt
///   with the midpoint rule, X = x - dt u(x - dt/2 u(x, t + dt), t + dt/2),
///   and Theta is read at X by tricubic Catmull-Rom interpolation, limited
///   to the range of the 8 surrounding values so no new extrema appear
///   (an axis the flow never moves along is read at the cell itself). A
///   departure point outside the grid reads the initial field there: water
///   entering the domain is ambient water. For a steady flow the stencils are
///   computed once per step length.
/// - diffusion: explicit central differences with no flux through the
///   grid's faces, sub-stepped to a diffusion number <= 0.5.
///
/// The scheme differs from the agents' (finite-volume, information form)
/// and runs on a finer grid, so a map is never judged against its own
/// discretisation. It does not conserve the total exactly (the limiter and
/// the interpolation do not); the truth only has to be smooth and honest.
///
/// Thread safety: none.

#include <cstdint>
#include <memory>
#include <vector>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/grid3.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::simulator {

class TrueOcean {
 public:
  /// \pre the flow outlives the ocean. \throws InputError when the truth
  /// grid would exceed 50,000,000 cells.
  TrueOcean(const Grid3& map_grid, const TrueFieldConfig& field, const FlowField& flow, double t0_s = 0.0);

  const Grid3& grid() const { return grid_; }  ///< the truth grid
  int refine() const { return refine_; }
  double t() const { return t_; }

  /// Steps the field to t_end_s (steps of field.time_step_s, the last one
  /// shorter when needed). \pre t_end_s >= t().
  void Advance(double t_end_s);

  /// Theta at p_W: trilinear between truth-cell centres; the initial field
  /// outside the grid.
  double Sample(const Vector3& p_W) const;
  /// Theta of one truth cell.
  double Value(std::size_t cell) const { return q_[cell]; }
  /// The field on the map grid: the mean of the refine^3 truth cells in
  /// each map cell, in the map grid's cell order.
  std::vector<double> OnMapGrid() const;
  /// Sum of the truth cells' values times their volume.
  double Total() const;

 private:
  struct Stencil {
    std::int32_t index[3][4];  // per axis: clamped node indices
    double weight[3][4];
  };
  void BuildStencils(double dt_s);
  void AdvectStep();
  void Diffuse(double dt_s);

  Grid3 map_grid_;
  Grid3 grid_;
  TrueFieldConfig field_;
  const FlowField& flow_;
  int refine_ = 1;
  double t_ = 0.0;
  std::vector<double> q_, next_;
  std::vector<Stencil> stencils_;
  std::vector<double> ambient_;  // per cell: NaN, or the value of an inflow departure
  int taps_[3] = {4, 4, 4};      // 1 on an axis the flow does not move along
  double stencil_dt_ = -1.0;
  double stencil_t_ = -1.0;
};

}  // namespace auvmap::simulator
