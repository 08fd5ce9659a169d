// catenaryd as a child process against a real mosquitto on loopback: status, commands,
// restarts after SIGKILL, the outbox across a broker outage, reload on SIGHUP, --check-config.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "catenary/mqtt/client.h"
#include "child_process.h"
#include "mosquitto_broker.h"
#include "notify_socket.h"
#include "paper_daemon_config.h"
#include "text_file.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

constexpr const char* kBinary = CATENARYD_BINARY;
constexpr auto kWait = 10s;  // bound on any single wait in these tests

// The paper's hoist against the test broker (tests/support/paper_daemon_config.h).
json test_config(int port, const std::string& prefix, const std::string& state_dir) {
  return paper_daemon_config(port, prefix, state_dir, "catenaryd-" + prefix.substr(5));
}

// catenaryd as a child process (tests/support/child_process.h), output appended to `log`.
class DaemonProcess : public ChildProcess {
 public:
  DaemonProcess(std::vector<std::string> args, std::string log, std::vector<std::string> extra_env = {})
      : ChildProcess(command_line(kBinary, std::move(args)), std::move(log), std::move(extra_env)) {}
};

std::string unique_prefix() {
  static int n = 0;
  return "test/d" + std::to_string(getpid()) + "x" + std::to_string(++n);
}

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

// Event ids of the event/alarm messages received so far.
std::set<std::uint64_t> event_ids(const std::vector<TestObserver::Received>& all, const std::string& topic) {
  std::set<std::uint64_t> ids;
  for (const auto& r : all) {
    if (r.topic != topic) continue;
    const json j = parse(r.payload);
    if (j.is_object() && j.contains("id") && j["id"].is_number_unsigned()) ids.insert(j["id"].get<std::uint64_t>());
  }
  return ids;
}

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    std::filesystem::create_directories(dir_.file("state"));
  }

  std::string write_config(const json& config, const std::string& name = "catenaryd.json") {
    const std::string file = dir_.file(name);
    write_text(file, config.dump(2));
    return file;
  }

  TempDir dir_{"catenaryd-test"};
  std::string prefix_ = unique_prefix();
};

// The `removed` event of alarm <type>/<subject> on <prefix>/event/alarm, within kWait.
std::optional<TestObserver::Received> wait_for_removed(TestObserver& obs, const std::string& prefix,
                                                      const std::string& type, const std::string& subject) {
  return obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix + "/event/alarm" && j.value("type", "") == type && j.value("subject", "") == subject &&
           j.value("cause", "") == "removed";
  }, kWait);
}

