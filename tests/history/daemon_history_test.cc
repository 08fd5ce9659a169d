// The trip history as catenaryd writes it (the history_drift_log fixture's slow-drift log):
// `catenaryd --replay LOG --history FILE`, the same HistoryOutput the daemon runs, SIGKILLed
// three times mid-write: the file passes PRAGMA integrity_check, every trip in it is whole and
// every trip committed before a kill survives it. And the daemon with its history on against
// a real mosquitto: cmd/history/baseline through the broker gets its reply.
#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "eventually.h"
#include "mosquitto_broker.h"
#include "mqtt_observer.h"
#include "temp_dir.h"
#include "text_file.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

const std::string kDriftLog = std::string(HISTORY_DRIFT_DIR) + "/drift.log";
const std::string kSource = CATENARY_SOURCE_DIR;
constexpr int kRopes = 4;        // config/hoists/yaoqiao.json
constexpr int kWheels = 5;       // four head sheaves and the drum

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

// Rows of one integer query, or -1 when it fails.
long long query_int(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) return -1;
  long long v = -1;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return v;
}

struct FileCheck {
  std::string integrity;
  long long trips = 0, max_id = 0, partial = 0;
};

// What a kill left: integrity, trips, and trips without all their ropes or grooves.
FileCheck check_file(const std::string& file) {
  FileCheck c;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    c.integrity = "cannot open: " + std::string(sqlite3_errmsg(db));
    sqlite3_close(db);
    return c;
  }
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
    c.integrity = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  c.trips = query_int(db, "SELECT count(*) FROM trips");
  c.max_id = query_int(db, "SELECT coalesce(max(id), 0) FROM trips");
  c.partial = query_int(db,
                        "SELECT count(*) FROM trips t WHERE (SELECT count(*) FROM trip_ropes r WHERE r.trip_id = t.id) != " +
                            std::to_string(kRopes) +
                            " OR (SELECT count(*) FROM trip_wheels w WHERE w.trip_id = t.id) != " + std::to_string(kWheels));
  sqlite3_close(db);
  return c;
}

// Trips in the file now (read-only, beside the writer: WAL), -1 when it cannot be read yet.
long long trips_now(const std::string& file) {
  if (!std::filesystem::exists(file)) return -1;
  sqlite3* db = nullptr;
  long long n = -1;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 1000);
    n = query_int(db, "SELECT count(*) FROM trips");
  }
  sqlite3_close(db);
  return n;
}

// catenaryd as wired writing the slow-drift log's history (--replay LOG --history FILE: the
// same HistoryOutput the daemon runs), SIGKILLed three times while it writes trips (once 2, 5
// and 8 trips are in the file, each a different time after), then run to the end on the same
// file. After each kill the file passes integrity_check, every trip in it is whole, and every
// trip seen committed before the kill is still there.
TEST(DaemonHistory, SigkillMidWriteLeavesAnIntactHistoryWithEveryCommittedTrip) {
  ASSERT_TRUE(std::filesystem::exists(kDriftLog)) << "the history_drift_log fixture did not run";
  TempDir dir("catenary-history-kill");
  const std::string history = dir.file("history.sqlite");
  const std::string config = kSource + "/config/catenaryd.json";
  const long long kill_at[] = {2, 5, 8};
  const std::chrono::milliseconds delay[] = {0ms, 40ms, 300ms};
  long long before = 0;
  for (int i = 0; i < 3; ++i) {
    // Each run replays the log from its start onto the same file (its trips are added again:
    // ids go on), so the kill always lands while trips are being written.
    ChildProcess w({CATENARYD_BINARY, "--config", config, "--replay", kDriftLog, "--out", dir.file("out.jsonl"),
                    "--history", history},
                   dir.file("replay" + std::to_string(i) + ".txt"));
    ASSERT_TRUE(w.started());
    ASSERT_TRUE(eventually([&] { return trips_now(history) >= before + kill_at[i] - (i ? kill_at[i - 1] : 0); }, 300s))
        << read_text(dir.file("replay" + std::to_string(i) + ".txt"));
    std::this_thread::sleep_for(delay[i]);
    const long long seen = trips_now(history);
    w.signal(SIGKILL);
    EXPECT_EQ(w.wait(10s), -1);
    const FileCheck c = check_file(history);
    EXPECT_EQ(c.integrity, "ok") << "after kill " << i + 1;
    EXPECT_EQ(c.partial, 0) << "trips without all their ropes or grooves after kill " << i + 1;
    EXPECT_GE(c.trips, seen) << "a committed trip was lost by kill " << i + 1;
    before = c.trips;
  }
  // To the end on the same file: the 14 trips of the log are added.
  ASSERT_EQ(run_bounded({CATENARYD_BINARY, "--config", config, "--replay", kDriftLog, "--out", dir.file("out.jsonl"),
                         "--history", history},
                        dir.file("replay-last.txt"), 600s),
            0)
      << read_text(dir.file("replay-last.txt"));
  const FileCheck c = check_file(history);
  EXPECT_EQ(c.integrity, "ok");
  EXPECT_EQ(c.partial, 0);
  EXPECT_EQ(c.trips, before + 14);
  EXPECT_NE(read_text(dir.file("replay-last.txt")).find("14 trips written, 0 write failures"), std::string::npos)
      << read_text(dir.file("replay-last.txt"));
}

