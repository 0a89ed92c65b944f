#pragma once
/// \file
/// The field server's durable record beside the measurements: the metrics
/// series, every planned path received, each agent's latest status and map
/// checksum. Kept in the same SQLite file as the measurement journal (WAL
/// mode; this class opens its own connection), so one file holds the whole
/// mission and a restarted field server continues from it.
///
/// Writes are idempotent: a metrics row replaces the row of its step, a plan
/// is kept once per (agent, step), a status or checksum replaces the
/// agent's previous one, a withdrawal list is kept per revision.
///
/// Thread safety: none; one record per process and file.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "auvmap/common/frames.hpp"
#include "auvmap/common/withdrawals.hpp"
#include "auvmap/fieldserver/fleet_rows.hpp"
#include "auvmap/fieldserver/metrics.hpp"

struct sqlite3;

namespace auvmap::fieldserver {

class MissionRecord {
 public:
  /// Opens or creates the tables in the store file. \throws InputError
  /// naming the file and SQLite's reason.
  explicit MissionRecord(const std::string& path);
  ~MissionRecord();
  MissionRecord(const MissionRecord&) = delete;
  MissionRecord& operator=(const MissionRecord&) = delete;

  void PutMetrics(const MapMetrics& m);
  std::vector<MapMetrics> Metrics() const;  ///< in step order

  void PutPlans(const std::vector<PlanRow>& plans);  ///< in one transaction
  /// Each agent's plans in step order (for the plots).
  std::vector<PlanRow> Plans() const;

  void PutAgent(const AgentRow& a);
  std::map<std::uint16_t, AgentRow> Agents() const;

  /// The fleet authority's withdrawal list as the field server honoured it
  /// (table `withdrawal`; the view `withdrawn_measurement` holds the stored
  /// measurements it marks, which no map holds). Withdrawals(): the latest
  /// revision (revision 0: none).
  void PutWithdrawals(const WithdrawalList& list, const std::string& received_utc);
  WithdrawalList Withdrawals() const;

 private:
  void Exec(const char* sql) const;
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace auvmap::fieldserver
