// The page in headless chromium against a live catenaryd fed the paper's fault case: the
// built binaries as child processes (catenary-synth makes the log, catenary-replay feeds it to
// mosquitto on a loopback port, catenaryd with the event clock, catenary-web on a port the
// test picks), and tests/web/page_test.mjs driving Debian's chromium through puppeteer-core.
// The alarm table shows collision/catenary-3-4 active; acknowledging it from the page changes
// the retained state and its acked_by; the resonance map's present point of catenary 4 is
// within 2 % of the f1 catenaryd published in estimate/modal/catenary-4 at the same time; a
// screenshot of each view is written to <build>/tests/web/screenshots for a person to look at.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "catenary/mqtt/client.h"
#include "web_support.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSource = CATENARY_SOURCE_DIR;
const std::string kPrefix = "catenary/yaoqiao/main";
// The slow-drift scenario's trip history as catenaryd --replay --history wrote it (the
// history_drift_log fixture of tests/history): the History view reads it read-only.
const std::string kDriftHistory = HISTORY_DRIFT_DB;
constexpr int kDriftTrips = 14;  // config/scenarios/slow-drift.json

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

std::string on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  size_t pos = 0;
  while (pos <= p.size()) {
    size_t end = p.find(':', pos);
    if (end == std::string::npos) end = p.size();
    const std::string candidate = p.substr(pos, end - pos) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    pos = end + 1;
  }
  return {};
}

// x5 leaves the estimates live for about 40 s (the log is ~207 s), time for the page to read
// them, on two cores shared with chromium. CATENARY_WEB_TEST_SPEED overrides it.
double replay_speed() {
  if (const char* s = std::getenv("CATENARY_WEB_TEST_SPEED"); s && std::atof(s) > 0) return std::atof(s);
  return 5;
}

// Every message of a few topics, as received.
class Collector {
 public:
  explicit Collector(int port) {
    mqtt::Options o;
    o.host = "127.0.0.1";
    o.port = port;
    o.client_id = "web-browser-collector-" + std::to_string(getpid());
    o.session_expiry_s = 0;
    o.subscriptions = {{kPrefix + "/estimate/modal/#", 0}, {kPrefix + "/alarm/#", 1}, {kPrefix + "/status", 1},
                       {kPrefix + "/event/#", 1}};
    mqtt::Handlers handlers;
    handlers.on_message = [this](mqtt::Message&& m) {
      std::lock_guard lock(mu_);
      messages_.push_back(std::move(m));
    };
    client_ = std::make_unique<mqtt::MqttClient>(o, handlers);
    started_ = client_->start(&error_);
  }
  // The network thread calls on_message until the client stops: before the members it writes
  // go away.
  ~Collector() {
    if (client_) client_->stop();
  }
  Collector(const Collector&) = delete;
  Collector& operator=(const Collector&) = delete;
  bool started() const { return started_; }
  const std::string& error() const { return error_; }
  bool connected() const { return client_->connected(); }
  std::vector<mqtt::Message> messages() const {
    std::lock_guard lock(mu_);
    return messages_;
  }
  bool wait_for(const std::function<bool(const mqtt::Message&)>& pred, std::chrono::milliseconds timeout) const {
    return eventually([&] {
      std::lock_guard lock(mu_);
      return std::any_of(messages_.begin(), messages_.end(), pred);
    }, timeout);
  }

 private:
  std::unique_ptr<mqtt::MqttClient> client_;
  bool started_ = false;
  std::string error_;
  mutable std::mutex mu_;
  std::vector<mqtt::Message> messages_;
};