// The daemon with its history on, against a real broker: cmd/history/baseline is served by
// the history (its reply on event/command), a range with no stored trip is refused with why.
TEST(DaemonHistory, TheBaselineCommandThroughTheBrokerIsAnswered) {
  SKIP_WITHOUT_BROKER();
  ASSERT_TRUE(std::filesystem::exists(kDriftLog)) << "the history_drift_log fixture did not run";
  TempDir dir("catenary-history-daemon");
  // A history with the log's 14 trips, written as the daemon writes it.
  std::filesystem::create_directories(dir.file("state"));
  const std::string history = dir.file("state/history.sqlite");
  ASSERT_EQ(run_bounded({CATENARYD_BINARY, "--config", kSource + "/config/catenaryd.json", "--replay", kDriftLog, "--out",
                         dir.file("out.jsonl"), "--history", history},
                        dir.file("replay.txt"), 600s),
            0)
      << read_text(dir.file("replay.txt"));
  MosquittoBroker broker;
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  json config = parse(read_text(kSource + "/config/catenaryd.json"));
  ASSERT_TRUE(config.is_object());
  const std::string prefix = config["topic_prefix"];
  config["hoist_file"] = kSource + "/config/hoists/yaoqiao.json";
  config["broker"]["port"] = broker.port();
  config["broker"]["client_id"] = "catenaryd-history-" + std::to_string(getpid());
  config["state_dir"] = dir.file("state");
  config["history"] = {{"enabled", true}};
  const std::string config_file = dir.file("catenaryd.json");
  std::ofstream(config_file) << config.dump(2);
  TestObserver scada(broker.port(), "history-scada-" + std::to_string(getpid()));
  ASSERT_TRUE(scada.subscribe(prefix + "/#", 1));
  ChildProcess daemon({CATENARYD_BINARY, "--config", config_file}, dir.file("catenaryd.txt"));
  ASSERT_TRUE(daemon.started());
  ASSERT_TRUE(daemon.log_contains("trip history in " + history, 10s)) << daemon.log();
  // The forecast warnings exist as alarms (retained state, one per rope).
  ASSERT_TRUE(scada.wait_for_topic(prefix + "/alarm/forecast/rope-4", 10s)) << daemon.log();
  std::this_thread::sleep_for(300ms);  // the daemon's SUBACK
  ASSERT_EQ(scada.publish(prefix + "/cmd/history/baseline", R"({"from_trip": 5, "to_trip": 7, "by": "test"})", 1), 0);
  auto reply_for = [&](bool ok) {
    return scada.wait_for([&](const auto& m) {
      const json j = parse(m.payload);
      return m.topic == prefix + "/event/command" && j.value("command", "") == "history/baseline" && j.value("ok", !ok) == ok;
    }, 10s);
  };
  const auto reply = reply_for(true);
  ASSERT_TRUE(reply) << daemon.log();
  const json r = parse(reply->payload);
  EXPECT_EQ(r["trips"], json({5, 6, 7})) << reply->payload;
  EXPECT_EQ(r["by"], "test");
  ASSERT_EQ(scada.publish(prefix + "/cmd/history/baseline", R"({"from_trip": 9, "to_trip": 3})", 1), 0);
  const auto refused = reply_for(false);
  ASSERT_TRUE(refused) << daemon.log();
  EXPECT_NE(parse(refused->payload).value("reason", "").find("before"), std::string::npos) << refused->payload;
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait_or_kill(15s), 0) << daemon.log();
  // The marks are in the file.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(history.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM baseline"), 3);
  EXPECT_EQ(query_int(db, "SELECT min(trip_id) FROM baseline"), 5);
  sqlite3_close(db);
}

}  // namespace
}  // namespace catenary::test
