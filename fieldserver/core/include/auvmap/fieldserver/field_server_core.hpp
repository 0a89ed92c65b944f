#pragma once
/// \file
/// FieldServerCore: what the field server decides, as a pure core. It holds
/// the fleet's global map (the same Knowledge as every agent, id
/// kFieldServerId), moves it with the clock `lag_steps` behind (so late
/// measurements still count at their own step), evaluates the metrics at
/// every snapshot step (MapMetrics, against the simulator's truth of that
/// step when it came), keeps each agent's latest status and digest, the
/// fleet's agreement (AgreedThrough over the agents heard within
/// agreement_window_s), the operator's weights, and assembles progress.json
/// and metrics.json as data. The app stores, archives and publishes.
///
/// Times: `now_s` is the process's monotonic wall time; mission times are
/// the clock's.
///
/// Thread safety: none.

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "auvmap/acoustic/link.hpp"
#include "auvmap/common/knowledge.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/fieldserver/fleet_rows.hpp"
#include "auvmap/fieldserver/metrics.hpp"

namespace auvmap::fieldserver {

struct FieldServerConfig {
  int lag_steps = 2;                 ///< evaluate step k once the clock is at k + lag, [0, 1000]
  double coverage_factor = 2.0;      ///< a cell is covered when B <= factor * sensor noise
  double snapshot_interval_s = 0.0;  ///< metrics every this long; 0: the truth's interval, else 10 s
  double agreement_window_s = 10.0;  ///< agents heard within this long count for the agreement
  /// A snapshot step holds the map at that step until its truth has come
  /// (the simulator's sample can arrive after the clock has moved on: a
  /// reader matched late, a busy host) and the map holds every agent's own
  /// measurements up to that step (each agent heard within this many
  /// steps has sent a digest of that step or a later one, and its own
  /// measurements are held through the sequence number the digest gave),
  /// or until the clock is this many steps past it: so the series is
  /// scored on the measurements and the truth of its own step whatever
  /// the timing; [0, 100000].
  int snapshot_wait_steps = 100;
  /// \throws InputError naming the option, the value and the rule.
  void ValidateOrThrow() const;
};

/// Where each evaluated step goes (the store's series, map.nc): called
/// while the map is at that step.
class EvaluationSink {
 public:
  virtual ~EvaluationSink() = default;
  virtual void OnEvaluated(const MapMetrics& m, const FieldMap& map, const std::vector<float>* truth) = 0;
};

/// The flow at the grid's cell centres as single-precision components
/// (for map.nc and the live view); a steady flow is sampled once.
class CellVelocities {
 public:
  CellVelocities(const Grid3& grid, const FlowField& flow) : grid_(grid), flow_(flow) {}
  const std::array<std::vector<float>, 3>& At(double t_s);
  /// The last sample, empty before the first.
  const std::array<std::vector<float>, 3>& last() const { return uvw_; }

 private:
  Grid3 grid_;
  const FlowField& flow_;
  std::array<std::vector<float>, 3> uvw_;
};

class FieldServerCore {
 public:
  /// \pre the scenario and the flow outlive the core. \throws InputError
  /// when the config breaks a rule.
  FieldServerCore(const Scenario& s, const FlowField& flow, FieldServerConfig config);

  /// A restart: the store's measurements, metrics rows and agent rows.
  void Restore(const std::vector<PointMeasurement>& measurements, std::vector<MapMetrics> series,
               std::map<std::uint16_t, AgentRow> agents);

  void TakeClock(const std::vector<std::uint64_t>& steps);
  /// Holds the fleet's measurements, live and from repair answers; returns
  /// the new ones (for the store, in one transaction, and the view).
  std::vector<PointMeasurement> TakeMeasurements(const std::vector<PointMeasurement>& live,
                                                 const std::vector<std::vector<PointMeasurement>>& batches);
  /// What the shore gateway's acoustic modem heard (comms.modem with a
  /// shore_m): each frame's measurements are held quantised, so the live
  /// map shows them, and never stored: the store takes the exact ones when
  /// they come over the IP path (TakeMeasurements returns those, and the
  /// exact ones that replace quantised ones).
  void TakeAcoustic(const std::vector<std::pair<double, std::vector<std::uint8_t>>>& heard);
  /// Security on: the batches' origin signatures.
  void SetBatchVerifier(acoustic::BatchVerifier v);
  /// The gateway's link, when the scenario has one.
  const acoustic::AcousticLink* acoustic() const { return link_ ? &*link_ : nullptr; }

