#include "auvmap/common/knowledge.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "auvmap/common/format.hpp"

namespace auvmap {

using internal::FormatNumber;

std::optional<std::string> CheckMeasurement(const PointMeasurement& m) {
  const std::string who = "measurement[origin " + std::to_string(m.origin) + ", seq " + std::to_string(m.seq) + "]";
  auto fail = [&](const std::string& field, double v, const std::string& rule) {
    return who + "." + field + " = " + FormatNumber(v) + ": " + rule;
  };
  if (m.origin == 0) return fail("origin", 0, "must be >= 1");
  if (m.seq == 0) return fail("seq", 0, "must be >= 1");
  if (!std::isfinite(m.t_s) || m.t_s < 0.0) return fail("t_s", m.t_s, "must be finite and >= 0");
  const char* axes[3] = {"p_W[0]", "p_W[1]", "p_W[2]"};
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(m.p_W[a]) || std::abs(m.p_W[a]) > 1e5) return fail(axes[a], m.p_W[a], "must be finite and within 100 km");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double c = m.p_cov(i, j);
      const std::string f = "p_cov(" + std::to_string(i) + ", " + std::to_string(j) + ")";
      if (!std::isfinite(c)) return fail(f, c, "must be finite");
      if (c != m.p_cov(j, i)) return fail(f, c, "must equal p_cov(" + std::to_string(j) + ", " + std::to_string(i) + ")");
    }
  for (int i = 0; i < 3; ++i)
    if (m.p_cov(i, i) > 1e6) return fail("p_cov(" + std::to_string(i) + ", " + std::to_string(i) + ")", m.p_cov(i, i), "must be <= 1e6 m^2");
  if (Eigen::LLT<Matrix3>(m.p_cov).info() != Eigen::Success) return fail("p_cov(0, 0)", m.p_cov(0, 0), "the covariance must be positive definite");
  if (!std::isfinite(m.value)) return fail("value", m.value, "must be finite");
  if (!std::isfinite(m.noise_variance) || m.noise_variance <= 0.0) return fail("noise_variance", m.noise_variance, "must be finite and > 0");
  return std::nullopt;
}

Knowledge::Knowledge(const Scenario& s, std::uint16_t id, const FlowField& flow)
    : id_(id), history_(s.grid.ToGrid(), s.map, flow, s.time_step_s), last_t_s_(s.duration_s + s.time_step_s) {
  for (const auto& v : s.vehicles) rate_hz_[static_cast<std::uint16_t>(v.id)] = v.sensor.rate_hz;
}

std::optional<std::string> Knowledge::Implausible(const PointMeasurement& m) const {
  auto who = [&] { return "measurement[origin " + std::to_string(m.origin) + ", seq " + std::to_string(m.seq) + "]"; };
  const auto rate = rate_hz_.find(m.origin);
  if (rate == rate_hz_.end()) return who() + ".origin = " + std::to_string(m.origin) + ": must be a vehicle of the fleet";
  if (m.t_s < 0.0 || m.t_s > last_t_s_)
    return who() + ".t_s = " + FormatNumber(m.t_s) + ": must be within the mission, [0, " + FormatNumber(last_t_s_) + "] s";
  // A vehicle takes at most rate_hz samples a second, one seq each.
  const double most = std::floor(std::max(m.t_s, 0.0) * rate->second) + 2.0;
  if (static_cast<double>(m.seq) > most)
    return who() + ".seq = " + std::to_string(m.seq) + ": must be at most " + FormatNumber(most) + " at t = " +
           FormatNumber(m.t_s) + " s (the sensor takes " + FormatNumber(rate->second) + " samples a second)";
  return std::nullopt;
}

void Knowledge::Restore(const std::vector<PointMeasurement>& journal) {
  history_.Defer();
  for (const PointMeasurement& m : journal) Accept(m);  // an own one moves next_seq_ on
  history_.Settle();
}

PointMeasurement Knowledge::MakeOwn(double t, const Vector3& p, const Matrix3& cov, double value, double r) {
  PointMeasurement m;
  m.origin = id_;
  m.seq = next_seq_++;
  m.t_s = t;
  m.p_W = p;
  m.p_cov = cov;
  m.value = value;
  m.noise_variance = r;
  return m;
}

std::size_t Knowledge::Withdraw(std::uint16_t origin, double from_t_s) {
  const std::uint64_t highest = log_.Highest(origin);
  if (highest == 0) return 0;
  std::vector<PointMeasurement> held = log_.Range(SeqSpan{origin, 1, highest}, log_.size(), Held::kAny);
  std::size_t removed = 0;
  history_.Defer();
  for (const PointMeasurement& m : held) {
    if (m.t_s < from_t_s) continue;
    history_.Remove(m);
    log_.Remove(m.origin, m.seq);
    ++removed;
  }
  history_.Settle();
  counters_.withdrawn += removed;
  return removed;
}

AcceptResult Knowledge::Accept(const PointMeasurement& m) {
  auto why = CheckMeasurement(m);
  if (!why) why = Implausible(m);
  if (why) {
    ++counters_.rejected;
    return {Accepted::kRejected, *why, std::nullopt};
  }
  PointMeasurement replaced;
  switch (log_.Add(m, &replaced)) {
    case LogInsert::kDuplicate:
      ++counters_.duplicates;
      return {Accepted::kDuplicate, "", std::nullopt};
    case LogInsert::kConflict:
      ++counters_.conflicts;
      return {Accepted::kConflict, "measurement[origin " + std::to_string(m.origin) + ", seq " + std::to_string(m.seq) +
                                       "]: differs from the one held under that key; the first is kept",
              std::nullopt};
    case LogInsert::kBadSeq:
      ++counters_.rejected;
      return {Accepted::kRejected, "seq 0", std::nullopt};
    case LogInsert::kUpgraded:
      ++counters_.upgraded;
      history_.Replace(replaced, m);
      return {Accepted::kUpgraded, "", replaced};
    case LogInsert::kNew:
      break;
  }
  (m.origin == id_ ? counters_.own : counters_.peer) += 1;
  if (m.quantised) ++counters_.quantised;
  if (m.origin == id_ && m.seq >= next_seq_) next_seq_ = m.seq + 1;
  history_.Add(m);
  return {};
}

void Knowledge::AdvanceTo(std::uint64_t step) {
  history_.Settle();
  while (history_.step() < step) history_.Advance();
}

std::vector<std::string> ApplyWithdrawals(Knowledge& k, const WithdrawalList& list) {
  std::vector<std::string> lines;
  for (const Withdrawal& w : list.entries) {
    const auto origin = static_cast<std::uint16_t>(std::stoul(w.identity.substr(6)));  // ParseWithdrawals: agent-<id>
    const std::size_t n = k.Withdraw(origin, w.from_t_s);
    lines.push_back("withdrawals revision " + std::to_string(list.revision) + ": " + w.identity + " withdrawn from t = " +
                    FormatNumber(w.from_t_s) + " s: " + std::to_string(n) +
                    " of its measurements removed from the map; its later ones are refused");
  }
  return lines;
}

}  // namespace auvmap
