#include "auvmap/fieldserver/record.hpp"

#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "auvmap/common/demand.hpp"

namespace auvmap::fieldserver {
namespace {

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("mission record: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& Bind(int i, double v) { return Check(sqlite3_bind_double(s_, i, v)); }
  Statement& Bind(int i, std::uint64_t v) { return Check(sqlite3_bind_int64(s_, i, static_cast<sqlite3_int64>(v))); }
  Statement& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& BindNull(int i) { return Check(sqlite3_bind_null(s_, i)); }
  Statement& Bind(int i, const std::optional<double>& v) { return v ? Bind(i, *v) : BindNull(i); }
  bool Step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) throw std::runtime_error(std::string("mission record: ") + sqlite3_errmsg(db_));
    return false;
  }
  void Run() {
    Step();
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  double Real(int c) const { return sqlite3_column_double(s_, c); }
  std::uint64_t Int(int c) const { return static_cast<std::uint64_t>(sqlite3_column_int64(s_, c)); }
  std::optional<double> MaybeReal(int c) const {
    if (sqlite3_column_type(s_, c) == SQLITE_NULL) return std::nullopt;
    return Real(c);
  }
  std::string Text(int c) const {
    const auto* t = sqlite3_column_text(s_, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  Statement& Check(int rc) {
    if (rc != SQLITE_OK) throw std::runtime_error(std::string("mission record: ") + sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

// A path as text: "n e d;n e d;..." with every double exact (%a).
std::string PathText(const std::vector<Vector3>& path) {
  std::string out;
  char buf[96];
  for (const Vector3& p : path) {
    std::snprintf(buf, sizeof buf, "%s%a %a %a", out.empty() ? "" : ";", p.x(), p.y(), p.z());
    out += buf;
  }
  return out;
}

std::vector<Vector3> ParsePath(const std::string& text) {
  std::vector<Vector3> out;
  std::istringstream in(text);
  std::string point;
  while (std::getline(in, point, ';')) {
    Vector3 p;
    if (std::sscanf(point.c_str(), "%la %la %la", &p.x(), &p.y(), &p.z()) == 3) out.push_back(p);
  }
  return out;
}

}  // namespace

MissionRecord::MissionRecord(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw InputError("store '" + path + "': cannot be opened: " + why);
  }
  sqlite3_busy_timeout(db_, 2000);
  try {
    Exec("PRAGMA journal_mode = WAL");
    Exec("PRAGMA synchronous = NORMAL");
    Exec("CREATE TABLE IF NOT EXISTS metrics (step INTEGER PRIMARY KEY, t REAL NOT NULL, information REAL NOT NULL,"
         " best REAL NOT NULL, share REAL NOT NULL, mean_variance REAL NOT NULL, coverage REAL NOT NULL,"
         " measured_cells INTEGER NOT NULL, rmse REAL, consistency REAL)");
    Exec("CREATE TABLE IF NOT EXISTS plan (agent INTEGER NOT NULL, step INTEGER NOT NULL, t0 REAL NOT NULL,"
         " ts REAL NOT NULL, planner TEXT NOT NULL, path TEXT NOT NULL, PRIMARY KEY (agent, step)) WITHOUT ROWID");
    Exec("CREATE TABLE IF NOT EXISTS agent (agent INTEGER PRIMARY KEY, step INTEGER NOT NULL, t REAL NOT NULL,"
         " own INTEGER NOT NULL, peer INTEGER NOT NULL, rejected INTEGER NOT NULL, solves INTEGER NOT NULL,"
         " solve_median REAL NOT NULL, solve_p99 REAL NOT NULL, solve_max REAL NOT NULL, state TEXT NOT NULL,"
         " checksum_step INTEGER, checksum TEXT)");
    Exec("CREATE TABLE IF NOT EXISTS withdrawal (revision INTEGER NOT NULL, identity TEXT NOT NULL,"
         " origin INTEGER NOT NULL, subject TEXT NOT NULL, signing_key_sha256 TEXT NOT NULL, from_t REAL NOT NULL,"
         " received_utc TEXT NOT NULL, PRIMARY KEY (revision, identity)) WITHOUT ROWID");
    // The stored measurements the latest withdrawal list marks: kept (the
    // record is whole), in no map.
    Exec("CREATE VIEW IF NOT EXISTS withdrawn_measurement AS SELECT m.* FROM measurement m JOIN withdrawal w"
         " ON w.origin = m.origin AND m.t >= w.from_t WHERE w.revision = (SELECT MAX(revision) FROM withdrawal)");
  } catch (const std::runtime_error& e) {
    sqlite3_close(db_);
    throw InputError("store '" + path + "': " + e.what());
  }
}

MissionRecord::~MissionRecord() { sqlite3_close(db_); }

void MissionRecord::Exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error(why);
  }
}

void MissionRecord::PutMetrics(const MapMetrics& m) {
  Statement s(db_, "INSERT OR REPLACE INTO metrics VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, m.step).Bind(2, m.t_s).Bind(3, m.information).Bind(4, m.best_attainable).Bind(5, m.information_share);
  s.Bind(6, m.mean_variance).Bind(7, m.coverage).Bind(8, m.measured_cells).Bind(9, m.rmse).Bind(10, m.consistency);
  s.Run();
}

std::vector<MapMetrics> MissionRecord::Metrics() const {
  Statement s(db_, "SELECT step, t, information, best, share, mean_variance, coverage, measured_cells, rmse, "
                   "consistency FROM metrics ORDER BY step");
  std::vector<MapMetrics> out;
  while (s.Step()) {
    MapMetrics m;
    m.step = s.Int(0);
    m.t_s = s.Real(1);
    m.information = s.Real(2);
    m.best_attainable = s.Real(3);
    m.information_share = s.Real(4);
    m.mean_variance = s.Real(5);
    m.coverage = s.Real(6);
    m.measured_cells = s.Int(7);
    m.rmse = s.MaybeReal(8);
    m.consistency = s.MaybeReal(9);
    out.push_back(m);
  }
  return out;
}

void MissionRecord::PutPlans(const std::vector<PlanRow>& plans) {
  if (plans.empty()) return;
  Exec("BEGIN");
  try {
    Statement s(db_, "INSERT OR IGNORE INTO plan VALUES (?, ?, ?, ?, ?, ?)");
    for (const PlanRow& p : plans) {
      s.Bind(1, std::uint64_t{p.agent}).Bind(2, p.step).Bind(3, p.t0_s).Bind(4, p.ts_s).Bind(5, p.planner);
      s.Bind(6, PathText(p.path));
      s.Run();
    }
    Exec("COMMIT");
  } catch (...) {
    Exec("ROLLBACK");
    throw;
  }
}

std::vector<PlanRow> MissionRecord::Plans() const {
  Statement s(db_, "SELECT agent, step, t0, ts, planner, path FROM plan ORDER BY agent, step");
  std::vector<PlanRow> out;
  while (s.Step()) {
    PlanRow p;
    p.agent = static_cast<std::uint16_t>(s.Int(0));
    p.step = s.Int(1);
    p.t0_s = s.Real(2);
    p.ts_s = s.Real(3);
    p.planner = s.Text(4);
    p.path = ParsePath(s.Text(5));
    out.push_back(std::move(p));
  }
  return out;
}

void MissionRecord::PutAgent(const AgentRow& a) {
  Statement s(db_, "INSERT OR REPLACE INTO agent VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, std::uint64_t{a.agent}).Bind(2, a.step).Bind(3, a.t_s).Bind(4, a.own).Bind(5, a.peer).Bind(6, a.rejected);
  s.Bind(7, a.solves).Bind(8, a.solve_ms_median).Bind(9, a.solve_ms_p99).Bind(10, a.solve_ms_max).Bind(11, a.state);
  if (a.has_checksum) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(a.checksum));
    s.Bind(12, a.checksum_step).Bind(13, std::string(hex));
  } else {
    s.BindNull(12).BindNull(13);
  }
  s.Run();
}

std::map<std::uint16_t, AgentRow> MissionRecord::Agents() const {
  Statement s(db_, "SELECT agent, step, t, own, peer, rejected, solves, solve_median, solve_p99, solve_max, state, "
                   "checksum_step, checksum FROM agent ORDER BY agent");
  std::map<std::uint16_t, AgentRow> out;
  while (s.Step()) {
    AgentRow a;
    a.agent = static_cast<std::uint16_t>(s.Int(0));
    a.step = s.Int(1);
    a.t_s = s.Real(2);
    a.own = s.Int(3);
    a.peer = s.Int(4);
    a.rejected = s.Int(5);
    a.solves = s.Int(6);
    a.solve_ms_median = s.Real(7);
    a.solve_ms_p99 = s.Real(8);
    a.solve_ms_max = s.Real(9);
    a.state = s.Text(10);
    a.has_checksum = !s.Text(12).empty();
    if (a.has_checksum) {
      a.checksum_step = s.Int(11);
      a.checksum = std::stoull(s.Text(12), nullptr, 16);
    }
    out[a.agent] = a;
  }
  return out;
}

void MissionRecord::PutWithdrawals(const WithdrawalList& list, const std::string& received_utc) {
  Exec("BEGIN");
  try {
    for (const Withdrawal& w : list.entries) {
      Statement s(db_, "INSERT OR REPLACE INTO withdrawal VALUES (?, ?, ?, ?, ?, ?, ?)");
      s.Bind(1, std::uint64_t{list.revision}).Bind(2, w.identity).Bind(3, std::uint64_t{std::stoul(w.identity.substr(6))});
      s.Bind(4, w.subject).Bind(5, w.signing_key_sha256).Bind(6, w.from_t_s).Bind(7, received_utc);
      s.Run();
    }
    Exec("COMMIT");
  } catch (...) {
    Exec("ROLLBACK");
    throw;
  }
}

WithdrawalList MissionRecord::Withdrawals() const {
  Statement s(db_, "SELECT revision, identity, subject, signing_key_sha256, from_t FROM withdrawal WHERE revision ="
                   " (SELECT MAX(revision) FROM withdrawal) ORDER BY identity");
  WithdrawalList list;
  while (s.Step()) {
    list.revision = static_cast<std::uint32_t>(s.Int(0));
    list.entries.push_back(Withdrawal{s.Text(1), s.Text(2), s.Text(3), s.Real(4)});
  }
  return list;
}

}  // namespace auvmap::fieldserver
