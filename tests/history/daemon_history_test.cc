// The trip history as the daemon writes it: catenaryd (a child process, history enabled,
// event clock) against a real mosquitto, fed the slow-drift log (the history_drift_log
// fixture's) through the broker by catenary-replay. The daemon is SIGKILLed three times while
// trips are being written and started again on the same state directory. After each kill the
// file passes PRAGMA integrity_check, every trip in it is whole, and every trip the daemon had
// announced as committed (its estimate/forecast names the trip) is there: at most the trip
// under way is lost. At the end cmd/history/baseline through the broker gets its reply.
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
constexpr double kSpeed = 20;    // the log through the broker at x20: about 72 s for its 1447 s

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

TEST(DaemonHistory, SigkillMidWriteLeavesAnIntactHistoryAndLosesAtMostTheTripUnderWay) {
  SKIP_WITHOUT_BROKER();
  ASSERT_TRUE(std::filesystem::exists(kDriftLog)) << "the history_drift_log fixture did not run";
  TempDir dir("catenary-history-daemon");
  MosquittoBroker broker;
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  const std::string prefix = "test/h" + std::to_string(getpid());
  // The bundled configuration against this broker (the log's topics are under its prefix).
  json config = parse(read_text(kSource + "/config/catenaryd.json"));
  ASSERT_TRUE(config.is_object());
  const std::string log_prefix = config["topic_prefix"];
  config["hoist_file"] = kSource + "/config/hoists/yaoqiao.json";
  config["broker"]["port"] = broker.port();
  config["broker"]["client_id"] = "catenaryd-history-" + std::to_string(getpid());
  config["broker"]["reconnect_min_s"] = 0.1;
  config["broker"]["reconnect_max_s"] = 0.5;
  config["state_dir"] = dir.file("state");
  config["clock"] = "event";
  config["history"] = {{"enabled", true}};
  const std::string config_file = dir.file("catenaryd.json");
  std::ofstream(config_file) << config.dump(2);
  const std::string history = dir.file("state/history.sqlite");

  TestObserver scada(broker.port(), "history-scada-" + std::to_string(getpid()));
  ASSERT_TRUE(scada.subscribe(log_prefix + "/#", 1));
  auto committed = [&] {  // the newest trip id an estimate/forecast announced
    long long id = 0;
    for (const auto& m : scada.received())
      if (m.topic == log_prefix + "/estimate/forecast") id = std::max<long long>(id, parse(m.payload).value("trip_id", 0LL));
    return id;
  };
  auto start_daemon = [&](int n) {
    auto d = std::make_unique<ChildProcess>(std::vector<std::string>{CATENARYD_BINARY, "--config", config_file},
                                            dir.file("catenaryd" + std::to_string(n) + ".txt"));
    return d;
  };
  auto daemon = start_daemon(0);
  ASSERT_TRUE(daemon->started());
  ASSERT_TRUE(daemon->log_contains("running", 10s)) << daemon->log();
  std::this_thread::sleep_for(300ms);  // its SUBACK

  ChildProcess replay({CATENARY_REPLAY_BINARY, kDriftLog, "--port", std::to_string(broker.port()), "--client-id",
                       "history-replay-" + std::to_string(getpid()), "--speed", std::to_string(kSpeed), "--shift-to-now"},
                      dir.file("replay.txt"));
  ASSERT_TRUE(replay.started());

  // Three kills: once trips 2, 5 and 8 are announced, each a different time after it (inside
  // the next trip, or while the next write is under way).
  const long long kill_after[] = {2, 5, 8};
  const std::chrono::milliseconds delay[] = {0ms, 150ms, 1200ms};
  long long before_kill = 0;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(eventually([&] { return committed() >= kill_after[i]; }, 120s))
        << "no trip " << kill_after[i] << " announced\n" << daemon->log();
    std::this_thread::sleep_for(delay[i]);
    const long long announced = committed();
    daemon->signal(SIGKILL);
    EXPECT_EQ(daemon->wait(10s), -1);
    const FileCheck c = check_file(history);
    EXPECT_EQ(c.integrity, "ok") << "after kill " << i + 1;
    EXPECT_EQ(c.partial, 0) << "trips without all their ropes or grooves after kill " << i + 1;
    // Every announced trip survived (a trip is announced after its commit); at most one more
    // (committed, killed before its announcement).
    EXPECT_GE(c.max_id, announced) << "after kill " << i + 1;
    EXPECT_LE(c.max_id, announced + 1) << "after kill " << i + 1;
    EXPECT_GE(c.trips, before_kill);
    before_kill = c.trips;
    daemon = start_daemon(i + 1);
    ASSERT_TRUE(daemon->started());
    ASSERT_TRUE(daemon->log_contains("running", 10s)) << daemon->log();
  }
  EXPECT_EQ(replay.wait(std::chrono::milliseconds(static_cast<long>(1000 * (1447 / kSpeed + 60)))), 0)
      << read_text(dir.file("replay.txt"));
  // The daemon goes on adding trips after the last restart.
  EXPECT_TRUE(eventually([&] { return committed() > kill_after[2] + 1; }, 30s)) << daemon->log();

  // The engineer's baseline command through the broker, and one refused.
  ASSERT_EQ(scada.publish(log_prefix + "/cmd/history/baseline", R"({"from_trip": 1, "to_trip": 2, "by": "test"})", 1), 0);
  const auto reply = scada.wait_for([&](const auto& m) {
    return m.topic == log_prefix + "/event/command" && parse(m.payload).value("command", "") == "history/baseline";
  }, 10s);
  ASSERT_TRUE(reply) << daemon->log();
  const json r = parse(reply->payload);
  EXPECT_TRUE(r.value("ok", false)) << reply->payload;
  EXPECT_EQ(r["trips"], json({1, 2})) << reply->payload;
  EXPECT_EQ(r["by"], "test");
  ASSERT_EQ(scada.publish(log_prefix + "/cmd/history/baseline", R"({"from_trip": 9, "to_trip": 3})", 1), 0);
  const auto refused = scada.wait_for([&](const auto& m) {
    return m.topic == log_prefix + "/event/command" && parse(m.payload).value("command", "") == "history/baseline" &&
           !parse(m.payload).value("ok", true);
  }, 10s);
  ASSERT_TRUE(refused) << daemon->log();
  EXPECT_NE(parse(refused->payload).value("reason", "").find("before"), std::string::npos) << refused->payload;

  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait_or_kill(15s), 0) << daemon->log();
  const FileCheck c = check_file(history);
  EXPECT_EQ(c.integrity, "ok");
  EXPECT_EQ(c.partial, 0);
  // 14 trips in the log; each kill loses at most the trip under way.
  EXPECT_GE(c.trips, 14 - 3) << "trips in the history";
}

}  // namespace
}  // namespace catenary::test