TEST_F(DaemonTest, PublishesStatusRaisesAlarmsTakesAnAckAndSaysOfflineOnStop) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  TestObserver obs(broker.port(), "obs-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  // A corrupt state file from "an earlier run": logged, kept aside, fresh states.
  write_text(dir_.file("state/alarms.json"), "{ not json");
  const std::string config = write_config(test_config(broker.port(), prefix_, dir_.file("state")));
  DaemonProcess d({"--config", config}, dir_.file("daemon.log"));
  ASSERT_TRUE(d.started());

  const auto online = obs.wait_for([&](const auto& m) { return m.topic == prefix_ + "/status" &&
                                                              parse(m.payload).value("state", "") == "online"; },
                                   kWait);
  ASSERT_TRUE(online) << d.log();
  // Live subscribers see retain = false (MQTT); a new subscriber gets the retained copy.
  const auto retained_online = retained_payload(broker.port(), prefix_ + "/status", 5s);
  ASSERT_TRUE(retained_online);
  EXPECT_EQ(parse(*retained_online).value("state", ""), "online");
  EXPECT_TRUE(parse(online->payload).contains("version"));
  EXPECT_TRUE(parse(online->payload).contains("since"));
  EXPECT_TRUE(std::filesystem::exists(dir_.file("state/alarms.json.bad")));
  EXPECT_NE(d.log().find("alarms.json"), std::string::npos);

  // The sensor alarm of the speed channel, which never comes, after the 1 s grace.
  const std::string alarm_topic = prefix_ + "/alarm/sensor/winder-speed";
  const auto raised = obs.wait_for([&](const auto& m) { return m.topic == alarm_topic &&
                                                              parse(m.payload).value("active", false); },
                                   kWait);
  ASSERT_TRUE(raised) << d.log();
  ASSERT_TRUE(retained_payload(broker.port(), alarm_topic, 5s));
  EXPECT_FALSE(parse(raised->payload).value("acked", true));
  // Bad input is counted and logged with its reason (the first at once, then rate-limited).
  ASSERT_EQ(obs.publish(prefix_ + "/in/winder/speed", "not json", 1), 0);
  EXPECT_TRUE(d.log_contains("bad input messages", kWait)) << d.log();
  // Estimates flow (QoS 0, not retained).
  ASSERT_TRUE(obs.wait_for_topic(prefix_ + "/estimate/health", kWait));

  // The ack command reaches the monitor: an event/alarm transition with cause ack and a
  // retained state acked = true.
  ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/ack", R"({"alarm":"sensor/winder-speed","by":"test"})", 1), 0);
  const auto ack_event = obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix_ + "/event/alarm" && j.value("subject", "") == "winder-speed" && j.value("cause", "") == "ack";
  }, kWait);
  ASSERT_TRUE(ack_event) << d.log();
  EXPECT_FALSE(ack_event->retain);
  const auto acked = obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == alarm_topic && j.value("active", false) && j.value("acked", false);
  },
                                  kWait);
  ASSERT_TRUE(acked);
  EXPECT_EQ(parse(acked->payload)["acked_by"], "test") << acked->payload;
  const auto retained_acked = retained_payload(broker.port(), alarm_topic, 5s);
  ASSERT_TRUE(retained_acked);
  EXPECT_TRUE(parse(*retained_acked).value("acked", false)) << *retained_acked;
  EXPECT_EQ(parse(*retained_acked).value("state", ""), "ack_active");
  const auto reply = obs.wait_for_topic(prefix_ + "/event/command", kWait);
  ASSERT_TRUE(reply);
  EXPECT_TRUE(parse(reply->payload).value("ok", false));

  // A clean stop publishes the retained "offline" itself and exits 0.
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
  const auto offline = retained_payload(broker.port(), prefix_ + "/status", 5s);
  ASSERT_TRUE(offline);
  EXPECT_EQ(parse(*offline).value("state", ""), "offline");
  EXPECT_TRUE(std::filesystem::exists(dir_.file("state/alarms.json")));
}

// A retained ack left on the broker (by a misconfigured SCADA, say) is never carried out: the
// command subscription asks for no retained messages (MQTT 5 retain handling 2) and a retained
// delivery would be refused. The alarm it names stays unacknowledged; a live ack then works.
TEST_F(DaemonTest, ARetainedCommandOnTheBrokerIsNeverCarriedOut) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  TestObserver obs(broker.port(), "obs-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  const std::string ack_topic = prefix_ + "/cmd/alarm/ack";
  ASSERT_EQ(obs.publish(ack_topic, R"({"alarm":"sensor/winder-speed","by":"yesterday"})", 1, /*retain=*/true), 0);
  ASSERT_TRUE(retained_payload(broker.port(), ack_topic, 5s));  // it is there for any new subscriber
  const std::string config = write_config(test_config(broker.port(), prefix_, dir_.file("state")));
  DaemonProcess d({"--config", config}, dir_.file("daemon.log"));
  const std::string alarm_topic = prefix_ + "/alarm/sensor/winder-speed";
  ASSERT_TRUE(obs.wait_for([&](const auto& m) { return m.topic == alarm_topic && parse(m.payload).value("active", false); },
                           kWait))
      << d.log();
  // Several evaluations later it is still unacknowledged, and no command was carried out.
  std::this_thread::sleep_for(2s);
  const auto state = retained_payload(broker.port(), alarm_topic, 5s);
  ASSERT_TRUE(state);
  EXPECT_FALSE(parse(*state).value("acked", true)) << *state;
  for (const auto& m : obs.received()) {
    if (m.topic == prefix_ + "/event/command") {
      EXPECT_FALSE(parse(m.payload).value("ok", false)) << m.payload;
    }
  }

  ASSERT_EQ(obs.publish(ack_topic, R"({"alarm":"sensor/winder-speed","by":"now"})", 1), 0);
  ASSERT_TRUE(obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix_ + "/event/alarm" && j.value("cause", "") == "ack" && j.value("by", "") == "now";
  }, kWait)) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

