#include "auvmap/common/journal.hpp"

#include <sqlite3.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/fnv.hpp"

namespace auvmap {
namespace {

void Fnv(std::uint64_t& h, const void* data, std::size_t n) { h = Fnv1a(data, n, h); }

// RAII for a prepared statement used once.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("journal: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return s_; }

 private:
  sqlite3_stmt* s_ = nullptr;
};

constexpr const char* kInsert =
    "INSERT OR IGNORE INTO measurement (origin, seq, t, px, py, pz, cxx, cxy, cxz, cyy, cyz, czz, value, r, chk, sig, "
    "lat, lon, received_t) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";

}  // namespace

std::uint64_t RowCheck(const PointMeasurement& m) {
  std::uint64_t h = kFnv1aBasis;
  Fnv(h, &m.origin, sizeof m.origin);
  Fnv(h, &m.seq, sizeof m.seq);
  Fnv(h, &m.t_s, sizeof m.t_s);
  Fnv(h, m.p_W.data(), 3 * sizeof(double));
  const double c[6] = {m.p_cov(0, 0), m.p_cov(0, 1), m.p_cov(0, 2), m.p_cov(1, 1), m.p_cov(1, 2), m.p_cov(2, 2)};
  Fnv(h, c, sizeof c);
  Fnv(h, &m.value, sizeof m.value);
  Fnv(h, &m.noise_variance, sizeof m.noise_variance);
  if (IsSigned(m)) Fnv(h, m.signature.data(), m.signature.size());  // unsigned rows keep their earlier check
  return h;
}

Journal::Journal(const std::string& path, bool full_sync) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw InputError("journal '" + path + "': cannot be opened: " + why);
  }
  sqlite3_busy_timeout(db_, 2000);
  try {
    Exec("PRAGMA journal_mode = WAL");
    Exec(full_sync ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
    Exec("CREATE TABLE IF NOT EXISTS measurement ("
         " origin INTEGER NOT NULL, seq INTEGER NOT NULL, t REAL NOT NULL,"
         " px REAL NOT NULL, py REAL NOT NULL, pz REAL NOT NULL,"
         " cxx REAL NOT NULL, cxy REAL NOT NULL, cxz REAL NOT NULL, cyy REAL NOT NULL, cyz REAL NOT NULL,"
         " czz REAL NOT NULL, value REAL NOT NULL, r REAL NOT NULL, chk INTEGER NOT NULL, sig BLOB,"
         " PRIMARY KEY (origin, seq)) WITHOUT ROWID");
    // A journal or store from before signatures, geodetic positions or
    // arrival times: add the columns (NULL: unsigned, not placed on the
    // Earth, or no arrival time said).
    bool has_sig = false, has_lat = false, has_lon = false, has_received = false;
    {
      Statement cols(db_, "PRAGMA table_info(measurement)");
      while (sqlite3_step(cols.get()) == SQLITE_ROW) {
        const std::string name = reinterpret_cast<const char*>(sqlite3_column_text(cols.get(), 1));
        has_sig = has_sig || name == "sig";
        has_lat = has_lat || name == "lat";
        has_lon = has_lon || name == "lon";
        has_received = has_received || name == "received_t";
      }
    }
    if (!has_sig) Exec("ALTER TABLE measurement ADD COLUMN sig BLOB");
    if (!has_lat) Exec("ALTER TABLE measurement ADD COLUMN lat REAL");
    if (!has_lon) Exec("ALTER TABLE measurement ADD COLUMN lon REAL");
    if (!has_received) Exec("ALTER TABLE measurement ADD COLUMN received_t REAL");
    Exec("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  } catch (const std::runtime_error& e) {
    sqlite3_close(db_);
    throw InputError("journal '" + path + "': " + e.what());
  }
  if (sqlite3_prepare_v2(db_, kInsert, -1, &insert_, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db_);
    sqlite3_close(db_);
    throw InputError("journal '" + path + "': not a measurement journal: " + why);
  }
}

void Journal::SetGeodeticOrigin(const GeodeticOrigin& origin) { frame_ = std::make_unique<LocalFrame>(origin); }

Journal::Journal(Journal&& other) noexcept
    : path_(std::move(other.path_)), db_(other.db_), insert_(other.insert_), frame_(std::move(other.frame_)) {
  other.db_ = nullptr;
  other.insert_ = nullptr;
}

Journal Journal::ReadOnly(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw InputError("journal '" + path + "': cannot be opened to read: " + why);
  }
  sqlite3_stmt* probe = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT origin, seq, chk, sig FROM measurement LIMIT 1", -1, &probe, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw InputError("journal '" + path + "': not a measurement journal: " + why);
  }
  sqlite3_finalize(probe);
  return Journal(path, db);
}

Journal::Journal(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}

Journal::~Journal() {
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
}

void Journal::Exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw std::runtime_error(why);
  }
}