  /// An agent's digest: its map checksum, and its progress for the agreement.
  void TakeDigest(std::uint16_t agent, std::uint64_t step, std::uint64_t checksum, std::vector<OriginSeq> progress,
                  double now_s);
  /// An agent's status (its checksum fields are kept); the updated row.
  const AgentRow& TakeStatus(const AgentRow& status);
  /// The simulator's truth of a step, one value per cell (else rejected).
  void TakeTruth(std::uint64_t step, std::uint32_t nx, std::uint32_t ny, std::uint32_t nz, std::vector<float> values);
  /// Weights from the fleet's topic: adopted when of a newer revision and
  /// acceptable (else rejected); true when adopted.
  bool OfferWeights(const mission::MissionWeights& w);
  /// Weights the operator set (checked by the live view): adopted.
  void AdoptWeights(const mission::MissionWeights& w) { weights_ = w; }

  /// Honours a verified withdrawal list: the withdrawn keys' measurements
  /// from their times on leave the map (they stay in the store, marked).
  /// Returns a line per identity for the log.
  std::vector<std::string> Withdraw(const WithdrawalList& list);

  /// Counts a refused input; DrainRejects hands the messages to the log.
  void Reject(const std::string& why);
  std::vector<std::string> DrainRejects();

  /// The map to the clock's step less the lag, each snapshot step on the
  /// way evaluated into the series and the sink.
  void Advance(EvaluationSink& sink);
  /// At the end: the map to the clock's step, its last snapshot evaluated
  /// again with any late arrivals.
  void Finish(EvaluationSink& sink);

  /// progress.json: where the map and the clock are, the information share,
  /// the agreement; `http_url` the live view's address.
  nlohmann::json Progress(double now_s, const std::optional<std::string>& http_url) const;
  /// metrics.json: what the launcher folds into summary.json.
  nlohmann::json MetricsDocument(int dds_domain, std::uint64_t stored) const;

  const Knowledge& knowledge() const { return knowledge_; }
  const std::vector<MapMetrics>& series() const { return series_; }
  const std::map<std::uint16_t, AgentRow>& agents() const { return agents_; }
  const mission::MissionWeights& weights() const { return weights_; }
  const MetricsConfig& metrics_config() const { return mc_; }
  std::uint64_t snapshot_every_steps() const { return every_; }
  long long clock_step() const { return clock_step_; }
  /// The clock's mission time (0 before the first clock step).
  double clock_t_s() const { return static_cast<double>(std::max(clock_step_, 0LL)) * s_.time_step_s; }
  std::uint64_t rejected() const { return rejected_; }
  /// The newest truth that came, empty before any.
  const std::vector<float>& latest_truth() const { return latest_truth_; }

 private:
  struct Heard {
    std::vector<OriginSeq> progress;
    double now_s = 0.0;
    std::uint64_t step = 0;  // of the agent's latest digest
  };
  /// `finishing`: the mission is over, nothing waits for a truth.
  void AdvanceTo(std::uint64_t target, EvaluationSink& sink, bool finishing = false);
  /// Whether snapshot step k is to wait (see snapshot_wait_steps): for its
  /// truth, or for measurements the agents took up to it.
  bool Awaits(std::uint64_t k, bool finishing) const;
  bool AwaitsTruth(std::uint64_t k) const;
  bool AwaitsMeasurements(std::uint64_t k) const;
  void Evaluate(std::uint64_t k, EvaluationSink& sink);
  const Grid3& grid() const { return knowledge_.map().grid(); }

  const Scenario& s_;
  FieldServerConfig c_;
  MetricsConfig mc_;
  Knowledge knowledge_;
  std::uint64_t every_ = 1, last_step_ = 0, done_through_ = 0;
  bool step0_done_ = false;
  std::uint64_t truth_every_ = 0;  // the simulator's truth steps, 0: it sends none
  bool held_ = false;              // the map waits at a snapshot step (Awaits)
  long long clock_step_ = -1;
  std::vector<MapMetrics> series_;
  std::map<std::uint16_t, AgentRow> agents_;
  std::map<std::uint16_t, Heard> heard_;
  // Per agent, from its digests of steps the map has not passed: the
  // digest's step and how far it held its own measurements then.
  std::map<std::uint16_t, std::map<std::uint64_t, std::uint64_t>> own_through_;
  std::map<std::uint64_t, std::vector<float>> truths_;  // pending, by step
  std::vector<float> latest_truth_;
  std::uint64_t latest_truth_step_ = 0;
  mission::MissionWeights weights_;
  std::uint64_t rejected_ = 0;
  std::vector<std::string> rejects_;
  std::optional<acoustic::AcousticLink> link_;
};

}  // namespace auvmap::fieldserver
