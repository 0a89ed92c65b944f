// The journal on real files: round trips bit for bit, idempotent appends,
// survival of a killed writer and of a torn WAL frame, damaged rows skipped.
#include <gtest/gtest.h>

#include <sqlite3.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/journal.hpp"
#include "auvmap/common/measurement_log.hpp"

namespace auvmap {
namespace {

namespace fs = std::filesystem;

class JournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("auvmap-journal-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

PointMeasurement Sample(std::uint16_t origin, std::uint64_t seq) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = 0.1 * static_cast<double>(seq) + 1.0 / 3.0;
  m.p_W = Vector3(1.0 / 7.0 + static_cast<double>(seq), -2.5, 3.0 + 1e-17);
  m.p_cov << 0.3, 0.1, 0.01, 0.1, 0.2, 0.02, 0.01, 0.02, 0.01;
  m.value = 10.0 + std::sin(static_cast<double>(seq));
  m.noise_variance = 0.01;
  return m;
}

TEST_F(JournalTest, RoundTripsBitForBitAndAppendsOnce) {
  {
    Journal j(Path("a.db"));
    EXPECT_TRUE(j.Append(Sample(3, 1)));
    EXPECT_FALSE(j.Append(Sample(3, 1)));
    std::vector<PointMeasurement> batch;
    for (std::uint64_t s = 2; s <= 50; ++s) batch.push_back(Sample(3, s));
    batch.push_back(Sample(3, 10));  // already in the batch
    EXPECT_EQ(j.Append(batch), 49u);
    j.Append(Sample(1, 7));
    j.SetMeta("vehicle", "3");
    EXPECT_EQ(j.HighestSeq(3), 50u);
    EXPECT_EQ(j.HighestSeq(9), 0u);
  }
  Journal j(Path("a.db"));  // reopened
  const JournalLoad l = j.Load();
  EXPECT_EQ(l.skipped, 0u);
  ASSERT_EQ(l.measurements.size(), 51u);
  EXPECT_EQ(l.measurements[0].origin, 1);  // (origin, seq) order
  EXPECT_TRUE(SameMeasurement(l.measurements[1], Sample(3, 1)));
  EXPECT_TRUE(SameMeasurement(l.measurements[50], Sample(3, 50)));
  EXPECT_EQ(j.Meta("vehicle"), "3");
  EXPECT_EQ(j.Meta("nothing"), "");
  EXPECT_EQ(j.Count(), 51u);
}

TEST_F(JournalTest, SignaturesArePassedOnUnchanged) {
  PointMeasurement signed_m = Sample(2, 1);
  for (std::size_t i = 0; i < signed_m.signature.size(); ++i) signed_m.signature[i] = static_cast<std::uint8_t>(3 * i + 1);
  {
    Journal j(Path("s.db"));
    j.Append(signed_m);
    j.Append(Sample(2, 2));  // unsigned
  }
  const JournalLoad l = Journal(Path("s.db")).Load();
  ASSERT_EQ(l.measurements.size(), 2u);
  EXPECT_EQ(l.measurements[0].signature, signed_m.signature);
  EXPECT_EQ(l.measurements[1].signature, PointMeasurement{}.signature);
  // A changed signature fails the row's check like any other damage.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("s.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE measurement SET sig = zeroblob(64) WHERE seq = 1", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  EXPECT_EQ(Journal(Path("s.db")).Load().skipped, 1u);
}

TEST_F(JournalTest, AJournalFromBeforeSignaturesIsOpenedAndKept) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("old.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE measurement (origin INTEGER NOT NULL, seq INTEGER NOT NULL, t REAL NOT NULL,"
                         " px REAL NOT NULL, py REAL NOT NULL, pz REAL NOT NULL, cxx REAL NOT NULL, cxy REAL NOT NULL,"
                         " cxz REAL NOT NULL, cyy REAL NOT NULL, cyz REAL NOT NULL, czz REAL NOT NULL, value REAL NOT NULL,"
                         " r REAL NOT NULL, chk INTEGER NOT NULL, PRIMARY KEY (origin, seq)) WITHOUT ROWID",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  const PointMeasurement m = Sample(4, 1);
  const std::string insert = "INSERT INTO measurement VALUES (4, 1, " + std::to_string(m.t_s) + ", 0, 0, 0, 1, 0, 0, 1, 0, 1, 10, 0.01, 0)";
  ASSERT_EQ(sqlite3_exec(db, insert.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  Journal j(Path("old.db"));  // adds the column
  EXPECT_EQ(j.Count(), 1u);
  EXPECT_TRUE(j.Append(Sample(4, 2)));
  const JournalLoad l = j.Load();
  EXPECT_EQ(l.skipped, 1u);  // the hand-made row's check is 0, not its checksum
  ASSERT_EQ(l.measurements.size(), 1u);
  EXPECT_TRUE(SameMeasurement(l.measurements[0], Sample(4, 2)));
}

// Placed on the Earth, every row also carries its latitude and longitude
// (GeographicLib's, through the local frame); the measurement and its
// check are as before, and a journal without an origin leaves them NULL.
TEST_F(JournalTest, RowsCarryLatitudeAndLongitudeWhereTheMissionIsPlaced) {
  const GeodeticOrigin origin{41.52, -70.67};
  {
    Journal j(Path("geo.db"));
    EXPECT_TRUE(j.Append(Sample(1, 1)));
    j.SetGeodeticOrigin(origin);
    EXPECT_TRUE(j.Append(Sample(1, 2)));
    const JournalLoad l = j.Load();
    EXPECT_EQ(l.skipped, 0u);
    ASSERT_EQ(l.measurements.size(), 2u);
    EXPECT_TRUE(SameMeasurement(l.measurements[1], Sample(1, 2)));
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("geo.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT seq, lat, lon FROM measurement ORDER BY seq", -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_type(q, 1), SQLITE_NULL);  // before the origin was set
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  const LocalFrame frame(origin);
  const auto [lat, lon] = frame.ToGeodetic(Sample(1, 2).p_W);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(q, 1), lat);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(q, 2), lon);
  // Within a millimetre of the closed form on the ellipsoid (1 m north
  // is 1 / M radians of latitude).
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f), phi = origin.lat_deg * M_PI / 180.0;
  const double w = 1 - e2 * std::sin(phi) * std::sin(phi), m = a * (1 - e2) / std::pow(w, 1.5), n = a / std::sqrt(w);
  EXPECT_NEAR(lat, origin.lat_deg + Sample(1, 2).p_W.x() / m * 180.0 / M_PI, 1e-3 / m * 180.0 / M_PI);
  EXPECT_NEAR(lon, origin.lon_deg + Sample(1, 2).p_W.y() / (n * std::cos(phi)) * 180.0 / M_PI, 1e-3 / n * 180.0 / M_PI);
  sqlite3_finalize(q);
  sqlite3_close(db);
}

// Each copy says when it received a row: an own measurement when it was
// taken, a batch at the time given, a row appended without one NULL. The
// time is the copy's, not the measurement's: not in the check, and a row
// held already keeps its first arrival.
TEST_F(JournalTest, RowsSayWhenThisCopyReceivedThem) {
  {
    Journal j(Path("r.db"));
    j.AppendOwn(Sample(1, 1), 1);
    EXPECT_EQ(j.Append(std::vector<PointMeasurement>{Sample(2, 1), Sample(2, 2)}, 42.0), 2u);
    EXPECT_TRUE(j.Append(Sample(3, 1)));
    EXPECT_FALSE(j.Append(Sample(2, 1), 99.0));
    EXPECT_EQ(j.Load().skipped, 0u);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("r.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT origin, seq, received_t FROM measurement ORDER BY origin, seq", -1, &q, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(q, 2), Sample(1, 1).t_s);
  for (int seq = 1; seq <= 2; ++seq) {
    ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_int(q, 1), seq);
    EXPECT_DOUBLE_EQ(sqlite3_column_double(q, 2), 42.0);
  }
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_type(q, 2), SQLITE_NULL);
  sqlite3_finalize(q);
  sqlite3_close(db);
}

TEST_F(JournalTest, OwnMeasurementsRememberTheirSample) {
  {
    Journal j(Path("o.db"));
    EXPECT_EQ(j.LastSampleSeq(), 0u);
    j.AppendOwn(Sample(1, 1), 17);
    j.AppendOwn(Sample(1, 2), 18);
  }
  Journal j(Path("o.db"));
  EXPECT_EQ(j.LastSampleSeq(), 18u);
  EXPECT_EQ(j.HighestSeq(1), 2u);
}

TEST_F(JournalTest, DamagedRowIsSkippedAndCounted) {
  {
    Journal j(Path("d.db"));
    for (std::uint64_t s = 1; s <= 5; ++s) j.Append(Sample(2, s));
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("d.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE measurement SET value = 99 WHERE seq = 3", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  Journal j(Path("d.db"));
  const JournalLoad l = j.Load();
  EXPECT_EQ(l.skipped, 1u);
  ASSERT_EQ(l.measurements.size(), 4u);
  for (const auto& m : l.measurements) EXPECT_NE(m.seq, 3u);
}

TEST_F(JournalTest, AKilledWriterLeavesEveryCommittedMeasurement) {
  const std::string path = Path("k.db");
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipefd[0]);
    Journal j(path);
    for (std::uint64_t s = 1;; ++s) {
      j.Append(Sample(5, s));
      if (s == 200) {
        const char c = 'x';
        if (::write(pipefd[1], &c, 1) != 1) ::_exit(3);
      }
    }
  }
  ::close(pipefd[1]);
  char c = 0;
  ASSERT_EQ(::read(pipefd[0], &c, 1), 1);  // at least 200 committed
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(pipefd[0]);
  ASSERT_TRUE(WIFSIGNALED(status));
  Journal j(path);
  const JournalLoad l = j.Load();
  EXPECT_EQ(l.skipped, 0u);
  ASSERT_GE(l.measurements.size(), 200u);
  for (std::size_t i = 0; i < l.measurements.size(); ++i) {
    EXPECT_EQ(l.measurements[i].seq, i + 1);  // no gaps, nothing torn
    EXPECT_TRUE(SameMeasurement(l.measurements[i], Sample(5, i + 1)));
  }
  EXPECT_EQ(j.HighestSeq(5), l.measurements.size());  // where a restarted agent continues
}

TEST_F(JournalTest, ATornWalFrameEndsRecoveryAtTheLastWholeCommit) {
  const std::string path = Path("t.db");
  Journal j(path);
  for (std::uint64_t s = 1; s <= 40; ++s) j.Append(Sample(4, s));
  // A crash image: the database and its WAL as they are on disk now, with
  // the WAL's last frame cut in half.
  const std::string copy = Path("crash.db");
  fs::copy_file(path, copy);
  fs::copy_file(path + "-wal", copy + "-wal");
  const auto wal_size = fs::file_size(copy + "-wal");
  ASSERT_GT(wal_size, 4096u);
  fs::resize_file(copy + "-wal", wal_size - 2000);
  Journal torn(copy);
  const JournalLoad l = torn.Load();
  EXPECT_EQ(l.skipped, 0u);
  EXPECT_GE(l.measurements.size(), 30u);
  EXPECT_LT(l.measurements.size(), 40u);
  for (std::size_t i = 0; i < l.measurements.size(); ++i) EXPECT_EQ(l.measurements[i].seq, i + 1);
  EXPECT_TRUE(torn.Append(Sample(4, 41)));  // and it takes new ones
}

TEST_F(JournalTest, AFileThatIsNotAJournalIsAnInputError) {
  {
    std::ofstream f(Path("bad.db"));
    f << "this is not a database, just some text that is long enough to be looked at\n";
  }
  try {
    Journal j(Path("bad.db"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("journal '" + Path("bad.db") + "'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Journal(Path("no/such/dir/x.db")), InputError);
}

// A finished mission's record, read only: nothing created, nothing changed.
TEST_F(JournalTest, ARecordOpenedToReadIsNeitherCreatedNorChanged) {
  try {
    Journal::ReadOnly(Path("missing.db"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("journal '" + Path("missing.db") + "': cannot be opened to read"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(Path("missing.db")));
  {
    Journal j(Path("a.db"));
    for (std::uint64_t s = 1; s <= 5; ++s) j.Append(Sample(2, s));
    j.SetMeta("vehicle_id", "2");
  }
  const auto size = fs::file_size(Path("a.db"));
  Journal r = Journal::ReadOnly(Path("a.db"));
  const JournalLoad l = r.Load();
  ASSERT_EQ(l.measurements.size(), 5u);
  EXPECT_TRUE(SameMeasurement(l.measurements[4], Sample(2, 5)));
  EXPECT_EQ(r.Meta("vehicle_id"), "2");
  EXPECT_THROW(r.Append(Sample(2, 6)), std::runtime_error);
  EXPECT_EQ(r.Count(), 5u);
  EXPECT_EQ(fs::file_size(Path("a.db")), size);
  {
    std::ofstream f(Path("text.db"));
    f << "not a database at all, but long enough to be read as a header of one\n";
  }
  EXPECT_THROW(Journal::ReadOnly(Path("text.db")), InputError);
}

}  // namespace
}  // namespace auvmap
