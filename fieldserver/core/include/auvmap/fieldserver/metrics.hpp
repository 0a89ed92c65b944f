#pragma once
/// \file
/// The mission's metrics over time, computed from a map (and the truth, in
/// simulation) on the map's grid:
///
/// - information: region information (PAPER.md eq. 12), the sum over cells
///   of min(1/B, 1/r) with r the sensor's noise variance, and its share of
///   the best attainable, cells / r (every cell known to the sensor's
///   accuracy);
/// - mean variance over the cells;
/// - coverage: the share of cells with B <= coverage_factor * r;
/// - RMSE of the estimate against the truth over every cell;
/// - consistency: over the measured cells (B <= measured_fraction * the
///   prior variance) the mean of (estimate - truth)^2 / B. An honest map
///   stays near 1; far above 1 it is overconfident, far below it throws
///   knowledge away.
///
/// Thread safety: none needed (pure functions).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/measurement_log.hpp"

namespace auvmap::fieldserver {

struct MetricsConfig {
  double r_ref = 0.01;             ///< the sensor's noise variance, units^2
  double coverage_factor = 2.0;    ///< covered: B <= factor * r_ref
  double measured_fraction = 0.5;  ///< measured: B <= fraction * prior variance

  /// \throws InputError naming the field, the value and the rule.
  void ValidateOrThrow() const;
};

/// One row of the metrics series.
struct MapMetrics {
  std::uint64_t step = 0;
  double t_s = 0.0;
  double information = 0.0;
  double best_attainable = 0.0;
  double information_share = 0.0;  ///< information / best_attainable
  double mean_variance = 0.0;
  double coverage = 0.0;
  std::uint64_t measured_cells = 0;
  std::optional<double> rmse;         ///< with the truth only
  std::optional<double> consistency;  ///< with the truth and measured cells only
};

/// The metrics of a map at (step, t_s). `truth`, when given, holds one value
/// per cell in the grid's cell order.
/// \throws InputError when the truth's size is not the grid's.
MapMetrics Evaluate(const FieldMap& map, const MetricsConfig& config, std::uint64_t step, double t_s,
                    const std::vector<float>* truth = nullptr);

/// The first time the share reaches `share`, interpolated linearly between
/// the rows that bracket it; nullopt when it never does. Rows in time order.
std::optional<double> TimeToShare(const std::vector<MapMetrics>& series, double share);

/// The same for the share of the prior variance removed, 1 - mean variance
/// / prior_variance (the measure the mission benchmark reports; unlike the
/// capped information it counts a cell halfway known as half the way).
/// \pre prior_variance > 0.
std::optional<double> TimeToVarianceRemoved(const std::vector<MapMetrics>& series, double prior_variance,
                                            double share);

/// How far the whole fleet agrees: the time t such that every measurement
/// taken before t (of every origin in `log`) is held by every participant,
/// given each participant's contiguous progress per origin (its digest; the
/// field server's own log counts as one). The first measurement some
/// participant lacks bounds t (when this log lacks it too, the last one all
/// hold does); with none missing, t = now_t.
double AgreedThrough(const MeasurementLog& log, const std::vector<std::vector<OriginSeq>>& participants, double now_t);

}  // namespace auvmap::fieldserver
