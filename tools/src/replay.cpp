#include "replay.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/journal.hpp"
#include "auvmap/fieldserver/field_server_core.hpp"
#include "auvmap/fieldserver/map_archive.hpp"
#include "auvmap/fieldserver/metrics.hpp"
#include "auvmap/simulator/true_ocean.hpp"
#include "launch.hpp"

namespace auvmap::tools {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

/// What summary.json recorded of one participant's map: its checksum and
/// step (absent when the file or the entry is).
struct Recorded {
  bool found = false;
  std::string checksum;
  std::uint64_t step = 0;
};

Recorded ReadRecorded(const std::string& dir, const std::string& who) {
  Recorded r;
  std::ifstream f(dir + "/summary.json");
  if (!f) return r;
  const json j = json::parse(f, nullptr, false);
  if (!j.is_object() || !j.contains("map_checksums") || !j["map_checksums"].contains(who)) return r;
  const json& sums = j["map_checksums"];
  const json steps = j.value("map_checksum_steps", json::object());
  if (!sums[who].is_string() || !steps.contains(who) || !steps[who].is_number_unsigned()) return r;
  r.found = true;
  r.checksum = sums[who].get<std::string>();
  r.step = steps[who].get<std::uint64_t>();
  return r;
}

/// The what-if's map.nc (one snapshot, with the flow it ran on) and
/// metrics.json.
void WriteWhatIf(const ReplayOptions& o, const Scenario& s, const FlowField& flow, const Replayed& r,
                 const std::string& start_utc, std::ostream& log) {
  const std::string out = o.out.empty() ? o.dir + "/replay" : o.out;
  MakeDirectories(out, "--out");
  const FieldMap& map = r.knowledge->map();
  const double t = static_cast<double>(r.step) * s.time_step_s;
  fieldserver::ArchiveInfo info;
  info.title = s.name + " (replay)";
  info.units = s.field.units;
  info.variable = s.field.units == "degC" ? "sea water temperature" : "the mapped variable";
  info.standard_name = fieldserver::StandardNameFor(s.field.units);
  if (!start_utc.empty()) info.start_utc = start_utc;
  info.geodetic_origin = s.geodetic_origin;
  fs::remove(out + "/map.nc");  // a what-if is written whole
  fieldserver::MapArchive archive(out + "/map.nc", map.grid(), info);
  fieldserver::CellVelocities velocities(map.grid(), flow);
  archive.Write(t, map, nullptr, &velocities.At(t));
  // The truth as the simulator had it at t: its ocean depends on the
  // scenario's field and true flow alone.
  const std::unique_ptr<FlowField> truth_flow = MakeFlow(s);
  simulator::TrueOcean ocean(map.grid(), s.field, *truth_flow);
  ocean.Advance(t);
  const std::vector<double> truth = ocean.OnMapGrid();
  const std::vector<float> truth_f(truth.begin(), truth.end());
  fieldserver::MetricsConfig mc;
  mc.r_ref = s.sensor.noise_variance;
  const fieldserver::MapMetrics m = fieldserver::Evaluate(map, mc, r.step, t, &truth_f);
  const json doc = {{"replayed_from", o.journal.empty() ? o.dir + "/measurements.sqlite" : o.journal},
                    {"measurements", r.knowledge->log().size()},
                    {"step", r.step},
                    {"t_s", t},
                    {"map_checksum", Hex(map.Checksum())},
                    {"process_noise", s.map.process_noise},
                    {"flow_uncertainty_m_s", s.map.flow_uncertainty_m_s},
                    {"flow", flow.Describe()},
                    {"information_share", m.information_share},
                    {"mean_variance", m.mean_variance},
                    {"coverage", m.coverage},
                    {"rmse", m.rmse.value_or(0.0)},
                    {"consistency", m.consistency.value_or(0.0)}};
  std::ofstream(out + "/metrics.json") << doc.dump(1) << "\n";
  log << "auvmap replay: what if: information share " << m.information_share << ", mean variance " << m.mean_variance
      << ", coverage " << m.coverage << ", RMSE " << m.rmse.value_or(0.0) << ", consistency "
      << m.consistency.value_or(0.0) << "; " << out << "/map.nc, " << out << "/metrics.json\n";
}

}  // namespace

