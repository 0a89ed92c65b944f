#include "auvmap/fieldserver/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::fieldserver {

void MetricsConfig::ValidateOrThrow() const {
  auto require = [](bool ok, const char* field, double v, const char* rule) {
    if (!ok) throw InputError(std::string(field) + " = " + internal::FormatNumber(v) + ": " + rule);
  };
  require(std::isfinite(r_ref) && r_ref > 0.0, "metrics.r_ref", r_ref, "must be finite and > 0");
  require(std::isfinite(coverage_factor) && coverage_factor >= 1.0, "--coverage-factor", coverage_factor,
          "must be finite and >= 1");
  require(measured_fraction > 0.0 && measured_fraction < 1.0, "metrics.measured_fraction", measured_fraction,
          "must be in (0, 1)");
}

MapMetrics Evaluate(const FieldMap& map, const MetricsConfig& c, std::uint64_t step, double t_s,
                    const std::vector<float>* truth) {
  const std::size_t n = map.grid().size();
  if (truth && truth->size() != n)
    throw InputError("truth: " + std::to_string(truth->size()) + " values: must be one per map cell (" +
                     std::to_string(n) + ")");
  MapMetrics m;
  m.step = step;
  m.t_s = t_s;
  m.information = map.RegionInformation(c.r_ref);
  const std::size_t water = map.WaterCells();  // land is no cell of the map
  m.best_attainable = static_cast<double>(water) / c.r_ref;
  m.information_share = m.best_attainable > 0.0 ? m.information / m.best_attainable : 0.0;
  m.mean_variance = map.MeanVariance();
  const double covered_b = c.coverage_factor * c.r_ref;
  const double measured_b = c.measured_fraction * map.config().prior_variance;
  std::uint64_t covered = 0;
  double sq = 0.0, nees = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (map.IsLand(i)) continue;
    const double b = map.Variance(i);
    if (b <= covered_b) ++covered;
    if (!truth) {
      if (b <= measured_b) ++m.measured_cells;
      continue;
    }
    const double e = map.Estimate(i) - static_cast<double>((*truth)[i]);
    sq += e * e;
    if (b <= measured_b) {
      ++m.measured_cells;
      nees += e * e / b;
    }
  }
  m.coverage = water ? static_cast<double>(covered) / static_cast<double>(water) : 0.0;
  if (truth && water) {
    m.rmse = std::sqrt(sq / static_cast<double>(water));
    if (m.measured_cells > 0) m.consistency = nees / static_cast<double>(m.measured_cells);
  }
  return m;
}

namespace {

// The first time value(row) reaches `target`, interpolated linearly.
template <typename Value>
std::optional<double> TimeToReach(const std::vector<MapMetrics>& series, double target, Value value) {
  for (std::size_t i = 0; i < series.size(); ++i) {
    const double vb = value(series[i]);
    if (vb < target) continue;
    if (i == 0) return series[0].t_s;
    const double va = value(series[i - 1]);
    const double f = (target - va) / (vb - va);
    return series[i - 1].t_s + f * (series[i].t_s - series[i - 1].t_s);
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> TimeToShare(const std::vector<MapMetrics>& series, double share) {
  return TimeToReach(series, share, [](const MapMetrics& m) { return m.information_share; });
}

std::optional<double> TimeToVarianceRemoved(const std::vector<MapMetrics>& series, double prior_variance,
                                            double share) {
  AUVMAP_DEMAND(prior_variance > 0.0);
  return TimeToReach(series, share,
                     [prior_variance](const MapMetrics& m) { return 1.0 - m.mean_variance / prior_variance; });
}

double AgreedThrough(const MeasurementLog& log, const std::vector<std::vector<OriginSeq>>& participants, double now_t) {
  // Every origin anyone has heard of, and how far the best-informed holds it.
  std::map<std::uint16_t, std::uint64_t> best;
  for (const OriginSeq& own : log.Progress()) best[own.origin] = std::max(best[own.origin], own.seq);
  for (const auto& p : participants)
    for (const OriginSeq& q : p) best[q.origin] = std::max(best[q.origin], q.seq);
  double t = now_t;
  for (const auto& [origin, most] : best) {
    std::uint64_t all = log.Contiguous(origin);
    for (const auto& p : participants) {
      std::uint64_t held = 0;
      for (const OriginSeq& q : p)
        if (q.origin == origin) held = q.seq;
      all = std::min(all, held);
    }
    if (all >= most) continue;  // everyone holds all that anyone holds
    // The first one someone lacks bounds the agreement; when this log
    // lacks it too, its time is unknown: the last one all hold bounds it.
    if (const PointMeasurement* first_missing = log.Find(origin, all + 1))
      t = std::min(t, first_missing->t_s);
    else if (const PointMeasurement* last_held = log.Find(origin, all))
      t = std::min(t, last_held->t_s);
    else
      t = 0.0;
  }
  return t;
}

}  // namespace auvmap::fieldserver