bool Journal::Append(const PointMeasurement& m, std::optional<double> received_t_s) {
  if (insert_ == nullptr) throw std::runtime_error("journal '" + path_ + "': opened to read only");
  sqlite3_stmt* s = insert_;
  sqlite3_reset(s);
  sqlite3_bind_int(s, 1, m.origin);
  sqlite3_bind_int64(s, 2, static_cast<sqlite3_int64>(m.seq));
  const double v[12] = {m.t_s,         m.p_W.x(),     m.p_W.y(),     m.p_W.z(),     m.p_cov(0, 0), m.p_cov(0, 1),
                        m.p_cov(0, 2), m.p_cov(1, 1), m.p_cov(1, 2), m.p_cov(2, 2), m.value,       m.noise_variance};
  for (int i = 0; i < 12; ++i) sqlite3_bind_double(s, 3 + i, v[i]);
  sqlite3_bind_int64(s, 15, static_cast<sqlite3_int64>(RowCheck(m)));
  if (IsSigned(m))
    sqlite3_bind_blob(s, 16, m.signature.data(), static_cast<int>(m.signature.size()), SQLITE_STATIC);
  else
    sqlite3_bind_null(s, 16);
  if (frame_) {
    const auto [lat, lon] = frame_->ToGeodetic(m.p_W);
    sqlite3_bind_double(s, 17, lat);
    sqlite3_bind_double(s, 18, lon);
  } else {
    sqlite3_bind_null(s, 17);
    sqlite3_bind_null(s, 18);
  }
  if (received_t_s)
    sqlite3_bind_double(s, 19, *received_t_s);
  else
    sqlite3_bind_null(s, 19);
  if (sqlite3_step(s) != SQLITE_DONE) throw std::runtime_error("journal '" + path_ + "': " + sqlite3_errmsg(db_));
  return sqlite3_changes(db_) == 1;
}

template <typename Fn>
auto Journal::InTransaction(Fn&& fn) {
  Exec("BEGIN");
  try {
    auto result = fn();
    Exec("COMMIT");
    return result;
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::size_t Journal::Append(const std::vector<PointMeasurement>& batch, std::optional<double> received_t_s) {
  return InTransaction([&] {
    std::size_t n = 0;
    for (const auto& m : batch) n += Append(m, received_t_s) ? 1 : 0;
    return n;
  });
}

bool Journal::AppendOwn(const PointMeasurement& m, std::uint64_t sample_seq) {
  return InTransaction([&] {
    const bool fresh = Append(m, m.t_s);
    SetMeta("last_sample_seq", std::to_string(sample_seq));
    return fresh;
  });
}

std::uint64_t Journal::LastSampleSeq() const {
  const std::string v = Meta("last_sample_seq");
  if (v.empty()) return 0;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
  if (errno != 0 || end == v.c_str() || *end != '\0' || v[0] == '-')
    throw InputError("journal '" + path_ + "': meta last_sample_seq = '" + v + "': must be a whole number");
  return n;
}

JournalLoad Journal::Load() const {
  JournalLoad out;
  Statement q(db_,
              "SELECT origin, seq, t, px, py, pz, cxx, cxy, cxz, cyy, cyz, czz, value, r, chk, sig FROM measurement "
              "ORDER BY origin, seq");
  while (sqlite3_step(q.get()) == SQLITE_ROW) {
    sqlite3_stmt* s = q.get();
    PointMeasurement m;
    const sqlite3_int64 origin = sqlite3_column_int64(s, 0);
    const sqlite3_int64 seq = sqlite3_column_int64(s, 1);
    if (origin < 0 || origin > 65535 || seq <= 0) {
      ++out.skipped;
      continue;
    }
    m.origin = static_cast<std::uint16_t>(origin);
    m.seq = static_cast<std::uint64_t>(seq);
    double v[12];
    for (int i = 0; i < 12; ++i) v[i] = sqlite3_column_double(s, 2 + i);
    m.t_s = v[0];
    m.p_W = Vector3(v[1], v[2], v[3]);
    m.p_cov << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
    m.value = v[10];
    m.noise_variance = v[11];
    if (sqlite3_column_type(s, 15) == SQLITE_BLOB) {
      if (sqlite3_column_bytes(s, 15) != static_cast<int>(m.signature.size())) {
        ++out.skipped;
        continue;
      }
      std::memcpy(m.signature.data(), sqlite3_column_blob(s, 15), m.signature.size());
    }
    if (static_cast<std::uint64_t>(sqlite3_column_int64(s, 14)) != RowCheck(m)) {
      ++out.skipped;
      continue;
    }
    out.measurements.push_back(m);
  }
  return out;
}

std::uint64_t Journal::HighestSeq(std::uint16_t origin) const {
  Statement q(db_, "SELECT MAX(seq) FROM measurement WHERE origin = ?");
  sqlite3_bind_int(q.get(), 1, origin);
  if (sqlite3_step(q.get()) != SQLITE_ROW || sqlite3_column_type(q.get(), 0) == SQLITE_NULL) return 0;
  return static_cast<std::uint64_t>(sqlite3_column_int64(q.get(), 0));
}

std::uint64_t Journal::Count() const {
  Statement q(db_, "SELECT COUNT(*) FROM measurement");
  return sqlite3_step(q.get()) == SQLITE_ROW ? static_cast<std::uint64_t>(sqlite3_column_int64(q.get(), 0)) : 0;
}

void Journal::SetMeta(const std::string& key, const std::string& value) {
  Statement q(db_, "INSERT INTO meta (key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value");
  sqlite3_bind_text(q.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q.get(), 2, value.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(q.get()) != SQLITE_DONE) throw std::runtime_error("journal '" + path_ + "': " + sqlite3_errmsg(db_));
}

std::string Journal::Meta(const std::string& key) const {
  Statement q(db_, "SELECT value FROM meta WHERE key = ?");
  sqlite3_bind_text(q.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(q.get()) != SQLITE_ROW) return "";
  return reinterpret_cast<const char*>(sqlite3_column_text(q.get(), 0));
}

}  // namespace auvmap