TEST_F(DaemonTest, SigkillThenRestartKeepsAlarmStatesAndNeverReusesEventIds) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  const std::string config = write_config(test_config(broker.port(), prefix_, dir_.file("state")));
  const std::string events = prefix_ + "/event/alarm";
  std::uint64_t first_max = 0;
  {
    TestObserver obs(broker.port(), "obs1-" + prefix_.substr(5));
    ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
    DaemonProcess d({"--config", config}, dir_.file("daemon1.log"));
    ASSERT_TRUE(obs.wait_for([&](const auto& m) {
      return m.topic == prefix_ + "/alarm/sensor/drum-deflection" && parse(m.payload).value("active", false);
    }, kWait)) << d.log();
    ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/ack", R"({"alarm":"sensor/drum-deflection"})", 1), 0);
    ASSERT_TRUE(obs.wait_for([&](const auto& m) {
      return m.topic == events && parse(m.payload).value("cause", "") == "ack";
    }, kWait)) << d.log();
    std::this_thread::sleep_for(300ms);  // let the daemon save and the broker settle
    d.signal(SIGKILL);
    EXPECT_EQ(d.wait(kWait), -1);
    const auto ids = event_ids(obs.received(), events);
    ASSERT_FALSE(ids.empty());
    first_max = *ids.rbegin();
  }
  // The broker published the will.
  const auto status = retained_payload(broker.port(), prefix_ + "/status", 5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(parse(*status).value("state", ""), "offline");

  TestObserver obs(broker.port(), "obs2-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  DaemonProcess d({"--config", config}, dir_.file("daemon2.log"));
  // The acknowledged state survived the kill (republished on connection).
  ASSERT_TRUE(obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix_ + "/alarm/sensor/drum-deflection" && j.value("active", false) && j.value("acked", false);
  }, kWait)) << d.log();
  // New transitions get ids above every id of the first run.
  ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/ack", R"({"alarm":"sensor/winder-speed"})", 1), 0);
  const auto ev = obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == events && j.value("cause", "") == "ack" && j.value("subject", "") == "winder-speed";
  }, kWait);
  ASSERT_TRUE(ev) << d.log();
  EXPECT_GT(parse(ev->payload).value("id", std::uint64_t{0}), first_max);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0);
}