void ReplayOptions::ValidateOrThrow() const {
  if (dir.empty()) throw InputError("replay: the results directory is required");
  if (!fs::is_directory(dir)) throw InputError("replay: " + dir + ": not a directory (a mission's results)");
  if (!(process_noise < 0.0 || (std::isfinite(process_noise) && process_noise <= 1e6)))
    throw InputError("--process-noise = " + std::to_string(process_noise) + ": must be in [0, 1e6]");
  if (!(flow_uncertainty < 0.0 || (std::isfinite(flow_uncertainty) && flow_uncertainty <= 5.0)))
    throw InputError("--flow-uncertainty = " + std::to_string(flow_uncertainty) + ": must be in [0, 5] m/s");
  if (!flow.empty() && !fs::is_regular_file(flow)) throw InputError("--flow = " + flow + ": no such file");
  if (!out.empty() && !Changed())
    throw InputError("--out = " + out + ": only with --flow, --process-noise or --flow-uncertainty (a what-if)");
}

Replayed ReplayMap(const Scenario& s, const FlowField& flow, const std::vector<PointMeasurement>& measurements,
                   std::uint64_t step, const std::string& withdrawals) {
  Replayed r;
  r.knowledge = std::make_unique<Knowledge>(s, kFieldServerId, flow);
  r.knowledge->Restore(measurements);
  // What the recorder withdrew (its journal keeps them, its map did not).
  if (!withdrawals.empty()) r.withdrawn = ApplyWithdrawals(*r.knowledge, ParseWithdrawals(withdrawals, "withdrawals"));
  r.knowledge->AdvanceTo(step);
  r.step = r.knowledge->history().step();
  r.rejected = r.knowledge->counters().rejected;
  return r;
}

int RunReplay(const ReplayOptions& o, std::ostream& log) {
  o.ValidateOrThrow();
  Scenario s = LoadScenario(o.dir + "/scenario.yaml");
  const std::string source = o.journal.empty() ? o.dir + "/measurements.sqlite" : o.journal;
  const Journal record = Journal::ReadOnly(source);
  const JournalLoad load = record.Load();
  const std::string who = o.journal.empty() ? "fieldserver" : record.Meta("vehicle_id");
  const Recorded recorded = ReadRecorded(o.dir, who);
  const auto last = static_cast<std::uint64_t>(std::llround(s.duration_s / s.time_step_s));
  const std::uint64_t step = recorded.found ? recorded.step : last;
  if (o.process_noise >= 0.0) s.map.process_noise = o.process_noise;
  if (o.flow_uncertainty >= 0.0) s.map.flow_uncertainty_m_s = o.flow_uncertainty;
  if (!o.flow.empty()) {  // the agents' flow; the truth stays the scenario's
    FlowConfig file;
    file.kind = "netcdf";
    file.file = fs::absolute(o.flow).string();
    s.forecast.flow = file;
    s.forecast.error = FlowErrorConfig{};
  }
  s.ValidateOrThrow();
  const std::unique_ptr<FlowField> flow = MakeForecastFlow(s);
  const Replayed r = ReplayMap(s, *flow, load.measurements, step, record.Meta(kWithdrawalsMeta));
  for (const auto& line : r.withdrawn) log << "auvmap replay: " << line << "\n";
  const std::string sum = Hex(r.knowledge->map().Checksum());
  log << "auvmap replay: " << load.measurements.size() << " measurements of " << source << " (" << load.skipped
      << " rows failed their check, " << r.rejected << " refused), to step " << r.step << ": map checksum " << sum
      << "\n";
  if (o.Changed()) {
    WriteWhatIf(o, s, *flow, r, o.journal.empty() ? record.Meta("started_utc") : "", log);
    return 0;
  }
  if (!recorded.found) {
    log << "auvmap replay: " << o.dir << "/summary.json records no map checksum of " << who << ": nothing to compare\n";
    return 0;
  }
  if (sum == recorded.checksum) {
    log << "auvmap replay: the same, bit for bit, as the recorded map of " << who << "\n";
    return 0;
  }
  log << "auvmap replay: differs from the recorded map of " << who << " (checksum " << recorded.checksum << ")\n";
  return 1;
}

}  // namespace auvmap::tools
