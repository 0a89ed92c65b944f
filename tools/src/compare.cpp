#include "launch.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"
#include "mission_plan.hpp"

// The side-by-side table of missions and the comparison of planners over
// seeds: each metric of the summaries, in one list.
namespace auvmap::tools {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Share of the best attainable information at time t, interpolated in the
// series [[t, I], ...].
std::optional<double> ShareAt(const json& summary, double t) {
  const json& info = summary["information"];
  if (!info.contains("series") || !info["best_attainable"].is_number()) return std::nullopt;
  const double best = info["best_attainable"].get<double>();
  const json& s = info["series"];
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double ti = s[i][0].get<double>();
    if (ti < t) continue;
    if (i == 0 || ti == t) return s[i][1].get<double>() / best;
    const double t0 = s[i - 1][0].get<double>(), i0 = s[i - 1][1].get<double>(), i1 = s[i][1].get<double>();
    return (i0 + (t - t0) / (ti - t0) * (i1 - i0)) / best;
  }
  return std::nullopt;
}

std::string Cell(const std::optional<double>& v, int digits, const std::string& missing = "-") {
  return v ? Num(json(*v), digits) : missing;
}

// One metric of a mission's summary as a number; nullopt when it was not
// reached or not measured. The side-by-side table and the comparison over
// seeds show the same list.
struct SummaryMetric {
  std::string name;
  int digits;
  std::function<std::optional<double>(const json&)> get;
  std::string missing = "-";
};

// summary[a] (or summary[a][b]) times scale, when it is a number.
std::function<std::optional<double>(const json&)> Field(const char* a, const char* b, double scale = 1.0) {
  return [a, b, scale](const json& r) -> std::optional<double> {
    if (!r.contains(a)) return std::nullopt;
    const json& v = b ? (r[a].contains(b) ? r[a][b] : json(nullptr)) : r[a];
    if (!v.is_number()) return std::nullopt;
    return scale * v.get<double>();
  };
}

std::vector<SummaryMetric> SummaryMetrics(const std::vector<double>& times) {
  std::vector<SummaryMetric> m = {{"time to 90% information, s", 0, Field("time_to_90pct_s", nullptr), "never"}};
  for (double t : times)
    m.push_back({"information at " + std::to_string(static_cast<int>(t)) + " s, %", 1,
                 [t](const json& r) -> std::optional<double> {
                   const auto v = ShareAt(r, t);
                   if (!v) return std::nullopt;
                   return 100.0 * *v;
                 }});
  m.push_back({"final information, %", 1, Field("information", "final_share", 100.0)});
  const struct {
    const char* share;
    const char* key;
  } removed[] = {{"50", "time_to_50pct_s"}, {"80", "time_to_80pct_s"}, {"90", "time_to_90pct_s"}};
  for (const auto& r : removed)
    m.push_back({std::string("time to ") + r.share + "% of the variance removed, s", 0,
                 Field("variance_removed", r.key), "never"});
  m.push_back({"final variance removed, %", 1, Field("variance_removed", "final_share", 100.0)});
  m.push_back({"final RMSE", 4, Field("rmse", "final")});
  m.push_back({"final consistency", 2, Field("consistency", "final")});
  m.push_back({"coverage, %", 1, Field("coverage_final", nullptr, 100.0)});
  m.push_back({"mission time, s", 0, Field("sim_time_s", nullptr)});
  m.push_back({"real-time factor", 1, Field("realtime_factor", nullptr)});
  return m;
}

const std::vector<double> kReportTimes = {60.0, 120.0, 300.0};

}  // namespace