// Every event carries the installation id of its state directory and the run (its start);
// a restart keeps the id and raises the run; a deleted state directory gives a new id, so
// that a receiver deduplicating by (installation_id, run, id) keeps every event although the
// ids start again at 1 (by id alone it would drop them).
TEST_F(DaemonTest, ARestartKeepsTheInstallationIdAndRaisesTheRunALostStateDirectoryGetsANewOne) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  const std::string config = write_config(test_config(broker.port(), prefix_, dir_.file("state")));
  const std::string events = prefix_ + "/event/alarm";
  struct Run {
    std::string installation_id;
    std::uint64_t run = 0;
    std::vector<json> events;
  };
  std::vector<Run> runs;
  // Each run acknowledges an alarm not acknowledged before (a restored state makes no new
  // transition of its own): an event in every run.
  auto one_run = [&](int n, const std::string& subject) {
    TestObserver obs(broker.port(), "obs-run" + std::to_string(n) + "-" + prefix_.substr(5));
    ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
    DaemonProcess d({"--config", config}, dir_.file("daemon-run" + std::to_string(n) + ".log"));
    // The never-received streams raise their sensor alarms after the 1 s grace (unacked: not
    // the retained state of an earlier run).
    ASSERT_TRUE(obs.wait_for([&](const auto& m) {
      const json j = parse(m.payload);
      return m.topic == prefix_ + "/alarm/sensor/" + subject && j.value("active", false) && !j.value("acked", true);
    }, kWait)) << d.log();
    ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/ack", R"({"alarm":"sensor/)" + subject + R"("})", 1), 0);
    ASSERT_TRUE(obs.wait_for([&](const auto& m) {
      const json j = parse(m.payload);
      return m.topic == events && j.value("cause", "") == "ack" && j.value("subject", "") == subject;
    }, kWait)) << d.log();
    d.signal(SIGTERM);
    ASSERT_EQ(d.wait(kWait), 0) << d.log();
    Run r;
    for (const auto& m : obs.received()) {
      const json j = parse(m.payload);
      if (m.topic == prefix_ + "/status" && j.value("state", "") == "online") {
        r.installation_id = j.value("installation_id", "");
        r.run = j.value("run", std::uint64_t{0});
      }
      if (m.topic == events) r.events.push_back(j);
    }
    ASSERT_FALSE(r.events.empty());
    for (const json& e : r.events) {
      EXPECT_EQ(e.value("installation_id", ""), r.installation_id) << e.dump();
      EXPECT_EQ(e.value("run", std::uint64_t{0}), r.run) << e.dump();
    }
    const json file = parse(read_text(dir_.file("state/installation.json")));
    EXPECT_EQ(file.value("installation_id", ""), r.installation_id);
    EXPECT_EQ(file.value("run", std::uint64_t{0}), r.run);
    runs.push_back(r);
  };
  one_run(1, "winder-speed");
  one_run(2, "drum-deflection");
  ASSERT_FALSE(HasFailure());
  std::filesystem::remove_all(dir_.file("state"));
  one_run(3, "winder-speed");
  ASSERT_EQ(runs.size(), 3u);

  EXPECT_EQ(runs[0].installation_id.size(), 32u);
  EXPECT_EQ(runs[0].run, 1u);
  EXPECT_EQ(runs[1].installation_id, runs[0].installation_id);
  EXPECT_EQ(runs[1].run, 2u);
  EXPECT_NE(runs[2].installation_id, runs[0].installation_id);
  EXPECT_EQ(runs[2].run, 1u);
  // The third run counts from 1 again: the ids collide with the first run's...
  EXPECT_EQ(runs[2].events.front().value("id", std::uint64_t{0}), 1u);
  std::set<std::uint64_t> ids;
  std::set<std::tuple<std::string, std::uint64_t, std::uint64_t>> keys;
  std::size_t total = 0;
  for (const Run& r : runs)
    for (const json& e : r.events) {
      ++total;
      ids.insert(e.value("id", std::uint64_t{0}));
      keys.emplace(e.value("installation_id", ""), e.value("run", std::uint64_t{0}), e.value("id", std::uint64_t{0}));
    }
  EXPECT_LT(ids.size(), total);
  // ...the key does not: every event is kept.
  EXPECT_EQ(keys.size(), total);
}

