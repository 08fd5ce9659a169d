// The store: round trip, WAL, migration of a v1 file, bad files, retention, and a SIGKILL of
// a writer mid-write.
#include "catenary/history/store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include "child_process.h"
#include "history_test_support.h"
#include "mosquitto_broker.h"
#include "text_file.h"

namespace catenary::history {
namespace {

using testing::make_trip;

std::unique_ptr<Store> open_rw(const std::string& file) {
  std::string error;
  auto s = Store::open(file, OpenMode::kReadWrite, &error);
  EXPECT_TRUE(s) << error;
  return s;
}

std::string open_error(const std::string& file, OpenMode mode) {
  std::string error;
  auto s = Store::open(file, mode, &error);
  EXPECT_FALSE(s) << file;
  return error;
}

// Raw SQL on a file, outside the store (a different program touching the file).
void raw_sql(const std::string& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string text = message ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << text;
}

TEST(Store, ATripComesBackAsWritten) {
  test::TempDir dir("history-store");
  auto s = open_rw(dir.file("h.db"));
  ASSERT_TRUE(s);
  const TripRecord in = make_trip(3);
  const auto id = s->add_trip(in);
  ASSERT_TRUE(id) << s->error();
  EXPECT_EQ(*id, 1);
  const auto out = s->trip(*id);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->trip.start_t_s, in.trip.start_t_s);
  EXPECT_EQ(out->trip.direction, in.trip.direction);
  EXPECT_EQ(out->trip.source, "speed");
  EXPECT_FALSE(out->trip.degraded);
  ASSERT_EQ(out->ropes.size(), 4u);
  EXPECT_EQ(out->ropes[2].b_mean, in.ropes[2].b_mean);
  EXPECT_FALSE(out->ropes[2].measured_max_mm);  // null stays null, not 0
  ASSERT_EQ(out->wheels.size(), 5u);
  EXPECT_EQ(out->wheels.back().wheel, "drum");
  EXPECT_EQ(out->harmonics.size(), in.harmonics.size());
  ASSERT_EQ(out->alarms.size(), 1u);
  EXPECT_EQ(out->alarms[0].event_id, 1003u);
  EXPECT_EQ(s->integrity_check(), "ok");
}

// A transition is kept once per event identity (installation_id, run, id): delivery is at
// least once, so the same one again is dropped, but a new state directory (another
// installation) counting from 1 again, or a run whose ids went back, is not a duplicate.
TEST(Store, AlarmTransitionsAreKeyedByTheirEventIdentity) {
  test::TempDir dir("history-store");
  auto s = open_rw(dir.file("h.db"));
  ASSERT_TRUE(s);
  auto event = [](std::string installation, std::int64_t run, std::uint64_t id, double t) {
    AlarmEventRecord a;
    a.installation_id = std::move(installation);
    a.run = run;
    a.event_id = id;
    a.t_s = t;
    a.type = "imbalance";
    a.subject = "rope-1";
    return a;
  };
  const std::string a(32, 'a'), b(32, 'b');
  ASSERT_TRUE(s->add_alarm_events({event(a, 1, 1, 100), event(a, 1, 2, 101)})) << s->error();
  ASSERT_TRUE(s->add_alarm_events({event(a, 1, 2, 101), event(b, 1, 1, 200), event(a, 2, 1, 300)})) << s->error();
  const auto all = s->alarm_events();
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[1].installation_id, a);
  EXPECT_EQ(all[1].event_id, 2u);
  EXPECT_EQ(all[2].installation_id, b);
  EXPECT_EQ(all[2].event_id, 1u);
  EXPECT_EQ(all[3].run, 2);
}

TEST(Store, UsesTheWalJournalAndFullSynchronousCommits) {
  test::TempDir dir("history-store");
  const std::string file = dir.file("h.db");
  ASSERT_TRUE(open_rw(file));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");  // persistent in the file
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), kSchemaVersion);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