std::string SummaryTable(const std::vector<json>& rows) {
  std::ostringstream t;
  t << "| |";
  for (const auto& r : rows) t << " " << r["planner"].get<std::string>() << " (seed " << r["seed"] << ") |";
  t << "\n|---|";
  for (std::size_t i = 0; i < rows.size(); ++i) t << "---:|";
  t << "\n";
  auto row = [&](const std::string& name, const std::function<std::string(const json&)>& cell) {
    t << "| " << name << " |";
    for (const auto& r : rows) t << " " << cell(r) << " |";
    t << "\n";
  };
  for (const SummaryMetric& m : SummaryMetrics(kReportTimes))
    row(m.name, [&](const json& r) { return Cell(m.get(r), m.digits, m.missing); });
  row("wall time, s", [&](const json& r) { return Cell(Field("wall_time_s", nullptr)(r), 1); });
  row("measurements taken", [&](const json& r) { return Cell(Field("measurements", "taken_total")(r), 0); });
  row("planner solve median / p99, ms", [&](const json& r) {
    if (!r.contains("planner_solve_ms") || r["planner_solve_ms"].value("per_agent", json::object()).empty())
      return std::string("-");  // no solver (the lawnmower)
    return Num(r["planner_solve_ms"]["median"], 1) + " / " + Num(r["planner_solve_ms"]["p99"], 1);
  });
  return t.str();
}

int RunCompare(const CompareOptions& o, std::ostream& log) {
  if (o.planners.empty()) throw InputError("--planners: must name at least one of nmpc, lawnmower");
  for (const auto& p : o.planners)
    ParsePlannerKind("--planners", p);
  const Scenario s = LoadScenario(o.base.scenario);  // fails before any run
  const std::string out = o.base.out.empty() ? "results/compare-" + s.name : o.base.out;
  MakeDirectories(out, "--out");
  std::map<std::string, std::vector<json>> by_planner;
  int worst = 0;
  for (const auto& planner : o.planners)
    for (long long seed : o.seeds) {
      RunOptions r = o.base;
      r.planner = planner;
      r.seed = seed;
      r.out = out + "/" + s.name + "-" + planner + "-" + std::to_string(seed);
      r.overwrite = true;
      json summary;
      const int rc = RunMission(r, log, &summary);
      if (rc == 130) return rc;
      worst = std::max(worst, rc);
      by_planner[planner].push_back(summary);
    }
  // Mean and standard deviation over the seeds (sample sd, n - 1).
  auto stats = [](const std::vector<double>& v) -> json {
    if (v.empty()) return {{"mean", nullptr}, {"sd", nullptr}, {"n", 0}};
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double q = 0;
    for (double x : v) q += (x - m) * (x - m);
    const double sd = v.size() > 1 ? std::sqrt(q / static_cast<double>(v.size() - 1)) : 0.0;
    return {{"mean", m}, {"sd", sd}, {"n", v.size()}};
  };
  json table = json::object();
  std::ostringstream md;
  md << "| metric (mean +- sd over seeds " << o.seeds.front() << ".." << o.seeds.back() << ") |";
  for (const auto& p : o.planners) md << " " << p << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < o.planners.size(); ++i) md << "---:|";
  md << "\n";
  for (const SummaryMetric& metric : SummaryMetrics(o.fixed_times_s.empty() ? kReportTimes : o.fixed_times_s)) {
    md << "| " << metric.name << " |";
    for (const auto& p : o.planners) {
      std::vector<double> v;
      for (const auto& r : by_planner[p])
        if (auto x = metric.get(r)) v.push_back(*x);
      const json st = stats(v);
      table[p][metric.name] = st;
      if (st["n"].get<std::size_t>() == 0) {
        md << " never |";
        continue;
      }
      char b[96];
      std::snprintf(b, sizeof b, " %.3g +- %.2g", st["mean"].get<double>(), st["sd"].get<double>());
      md << b;
      if (st["n"].get<std::size_t>() < o.seeds.size()) md << " (" << st["n"].get<std::size_t>() << " of " << o.seeds.size() << ")";
      md << " |";
    }
    md << "\n";
  }
  json doc = {{"scenario", s.name}, {"planners", o.planners}, {"seeds", o.seeds}, {"metrics", table}};
  std::ofstream(out + "/compare.json") << doc.dump(1) << "\n";
  std::ofstream(out + "/compare.md") << md.str();
  log << "\n" << md.str() << "\nauvmap compare: " << out << "/compare.md, " << out << "/compare.json\n";
  return worst;
}

}  // namespace auvmap::tools
