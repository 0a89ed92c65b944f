#pragma once
/// \file
/// Journal: the durable record of every measurement a participant holds,
/// kept in an SQLite database in WAL mode (one file plus its -wal and -shm
/// companions while open).
///
/// Each measurement is one row keyed by (origin, seq); appending a held key
/// changes nothing (idempotent), so replays and repair answers can be
/// written blindly. Every row carries a 64-bit FNV-1a check of its fields;
/// on loading, a row whose check fails (damaged storage, a hand edit) is
/// skipped and counted, never applied. A write torn by a crash or power loss
/// is SQLite's to detect: the WAL's frame checksums end recovery at the last
/// complete transaction, so the journal reopens with every measurement
/// committed before it.
///
/// Durability: `synchronous = NORMAL` (a commit survives a process crash
/// at once and a power loss from the next checkpoint on) by default, `FULL`
/// for a commit that survives power loss at once.
///
/// Where the mission is placed on the Earth (SetGeodeticOrigin), each row
/// also holds its position's latitude and longitude (`lat`, `lon`, WGS84
/// degrees, by GeographicLib from the local frame): derived for the
/// scientists who read the file, not part of the row's check; NULL
/// otherwise.
///
/// Each row also says when this copy received it (`received_t`, mission
/// seconds on the holder's clock: an own measurement when it was taken, a
/// peer's or the field server's copy at the clock step it arrived), so
/// how long the fleet's measurements took to reach each holder, the shore
/// above all, can be read off the files; not part of the row's check, as
/// each copy has its own. NULL: the writer did not say (rows from before).
///
/// Thread safety: none; one journal per process and file.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/local_frame.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace auvmap {

struct JournalLoad {
  std::vector<PointMeasurement> measurements;  ///< in (origin, seq) order
  std::uint64_t skipped = 0;                   ///< rows whose check failed
};

class Journal {
 public:
  /// Opens or creates the journal. \throws InputError naming the file and
  /// SQLite's reason when it cannot be opened or is not a journal.
  explicit Journal(const std::string& path, bool full_sync = false);
  /// Opens an existing journal or store to read only (a finished
  /// mission's record: nothing is created or changed). \throws InputError
  /// naming the file when it does not exist or is not a journal.
  static Journal ReadOnly(const std::string& path);
  Journal(Journal&& other) noexcept;
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  Journal& operator=(Journal&&) = delete;

  /// Appends one measurement received at `received_t_s` (mission time;
  /// none: NULL); false when (origin, seq) was already held.
  /// \throws std::runtime_error when the disk write fails.
  bool Append(const PointMeasurement& m, std::optional<double> received_t_s = std::nullopt);
  /// Appends many in one transaction; returns how many were new.
  std::size_t Append(const std::vector<PointMeasurement>& batch, std::optional<double> received_t_s = std::nullopt);
  /// Appends an own measurement (received when it was taken) and the seq
  /// of the sensor sample it was made from, in one transaction, so a
  /// restart neither loses nor repeats a sample.
  bool AppendOwn(const PointMeasurement& m, std::uint64_t sample_seq);
  /// The sample seq of the last AppendOwn (0: none).
  std::uint64_t LastSampleSeq() const;

  /// Every intact row.
  JournalLoad Load() const;
  /// Highest seq stored for an origin (0: none).
  std::uint64_t HighestSeq(std::uint16_t origin) const;
  std::uint64_t Count() const;

  /// Rows appended from now on carry their latitude and longitude.
  void SetGeodeticOrigin(const GeodeticOrigin& origin);
  /// A free-form value kept beside the measurements (mission, vehicle id).
  void SetMeta(const std::string& key, const std::string& value);
  std::string Meta(const std::string& key) const;

  const std::string& path() const { return path_; }

 private:
  void Exec(const char* sql) const;
  // Runs fn between BEGIN and COMMIT; rolls back and rethrows on failure.
  template <typename Fn>
  auto InTransaction(Fn&& fn);
  Journal(std::string path, sqlite3* db);  // read only: no insert statement
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  std::unique_ptr<LocalFrame> frame_;  // set: rows carry lat and lon
};

/// The meta key of the withdrawal list a journal's owner honoured
/// (FormatWithdrawals): its withdrawn measurements stay in the journal, in
/// no map; a replay leaves them out the same way.
inline constexpr const char* kWithdrawalsMeta = "withdrawals";

/// The check a row carries: FNV-1a 64 over the fields' bytes.
std::uint64_t RowCheck(const PointMeasurement& m);

}  // namespace auvmap