// A database as version 1 of the schema wrote it (the SQL of that release, kept here as the
// fixture, independent of the code's migration list).
constexpr const char* kVersion1 = R"sql(
PRAGMA application_id = 1128354888;
CREATE TABLE trips (id INTEGER PRIMARY KEY, start_t REAL NOT NULL, end_t REAL NOT NULL, cruise_start_t REAL,
  cruise_end_t REAL, direction TEXT, load TEXT, cruise_speed_m_per_s REAL, accel_m_per_s2 REAL, decel_m_per_s2 REAL,
  distance_m REAL, mean_tension_n REAL);
CREATE INDEX trips_end_t ON trips(end_t);
CREATE TABLE trip_ropes (trip_id INTEGER NOT NULL REFERENCES trips(id) ON DELETE CASCADE, rope INTEGER NOT NULL,
  b_mean REAL, b_min REAL, b_max REAL, tension_mean_n REAL, f1_hz REAL, f2_hz REAL, resonance_margin_pct REAL,
  predicted_max_mm REAL, PRIMARY KEY (trip_id, rope));
CREATE TABLE trip_harmonics (trip_id INTEGER NOT NULL REFERENCES trips(id) ON DELETE CASCADE, wheel TEXT NOT NULL,
  harmonic INTEGER NOT NULL, amplitude_mm REAL NOT NULL, phase_deg REAL, PRIMARY KEY (trip_id, wheel, harmonic));
CREATE TABLE alarm_events (event_id INTEGER PRIMARY KEY, trip_id INTEGER REFERENCES trips(id) ON DELETE SET NULL,
  t REAL NOT NULL, type TEXT NOT NULL, subject TEXT NOT NULL, from_state TEXT, to_state TEXT, cause TEXT, severity TEXT,
  value REAL, limit_value REAL, unit TEXT, message TEXT);
CREATE INDEX alarm_events_t ON alarm_events(t);
CREATE TABLE baseline (trip_id INTEGER PRIMARY KEY REFERENCES trips(id) ON DELETE CASCADE, marked_t REAL NOT NULL, marked_by TEXT);
CREATE TABLE settings (key TEXT PRIMARY KEY, value);
INSERT INTO trips VALUES (1, 1765650010, 1765650093, 1765650022, 1765650081, 'down', 'empty', 9.47, 0.75, 0.75, 670, 129500);
INSERT INTO trip_ropes VALUES (1, 1, 1.02, 1.0, 1.04, 132000, 1.47, 2.94, 6.5, 12.5);
INSERT INTO trip_ropes VALUES (1, 2, 0.98, 0.96, 1.0, 127000, 1.44, 2.88, 4.0, 20.0);
INSERT INTO trip_harmonics VALUES (1, 'sheave-2', 2, 2.51, 60);
INSERT INTO baseline VALUES (1, 1765650100, 'engineer');
INSERT INTO alarm_events VALUES (17, 1, 1765650050, 'imbalance', 'rope-1', 'normal', 'unack_active', 'condition',
  'warning', 8.1, 7.5, '%', 'b = 1.081');
PRAGMA user_version = 1;
)sql";