TEST(WebBrowser, PageShowsThePapersFaultAndAcknowledgesFromThePage) {
  const std::string node = on_path("node");
  const std::string chromium = fs::exists("/usr/bin/chromium") ? "/usr/bin/chromium" : on_path("chromium");
  CATENARY_REQUIRE_TOOL(MosquittoBroker::available(), "mosquitto");
  CATENARY_REQUIRE_TOOL(!node.empty(), "node (Debian's nodejs)");
  CATENARY_REQUIRE_TOOL(!chromium.empty(), "chromium (Debian's chromium)");
  CATENARY_REQUIRE_TOOL(fs::exists(kSource + "/tests/web/node_modules/puppeteer-core/package.json"),
                        "tests/web/node_modules/puppeteer-core (tools/setup runs npm ci in tests/web)");

  TempDir dir("catenary-web-browser");
  const std::string tag = "web-browser-" + std::to_string(getpid());
  const std::string log = dir.file("paper-fault.log");
  ASSERT_EQ(run_bounded({CATENARY_SYNTH_BINARY, "--scenario", kSource + "/config/scenarios/paper-fault.json", "--out", log},
                        dir.file("synth.txt"), 60s),
            0)
      << read_text(dir.file("synth.txt"));

  MosquittoBroker broker;
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  Collector scada(broker.port());
  ASSERT_TRUE(scada.started()) << scada.error();
  ASSERT_TRUE(eventually([&] { return scada.connected(); }, 10s));

  const int web_port = pick_free_port();
  const std::string users = write_users(dir.file("users"), {{"anna", "hoist-watch-7"}});
  json config = web_test_config(broker.port(), dir.file("state"), tag,
                                {{"port", web_port}, {"users_file", users}, {"curve_points", 9},
                                 {"curve_min_interval_s", 120}, {"login_failure_delay_s", 0.5},
                                 {"history_db", kDriftHistory}});
  config["clock"] = "event";
  write_text(dir.file("catenaryd.json"), config.dump(2));

  ChildProcess daemon({CATENARYD_BINARY, "--config", dir.file("catenaryd.json")}, dir.file("catenaryd.txt"));
  ASSERT_TRUE(scada.wait_for([](const mqtt::Message& m) {
    return m.topic == kPrefix + "/status" && parse(m.payload).value("state", "") == "online";
  }, 15s)) << daemon.log();
  WebProcess web(dir.file("catenaryd.json"), web_port, dir.file("web.txt"));
  ASSERT_TRUE(web.ready()) << read_text(dir.file("web.txt"));
  std::this_thread::sleep_for(300ms);  // the SUBACKs

  ChildProcess replay({CATENARY_REPLAY_BINARY, log, "--port", std::to_string(broker.port()), "--client-id",
                       "replay-" + tag, "--speed", std::to_string(replay_speed()), "--shift-to-now"},
                      dir.file("replay.txt"));
  ASSERT_TRUE(replay.started());

  const std::string shots = std::string(CATENARY_BINARY_DIR) + "/tests/web/screenshots";
  fs::remove_all(shots);
  const int rc = run_bounded({node, kSource + "/tests/web/page_test.mjs", "--url",
                              "http://127.0.0.1:" + std::to_string(web_port) + "/", "--user", "anna", "--password",
                              "hoist-watch-7", "--out", shots, "--chromium", chromium},
                             ChildProcess::Output{dir.file("page.out"), dir.file("page.err"), true}, 420s);
  const std::vector<std::string> lines = read_lines(dir.file("page.out"));
  const json seen = lines.empty() ? json() : parse(lines.back());
  ASSERT_EQ(rc, 0) << read_text(dir.file("page.out")) << "\n" << read_text(dir.file("page.err"))
                   << "\ncatenary-web:\n" << read_text(dir.file("web.txt"));
  ASSERT_TRUE(seen.is_object() && seen.value("ok", false)) << read_text(dir.file("page.out"));
  EXPECT_TRUE(seen["problems"].empty()) << seen["problems"].dump(1);

  // The present point against catenaryd's own f1 of the same evaluation (same t): the page
  // computes it from estimate/tension (b_4 P_A) and the speed with the exact formula, the
  // daemon from T_4; both are the travelling-string f1, so the brief's 2 % is loose.
  const json& r4 = seen["resonance4"];
  std::optional<double> f1_daemon;
  for (const auto& m : scada.messages()) {
    if (m.topic != kPrefix + "/estimate/modal/catenary-4") continue;
    const json p = parse(m.payload);
    if (p.is_object() && p.value("t", 0.0) == r4["t"].get<double>() && p["f_hz"].is_array() && !p["f_hz"].empty())
      f1_daemon = p["f_hz"][0].get<double>();
  }
  ASSERT_TRUE(f1_daemon) << "no estimate/modal/catenary-4 at t = " << r4["t"];
  EXPECT_NEAR(r4["f1_hz"].get<double>() / *f1_daemon, 1.0, 0.02) << "page " << r4["f1_hz"] << " Hz, catenaryd "
                                                                  << *f1_daemon << " Hz";
  EXPECT_GT(r4["curve_points"].get<int>(), 10);
  EXPECT_NE(r4["x_title"].get<std::string>().find("(1)"), std::string::npos);
  EXPECT_NE(r4["y_title"].get<std::string>().find("(Hz)"), std::string::npos);

  // The alarm row, and the acknowledgement that went through catenaryd.
  EXPECT_EQ(seen["collision_row"]["state"], "unack_active") << seen["collision_row"].dump();
  EXPECT_TRUE(seen["ack_disabled_before_login"].get<bool>());
  EXPECT_EQ(seen["collision_after_ack"]["acked_by"], "anna");
  const auto retained = retained_payload(broker.port(), kPrefix + "/alarm/collision/catenary-3-4", 10s);
  ASSERT_TRUE(retained);
  const json state = parse(*retained);
  EXPECT_EQ(state["acked"], true) << *retained;
  EXPECT_EQ(state["acked_by"], "anna") << *retained;
  EXPECT_TRUE(state["state"] == "ack_active" || state["state"] == "normal") << *retained;
  EXPECT_TRUE(scada.wait_for([](const mqtt::Message& m) {
    const json e = parse(m.payload);
    return m.topic == kPrefix + "/event/alarm" && e.value("cause", "") == "ack" && e.value("by", "") == "anna" &&
           e.value("subject", "") == "catenary-3-4";
  }, 5s));

  for (const char* view : {"resonance", "amplitude", "tension", "grooves", "history", "alarms"}) {
    const std::string file = shots + "/" + view + ".png";
    EXPECT_TRUE(fs::exists(file) && fs::file_size(file) > 10000) << file;
    EXPECT_TRUE(seen["screenshots"][view].value("complete", false)) << view << " was not complete when taken";
  }
  // The History view with the slow-drift history: every trip, rope 3's b falling about 0.015
  // a trip as the scenario drives it (from 1 at the first trip; the estimate lags a little:
  // within 0.02 of 1 - 0.015 i), axes with their units, a forecast row per rope.
  const json& h = seen["history"];
  ASSERT_TRUE(h.is_object()) << seen.dump(1);
  EXPECT_EQ(h["trips"].size(), static_cast<size_t>(kDriftTrips)) << h.dump();
  ASSERT_EQ(h["rope3_b"].size(), static_cast<size_t>(kDriftTrips)) << h.dump();
  for (size_t i = 0; i < h["rope3_b"].size(); ++i)
    EXPECT_NEAR(h["rope3_b"][i]["y"].get<double>(), 1 - 0.015 * static_cast<double>(i), 0.02) << "trip " << i + 1;
  EXPECT_EQ(h["x_title"], "trip (number)");
  EXPECT_NE(h["y_title"].get<std::string>().find("(1)"), std::string::npos);
  EXPECT_NE(h["a2_y_title"].get<std::string>().find("(mm)"), std::string::npos);
  EXPECT_EQ(h["a2_series"].size(), 5u + 1u) << "four sheaves, the drum and the groove limit";
  EXPECT_EQ(h["forecast"].size(), 4u) << h["forecast"].dump();
  EXPECT_TRUE(h["forecast"].contains("3")) << h["forecast"].dump();
  std::cout << "[ web      ] screenshots in " << shots << "; resonance 4: page f1 " << r4["f1_hz"]
            << " Hz, catenaryd " << *f1_daemon << " Hz at b = " << r4["b"] << std::endl;

  replay.wait_or_kill(120s);
  web.child().signal(SIGTERM);
  EXPECT_EQ(web.child().wait_or_kill(15s), 0) << read_text(dir.file("web.txt"));
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait_or_kill(15s), 0) << daemon.log();
}

}  // namespace
}  // namespace catenary::test