TEST_F(DaemonTest, EventsRaisedWhileTheBrokerIsDownArriveAfterItReturnsEvenAcrossAKill) {
  BrokerOptions bo;
  bo.persistence = true;
  MosquittoBroker broker(bo);
  ASSERT_TRUE(broker.start());
  const std::string events = prefix_ + "/event/alarm";

  // A persistent-session subscriber (fixed id, session expiry, reconnects by itself).
  mqtt::Options so;
  so.host = "127.0.0.1";
  so.port = broker.port();
  so.client_id = "sub-" + prefix_.substr(5);
  so.session_expiry_s = 600;
  so.backoff.min_s = 0.1;
  so.backoff.max_s = 0.5;
  so.subscriptions = {{events, 1}};
  mqtt::MqttClient sub(so);
  std::string error;
  ASSERT_TRUE(sub.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return sub.connected(); }, kWait));
  std::this_thread::sleep_for(200ms);  // the SUBACK
  ASSERT_TRUE(broker.stop());

  // The daemon starts with the broker down, raises its sensor alarms (outbox only), and is
  // killed; a second run, still without broker, must publish them once the broker returns.
  const std::string config = write_config(test_config(broker.port(), prefix_, dir_.file("state")));
  {
    DaemonProcess d({"--config", config}, dir_.file("daemon1.log"));
    ASSERT_TRUE(d.log_contains("cylinder-4-pressure", kWait)) << d.log();
    std::this_thread::sleep_for(500ms);
    d.signal(SIGKILL);
    d.wait(kWait);
  }
  DaemonProcess d({"--config", config}, dir_.file("daemon2.log"));
  ASSERT_TRUE(d.log_contains("alarm events from an earlier run are pending", kWait)) << d.log();
  ASSERT_TRUE(broker.start());

  // The retained states tell the largest event id issued (each state carries the id of the
  // transition that made it): every id from 1 to it must arrive.
  std::uint64_t max_id = 0;
  {
    TestObserver states(broker.port(), "states-" + prefix_.substr(5));
    ASSERT_TRUE(states.subscribe(prefix_ + "/alarm/#", 1));
    // The paper's hoist: 44 alarms. A state restored from before the kill, or not yet
    // evaluated by the second run (its start-up grace), carries no transition yet: wait until
    // the second run's own sensor alarms (one transition per required channel at least) show.
    ASSERT_TRUE(eventually([&] {
      max_id = 0;
      const auto all = states.received();
      for (const auto& m : all) max_id = std::max(max_id, parse(m.payload).value("event_id", std::uint64_t{0}));
      return all.size() >= 44 && max_id >= 10;
    }, kWait)) << states.received().size() << " states, largest event id " << max_id;
  }
  std::set<std::uint64_t> ids;
  const auto got_all = eventually([&] {
    while (auto m = sub.pop_message(0ms)) {
      const json j = parse(m->payload);
      if (j.is_object() && j.contains("id")) ids.insert(j["id"].get<std::uint64_t>());
    }
    return ids.size() == max_id;
  }, 20s);
  ASSERT_TRUE(got_all) << "ids received: " << ids.size() << " of " << max_id << "\n" << d.log();
  EXPECT_EQ(*ids.begin(), 1u);
  EXPECT_EQ(*ids.rbegin(), max_id);
  sub.stop();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
  EXPECT_NE(d.log().find("0 alarm events pending"), std::string::npos) << d.log();
}