TEST(Store, AVersion1FileIsReadAndMigratedByThisVersion) {
  test::TempDir dir("history-store");
  const std::string file = dir.file("v1.db");
  raw_sql(file, kVersion1);
  {
    // Read-only first: through a migrated copy, the file keeps its version.
    std::string error;
    auto ro = Store::open(file, OpenMode::kReadOnly, &error);
    ASSERT_TRUE(ro) << error;
    EXPECT_EQ(ro->found_schema_version(), 1);
    const auto trips = ro->trips();
    ASSERT_EQ(trips.size(), 1u);
    EXPECT_EQ(trips[0].ropes[1].b_mean, 0.98);
    EXPECT_FALSE(trips[0].ropes[1].measured_max_mm);
    EXPECT_TRUE(trips[0].trip.source.empty());
  }
  {
    auto rw = open_rw(file);
    ASSERT_TRUE(rw);
    EXPECT_EQ(rw->found_schema_version(), 1);
    auto t = rw->trip(1);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->ropes[0].f1_hz, 1.47);
    EXPECT_EQ(t->harmonics.at(0).amplitude_mm, 2.51);
    ASSERT_EQ(rw->baseline().size(), 1u);
    EXPECT_EQ(rw->baseline()[0].by, "engineer");
    EXPECT_EQ(rw->baseline()[0].source, "command");  // the default the migration gives old marks
    // The old transition keeps its row, keyed ('', 0, 17): the file had no event identity.
    const auto old_events = rw->alarm_events();
    ASSERT_EQ(old_events.size(), 1u);
    EXPECT_EQ(old_events[0].event_id, 17u);
    EXPECT_EQ(old_events[0].installation_id, "");
    EXPECT_EQ(old_events[0].run, 0);
    EXPECT_EQ(old_events[0].message, "b = 1.081");
    EXPECT_EQ(rw->trip(1)->alarms.size(), 1u);
    // New trips go in with the new columns.
    TripRecord n = make_trip(1);
    n.ropes[0].measured_max_mm = 42;
    const auto id = rw->add_trip(n);
    ASSERT_TRUE(id) << rw->error();
    EXPECT_EQ(*id, 2);
    EXPECT_EQ(rw->trip(2)->ropes[0].measured_max_mm, 42);
    EXPECT_EQ(rw->integrity_check(), "ok");
  }
  auto again = open_rw(file);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->found_schema_version(), kSchemaVersion);
}

TEST(Store, BadFilesAreRefusedWithAMessageNamingTheFile) {
  test::TempDir dir("history-store");
  const std::string text = dir.file("notes.txt");
  ASSERT_TRUE(test::write_text(text, "this is not a database, it is a text file of some length\n"));
  for (OpenMode mode : {OpenMode::kReadWrite, OpenMode::kReadOnly}) {
    const std::string e = open_error(text, mode);
    EXPECT_EQ(e.rfind(text + ": not an SQLite database", 0), 0u) << e;
  }

  const std::string newer = dir.file("newer.db");
  ASSERT_TRUE(open_rw(newer));
  raw_sql(newer, "PRAGMA user_version = 7");
  for (OpenMode mode : {OpenMode::kReadWrite, OpenMode::kReadOnly})
    EXPECT_EQ(open_error(newer, mode), newer + ": history schema version 7 is newer than this program reads (1.." +
                                           std::to_string(kSchemaVersion) + "): use a newer catenaryd");

  const std::string other = dir.file("other.db");
  raw_sql(other, "CREATE TABLE t (x)");
  EXPECT_EQ(open_error(other, OpenMode::kReadWrite).rfind(other + ": an SQLite database, but not a catenaryd trip history", 0), 0u);

  const std::string missing = dir.file("missing.db");
  EXPECT_EQ(open_error(missing, OpenMode::kReadOnly), missing + ": no such file");

  if (::geteuid() != 0) {  // root writes read-only files anyway
    const std::string ro = dir.file("ro.db");
    ASSERT_TRUE(open_rw(ro));
    ASSERT_EQ(::chmod(ro.c_str(), 0444), 0);
    EXPECT_EQ(open_error(ro, OpenMode::kReadWrite),
              ro + ": the file is read-only: the history cannot be written there (check its permissions)");
  }
  // A read-only connection refuses writes with the file's name.
  const std::string good = dir.file("good.db");
  ASSERT_TRUE(open_rw(good));
  std::string error;
  auto reader = Store::open(good, OpenMode::kReadOnly, &error);
  ASSERT_TRUE(reader) << error;
  EXPECT_FALSE(reader->add_trip(make_trip(0)));
  EXPECT_EQ(reader->error().rfind(good + ": ", 0), 0u) << reader->error();
  // A directory.
  EXPECT_EQ(open_error(dir.path(), OpenMode::kReadWrite), dir.path() + ": is a directory, not a history file");
}

TEST(Store, RetentionByAgeDropsTheOldestTripsButKeepsTheBaseline) {
  test::TempDir dir("history-store");
  auto s = open_rw(dir.file("h.db"));
  ASSERT_TRUE(s);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(s->add_trip(make_trip(i)));
  ASSERT_TRUE(s->add_baseline(2, "engineer", "command", 0));
  // Trips end 100 s apart; keep those that ended within 1000 s of the newest (trip 19).
  const double newest_end = make_trip(19).trip.end_t_s;
  const auto r = s->apply_retention({.max_age_days = 1000.0 / 86400.0, .max_size_mib = std::nullopt}, newest_end);
  ASSERT_TRUE(r) << s->error();
  const auto left = s->trips();
  std::vector<std::int64_t> ids;
  for (const auto& t : left) ids.push_back(t.id);
  // Trip i ends at 100 i + 80 s; the newest (19) at 1980 s: end >= 980 s keeps trips 9..19
  // (ids 10..20), and the baseline trip 2 stays.
  std::vector<std::int64_t> expected{2};
  for (std::int64_t id = 10; id <= 20; ++id) expected.push_back(id);
  EXPECT_EQ(ids, expected);
  EXPECT_EQ(r->trips_dropped, 8u);
  // Alarm transitions before the oldest trip kept are gone with the trips, but for the
  // baseline trip's own: 11 + 1.
  EXPECT_EQ(s->alarm_events().size(), 12u);
  EXPECT_EQ(s->integrity_check(), "ok");
}

TEST(Store, RetentionBySizeKeepsTheFileUnderTheLimitOldestFirst) {
  test::TempDir dir("history-store");
  const std::string file = dir.file("h.db");
  auto s = open_rw(file);
  ASSERT_TRUE(s);
  const RetentionOptions limit{.max_age_days = std::nullopt, .max_size_mib = 0.25};
  for (int i = 0; i < 400; ++i) {
    TripRecord t = make_trip(i, 12);
    ASSERT_TRUE(s->add_trip(t)) << s->error();
    ASSERT_TRUE(s->apply_retention(limit, t.trip.end_t_s)) << s->error();
  }
  EXPECT_LE(s->used_bytes(), 0.25 * 1024 * 1024);
  const auto left = s->trips();
  ASSERT_GT(left.size(), 10u);
  EXPECT_LT(left.size(), 400u);
  // The newest, without holes: the oldest went first.
  EXPECT_EQ(left.back().id, 400);
  EXPECT_EQ(left.front().id, 400 - static_cast<std::int64_t>(left.size()) + 1);
  // Pages were given back: the file (after the WAL's checkpoint) is near the limit, not 400 trips.
  EXPECT_LE(std::filesystem::file_size(file), static_cast<std::uintmax_t>(0.25 * 1024 * 1024 * 1.5));
}

TEST(Store, ASigkillMidWriteLeavesASoundDatabaseMissingAtMostTheTripUnderWay) {
  test::TempDir dir("history-crash");
  for (int round = 0; round < 5; ++round) {
    const std::string file = dir.file("crash-" + std::to_string(round) + ".db");
    const std::string log = dir.file("writer-" + std::to_string(round) + ".log");
    test::ChildProcess writer({HISTORY_CRASH_WRITER, file}, test::ChildProcess::Output{log, dir.file("err.log"), true});
    ASSERT_TRUE(writer.started());
    ASSERT_TRUE(writer.log_contains("committed 3\n", std::chrono::seconds(60))) << writer.log();
    // Kill at a different moment each round, while it writes.
    std::this_thread::sleep_for(std::chrono::milliseconds(37 * round + 11));
    writer.signal(SIGKILL);
    writer.wait(std::chrono::seconds(10));
    // The last commit it reported.
    const std::string out = test::read_text(log);
    const auto pos = out.rfind("committed ");
    ASSERT_NE(pos, std::string::npos);
    const long reported = std::stol(out.substr(pos + 10));

    auto s = open_rw(file);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->integrity_check(), "ok");
    const std::int64_t count = s->trip_count();
    // Every reported commit is there; at most one more (committed but not yet printed).
    EXPECT_GE(count, reported);
    EXPECT_LE(count, reported + 1);
    // And each trip is whole: its 40 ropes.
    const auto last = s->recent_trips(1);
    ASSERT_EQ(last.size(), 1u);
    EXPECT_EQ(last[0].ropes.size(), 40u);
    EXPECT_EQ(last[0].alarms.size(), 1u);
  }
}

}  // namespace
}  // namespace catenary::history