TEST_F(DaemonTest, SighupWithABadFileKeepsRunningAndWithAGoodOneReloads) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  json good = test_config(broker.port(), prefix_, dir_.file("state"));
  const std::string config = write_config(good);
  DaemonProcess d({"--config", config}, dir_.file("daemon.log"));
  ASSERT_TRUE(d.log_contains("running", kWait)) << d.log();

  json bad = good;
  bad["estimation"]["startup_grace_s"] = "soon";
  bad["broker"]["port"] = 0;
  write_config(bad);
  d.signal(SIGHUP);
  ASSERT_TRUE(d.log_contains("reload refused", kWait)) << d.log();
  EXPECT_NE(d.log().find("/estimation/startup_grace_s"), std::string::npos) << d.log();
  EXPECT_NE(d.log().find("/broker/port"), std::string::npos) << d.log();
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(d.running());
  const auto status = retained_payload(broker.port(), prefix_ + "/status", 5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(parse(*status).value("state", ""), "online");

  // A good file with other alarm limits (same broker): reloaded without reconnecting, and
  // the estimator windows go on (the hoist and the estimation inputs are unchanged;
  // tests/service/monitor_reload_test.cc shows the estimates equal).
  good["alarms"] = {{"imbalance", {{"warning", 8}, {"alarm", 12}, {"critical", 25}}}};
  write_config(good);
  d.signal(SIGHUP);
  ASSERT_TRUE(d.log_contains("configuration reloaded", kWait)) << d.log();
  EXPECT_EQ(d.log().find("reconnecting"), std::string::npos);
  EXPECT_NE(d.log().find("the estimator windows are kept"), std::string::npos) << d.log();
  EXPECT_EQ(d.log().find("the estimator windows start empty"), std::string::npos) << d.log();
  EXPECT_TRUE(d.running());
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

// A reload onto a hoist with fewer ropes (six, then the paper's four) takes the alarms of ropes
// 5 and 6 out: each ends with a `removed` event (an active one too), and its retained state
// leaves the broker, so that SCADA does not show an alarm nobody can clear. Those of ropes 1-4
// stay.
TEST_F(DaemonTest, AReloadThatDropsAlarmsSendsRemovedEventsAndClearsTheirRetainedStates) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  TestObserver obs(broker.port(), "obs-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  json config = test_config(broker.port(), prefix_, dir_.file("state"));
  const std::string four_ropes = config["hoist_file"];
  config["hoist_file"] = std::string(CATENARY_SOURCE_DIR) + "/config/hoists/six-rope.json";
  const std::string file = write_config(config);
  DaemonProcess d({"--config", file}, dir_.file("daemon.log"));
  // No data comes: rope 6's deflection sensor alarm is raised after the 1 s grace.
  const std::string gone = prefix_ + "/alarm/sensor/sheave-6-deflection";
  const std::string kept = prefix_ + "/alarm/sensor/sheave-4-deflection";
  ASSERT_TRUE(obs.wait_for([&](const auto& m) { return m.topic == gone && parse(m.payload).value("active", false); },
                           kWait))
      << d.log();
  ASSERT_TRUE(retained_payload(broker.port(), prefix_ + "/alarm/amplitude/catenary-5", 5s)) << d.log();

  config["hoist_file"] = four_ropes;
  write_config(config);
  d.signal(SIGHUP);
  ASSERT_TRUE(d.log_contains("configuration reloaded", kWait)) << d.log();
  EXPECT_TRUE(d.log_contains("removed", kWait)) << d.log();
  // Another hoist: the windows start empty, and the log says why.
  EXPECT_TRUE(d.log_contains("the estimator windows start empty: the new configuration changed the hoist", kWait))
      << d.log();
  auto removed_event = [&](const std::string& type, const std::string& subject) {
    return wait_for_removed(obs, prefix_, type, subject);
  };
  const auto sensor_gone = removed_event("sensor", "sheave-6-deflection");
  ASSERT_TRUE(sensor_gone) << d.log();
  const json e = parse(sensor_gone->payload);
  EXPECT_EQ(e.value("what", ""), "removed");
  EXPECT_EQ(e.value("from", ""), "unack_active");
  EXPECT_EQ(e.value("to", ""), "normal");
  EXPECT_FALSE(e.value("active", true));
  EXPECT_TRUE(removed_event("amplitude", "catenary-6"));
  EXPECT_TRUE(removed_event("collision", "catenary-5-6"));
  // By now every removed event has come: each names rope 5 or 6 (collision/catenary-4-5 too).
  for (const auto& m : obs.received()) {
    const json j = parse(m.payload);
    if (m.topic == prefix_ + "/event/alarm" && j.value("cause", "") == "removed") {
      EXPECT_NE(j.value("subject", "").find_first_of("56"), std::string::npos) << m.payload;
    }
  }
  // Their retained states are gone; rope 4's stays.
  EXPECT_FALSE(retained_payload(broker.port(), gone, 2s));
  EXPECT_FALSE(retained_payload(broker.port(), prefix_ + "/alarm/amplitude/catenary-5", 2s));
  EXPECT_TRUE(retained_payload(broker.port(), kept, 5s));
  EXPECT_TRUE(d.running());
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

// A start on the state file of a larger hoist (six ropes, then the paper's four, the same state
// directory) ends the alarms of ropes 5 and 6 as a reload does: a `removed` event each and
// their retained states cleared; the state file no longer holds them.
TEST_F(DaemonTest, AStartOnTheStateOfALargerHoistRemovesTheAlarmsItNoLongerHas) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  TestObserver obs(broker.port(), "obs-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  json config = test_config(broker.port(), prefix_, dir_.file("state"));
  const std::string four_ropes = config["hoist_file"];
  config["hoist_file"] = std::string(CATENARY_SOURCE_DIR) + "/config/hoists/six-rope.json";
  const std::string file = write_config(config);
  const std::string gone = prefix_ + "/alarm/sensor/sheave-6-deflection";
  const std::string kept = prefix_ + "/alarm/sensor/sheave-4-deflection";
  {
    DaemonProcess d({"--config", file}, dir_.file("daemon-six.log"));
    // No data comes: rope 6's deflection sensor alarm is raised after the 1 s grace.
    ASSERT_TRUE(obs.wait_for([&](const auto& m) { return m.topic == gone && parse(m.payload).value("active", false); },
                             kWait))
        << d.log();
    ASSERT_TRUE(retained_payload(broker.port(), prefix_ + "/alarm/amplitude/catenary-5", 5s)) << d.log();
    d.signal(SIGTERM);
    ASSERT_EQ(d.wait(kWait), 0) << d.log();
  }
  const std::set<std::uint64_t> first_ids = event_ids(obs.received(), prefix_ + "/event/alarm");
  ASSERT_FALSE(first_ids.empty());
  ASSERT_NE(read_text(dir_.file("state/alarms.json")).find("sheave-6-deflection"), std::string::npos);

  config["hoist_file"] = four_ropes;
  write_config(config);
  DaemonProcess d({"--config", file}, dir_.file("daemon-four.log"));
  ASSERT_TRUE(d.log_contains("running", kWait)) << d.log();
  auto removed_event = [&](const std::string& type, const std::string& subject) {
    return wait_for_removed(obs, prefix_, type, subject);
  };
  const auto sensor_gone = removed_event("sensor", "sheave-6-deflection");
  ASSERT_TRUE(sensor_gone) << d.log();
  const json e = parse(sensor_gone->payload);
  EXPECT_EQ(e.value("from", ""), "unack_active");
  EXPECT_EQ(e.value("to", ""), "normal");
  EXPECT_TRUE(removed_event("amplitude", "catenary-6"));
  EXPECT_TRUE(removed_event("collision", "catenary-5-6"));
  EXPECT_TRUE(removed_event("collision", "catenary-4-5"));
  for (const auto& m : obs.received()) {
    const json j = parse(m.payload);
    if (m.topic == prefix_ + "/event/alarm" && j.value("cause", "") == "removed") {
      EXPECT_NE(j.value("subject", "").find_first_of("56"), std::string::npos) << m.payload;
    }
  }
  // Their event ids continue those of the first run.
  EXPECT_GT(e.value("id", std::uint64_t{0}), *first_ids.rbegin());
  EXPECT_FALSE(retained_payload(broker.port(), gone, 2s));
  EXPECT_FALSE(retained_payload(broker.port(), prefix_ + "/alarm/amplitude/catenary-5", 2s));
  EXPECT_TRUE(retained_payload(broker.port(), kept, 5s));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
  EXPECT_EQ(read_text(dir_.file("state/alarms.json")).find("sheave-6-deflection"), std::string::npos);
}

TEST_F(DaemonTest, NotifiesSystemdReadyStatusWatchdogAndStoppingEvenWithTheBrokerDown) {
  MosquittoBroker broker;  // never started: READY=1 must not wait for it
  NotifySocket notify(dir_.file("notify.sock"));
  const std::string config = write_config(test_config(broker.port(), prefix_, dir_.file("state")));
  DaemonProcess d({"--config", config}, dir_.file("daemon.log"),
                  {"NOTIFY_SOCKET=" + notify.path(), "WATCHDOG_USEC=600000"});
  ASSERT_TRUE(eventually([&] { return notify.count("READY=1") == 1; }, kWait)) << d.log();
  EXPECT_GE(notify.count("STATUS=not connected"), 1u);
  // Pings at half the period (0.3 s): the network thread retries, the loop runs.
  EXPECT_TRUE(eventually([&] { return notify.count("WATCHDOG=1") >= 4; }, kWait)) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
  EXPECT_EQ(notify.count("STOPPING=1"), 1u);
}

TEST_F(DaemonTest, ReloadWithOtherBrokerSettingsMovesToTheNewBroker) {
  MosquittoBroker first, second;
  ASSERT_TRUE(first.start());
  ASSERT_TRUE(second.start());
  json config = test_config(first.port(), prefix_, dir_.file("state"));
  const std::string file = write_config(config);
  DaemonProcess d({"--config", file}, dir_.file("daemon.log"));
  ASSERT_TRUE(eventually([&] {
    const auto s = retained_payload(first.port(), prefix_ + "/status", 1s);
    return s && parse(*s).value("state", "") == "online";
  }, kWait)) << d.log();
  config["broker"]["port"] = second.port();
  write_config(config);
  d.signal(SIGHUP);
  ASSERT_TRUE(d.log_contains("reconnecting", kWait)) << d.log();
  // Probed until retained: a probe that subscribes before the daemon publishes gets the
  // message live, without the retain flag, and would wait in vain (seen under TSan).
  ASSERT_TRUE(eventually([&] {
    const auto s = retained_payload(second.port(), prefix_ + "/status", 1s);
    return s && parse(*s).value("state", "") == "online";
  }, kWait)) << d.log();
  // The alarm states are there on the new broker too (republished on connection).
  EXPECT_TRUE(eventually([&] {
    return retained_payload(second.port(), prefix_ + "/alarm/sensor/winder-speed", 1s).has_value();
  }, kWait));
  const auto old = retained_payload(first.port(), prefix_ + "/status", 5s);
  ASSERT_TRUE(old);
  EXPECT_EQ(parse(*old).value("state", ""), "offline");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

TEST_F(DaemonTest, CheckConfigAcceptsTheBundledFileAndNamesTheKeyPathOfABrokenOne) {
  const std::string ok_log = dir_.file("ok.log");
  EXPECT_EQ(run_command({kBinary, "--check-config", std::string(CATENARY_SOURCE_DIR) + "/config/catenaryd.json"}, ok_log), 0)
      << read_text(ok_log);
  EXPECT_NE(read_text(ok_log).find(": ok:"), std::string::npos) << read_text(ok_log);

  json bad = test_config(1883, prefix_, dir_.file("state"));
  bad["estimation"]["startup_grace_s"] = -5;
  bad["prediction"] = {{"modes", "many"}};
  const std::string file = write_config(bad, "bad.json");
  const std::string bad_log = dir_.file("bad.log");
  EXPECT_EQ(run_command({kBinary, "--check-config", file}, bad_log), 2);
  EXPECT_NE(read_text(bad_log).find("/estimation/startup_grace_s"), std::string::npos) << read_text(bad_log);
  EXPECT_NE(read_text(bad_log).find("/prediction/modes"), std::string::npos) << read_text(bad_log);

  // Running on a bad file is a configuration error too; a bad option is a usage error.
  EXPECT_EQ(run_command({kBinary, "--config", file}, dir_.file("run.log")), 2);
  EXPECT_EQ(run_command({kBinary, "--no-such-option"}, dir_.file("usage.log")), 2);
  EXPECT_EQ(run_command({kBinary, "--version"}, dir_.file("version.log")), 0);
  EXPECT_NE(read_text(dir_.file("version.log")).find("catenaryd"), std::string::npos);
}

}  // namespace
}  // namespace catenary::test
