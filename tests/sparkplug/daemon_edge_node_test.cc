// catenaryd's Sparkplug B edge node against a real mosquitto on loopback, every message
// decoded by the independent codec (sparkplug-payload via node, spb.js): births after the
// CONNECT, seq across more than 256 data messages, the DCMD alarm commands, a rebirth, the
// NDEATH will with the saved bdSeq after SIGKILL, the NDEATH of a clean stop, and store and
// forward across a primary host outage without a missing alarm transition.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "mosquitto_broker.h"
#include "mqtt_observer.h"
#include "node_tool.h"
#include "paper_daemon_config.h"
#include "text_file.h"
#include "temp_dir.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using sparkplug::testing::node_decode_many;
using sparkplug::testing::node_encode;

constexpr auto kWait = 15s;
// The paper's hoist file: site "yaoqiao", hoist "main" (config/hoists/yaoqiao.json), hence
// the default ids group "yaoqiao", edge node "catenaryd-main", device "main".
std::string node_topic(const std::string& type) { return "spBv1.0/yaoqiao/" + type + "/catenaryd-main"; }
std::string device_topic(const std::string& type) { return node_topic(type) + "/main"; }
const std::string kAlarm = "alarm/sensor/winder-speed";  // fires 1 s after start: no data comes

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

std::string unique_prefix() {
  static int n = 0;
  return "test/s" + std::to_string(getpid()) + "x" + std::to_string(++n);
}

// A decoded message with its topic.
struct Decoded {
  std::string topic;
  json payload;
};

std::vector<Decoded> decode_all(const std::vector<TestObserver::Received>& all) {
  std::vector<std::string> bytes;
  std::vector<std::string> topics;
  for (const auto& r : all) {
    if (r.topic.rfind("spBv1.0/", 0) != 0 || r.topic.rfind("spBv1.0/STATE/", 0) == 0) continue;
    topics.push_back(r.topic);
    bytes.push_back(r.payload);
  }
  std::string error;
  const auto decoded = node_decode_many(bytes, &error);
  EXPECT_TRUE(decoded) << error;
  std::vector<Decoded> out;
  if (!decoded) return out;
  for (size_t i = 0; i < topics.size(); ++i) out.push_back({topics[i], (*decoded)[i]});
  return out;
}

const json* metric(const json& payload, const std::string& name) {
  for (const auto& m : payload["metrics"])
    if (m["name"].is_string() && m["name"] == name) return &m;
  return nullptr;
}

// A metric's value: DATA messages carry no datatype, so the package leaves `value` null and
// the wire field (e.g. longValue of a UInt64) holds it.
const json& value_of(const json& m) { return m["value"].is_null() && m["wire"].is_object() ? m["wire"]["value"] : m["value"]; }

std::int64_t as_int(const json& v) { return v.is_string() ? std::stoll(v.get<std::string>()) : v.get<std::int64_t>(); }

// alias -> name from a DBIRTH.
std::map<std::int64_t, std::string> aliases(const json& dbirth) {
  std::map<std::int64_t, std::string> out;
  for (const auto& m : dbirth["metrics"])
    if (m["name"].is_string() && !m["alias"].is_null()) out[as_int(m["alias"])] = m["name"].get<std::string>();
  return out;
}

std::string encode_or_fail(const json& description) {
  std::string error;
  const auto bytes = node_encode(description, &error);
  EXPECT_TRUE(bytes) << error;
  return bytes.value_or("");
}

class DaemonProcess : public ChildProcess {
 public:
  DaemonProcess(std::vector<std::string> args, std::string log)
      : ChildProcess(command_line(CATENARYD_BINARY, std::move(args)), std::move(log)) {}
};

class SparkplugDaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    REQUIRE_NODE_TOOL();
    std::filesystem::create_directories(dir_.file("state"));
  }
  std::string write_config(const json& sparkplug_section) {
    json c = paper_daemon_config(broker_.port(), prefix_, dir_.file("state"), "catenaryd-" + prefix_.substr(5));
    c["sparkplug"] = sparkplug_section;
    const std::string file = dir_.file("catenaryd.json");
    write_text(file, c.dump(2));
    return file;
  }
  // The next message on `topic` after the first `after` received ones, decoded.
  std::optional<Decoded> next_on(TestObserver& obs, const std::string& topic, size_t after) {
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < kWait) {
      const auto all = obs.received();
      for (size_t i = after; i < all.size(); ++i) {
        if (all[i].topic != topic) continue;
        std::string error;
        const auto d = node_decode_many({all[i].payload}, &error);
        EXPECT_TRUE(d) << error;
        if (!d) return std::nullopt;
        return Decoded{topic, (*d)[0]};
      }
      std::this_thread::sleep_for(20ms);
    }
    return std::nullopt;
  }

  TempDir dir_{"catenaryd-spb-test"};
  MosquittoBroker broker_;
  std::string prefix_ = unique_prefix();
};

TEST_F(SparkplugDaemonTest, BirthsSeqCommandsRebirthAndTheNdeathWillAcrossSigkillAndReconnect) {
  ASSERT_TRUE(broker_.start());
  TestObserver obs(broker_.port(), "spb-obs-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe("spBv1.0/#", 1));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  const std::string config = write_config({{"output", "both"}});
  auto d = std::make_unique<DaemonProcess>(std::vector<std::string>{"--config", config}, dir_.file("daemon.log"));
  ASSERT_TRUE(d->started());

  // NBIRTH: seq 0, bdSeq 0 on the very first start, Node Control/Rebirth false.
  const auto nbirth = next_on(obs, node_topic("NBIRTH"), 0);
  ASSERT_TRUE(nbirth) << d->log();
  EXPECT_EQ(as_int(nbirth->payload["seq"]), 0);
  ASSERT_TRUE(metric(nbirth->payload, "bdSeq"));
  EXPECT_EQ(as_int((*metric(nbirth->payload, "bdSeq"))["value"]), 0);
  ASSERT_TRUE(metric(nbirth->payload, "Node Control/Rebirth"));
  EXPECT_EQ((*metric(nbirth->payload, "Node Control/Rebirth"))["value"], false);
  EXPECT_EQ((*metric(nbirth->payload, "Node Control/Rebirth"))["datatype"], 11);  // Boolean
  EXPECT_EQ(parse(read_text(dir_.file("state/sparkplug.json"))).value("bd_seq", -1), 0);
  // Its own connection, MQTT 5 with Clean Start (mosquitto logs "(p5, c1, ...)"); the
  // native one resumes its session (c0).
  EXPECT_NE(broker_.log().find("as catenaryd-" + prefix_.substr(5) + "-spb (p5, c1,"), std::string::npos) << broker_.log();
  EXPECT_NE(broker_.log().find("as catenaryd-" + prefix_.substr(5) + " (p5, c0,"), std::string::npos) << broker_.log();

  // DBIRTH: seq 1; every metric with a name, a unique alias, a datatype; units as engUnit.
  const auto dbirth = next_on(obs, device_topic("DBIRTH"), 0);
  ASSERT_TRUE(dbirth);
  EXPECT_EQ(as_int(dbirth->payload["seq"]), 1);
  std::set<std::int64_t> seen_aliases;
  for (const auto& m : dbirth->payload["metrics"]) {
    EXPECT_TRUE(m["name"].is_string()) << m;
    ASSERT_FALSE(m["alias"].is_null()) << m;
    EXPECT_TRUE(seen_aliases.insert(as_int(m["alias"])).second) << m;
    EXPECT_TRUE(m["datatype"].is_number()) << m;
    EXPECT_TRUE(m["timestamp"].is_string() || m["timestamp"].is_number()) << m;
  }
  // 4 ropes of the paper's hoist: rope/1..4 tension, in newtons.
  for (int k = 1; k <= 4; ++k) {
    const json* t = metric(dbirth->payload, "rope/" + std::to_string(k) + "/tension_n");
    ASSERT_TRUE(t) << k;
    EXPECT_EQ((*t)["datatype"], 10);  // Double
    EXPECT_EQ((*t)["properties"]["engUnit"]["value"], "N") << *t;
  }
  EXPECT_FALSE(metric(dbirth->payload, "rope/5/tension_n"));
  ASSERT_TRUE(metric(dbirth->payload, kAlarm + "/active"));
  EXPECT_EQ((*metric(dbirth->payload, kAlarm + "/event_id"))["datatype"], 8);  // UInt64
  const auto names = aliases(dbirth->payload);
  std::int64_t alias_of_acked = 0, alias_of_shelved = 0;
  for (const auto& [a, n] : names) {
    if (n == kAlarm + "/acked") alias_of_acked = a;
    if (n == kAlarm + "/shelved") alias_of_shelved = a;
  }

  // The sensor alarm goes active; a DCMD ack acts as cmd/alarm/ack does.
  ASSERT_TRUE(obs.wait_for([&](const auto& m) { return m.topic == prefix_ + "/alarm/sensor/winder-speed" &&
                                                       parse(m.payload).value("active", false); }, kWait));
  const std::string dcmd = device_topic("DCMD");
  ASSERT_EQ(obs.publish(dcmd, encode_or_fail({{"timestamp", 1}, {"metrics", {{{"name", kAlarm + "/ack"}, {"type", "Boolean"}, {"value", true}}}}}), 1), 0);
  const auto acked = obs.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix_ + "/alarm/sensor/winder-speed" && j.value("active", false) && j.value("acked", false);
  }, kWait);
  ASSERT_TRUE(acked) << d->log();
  EXPECT_EQ(parse(acked->payload)["acked_by"], "sparkplug") << acked->payload;
  // Refused as a native command would be: a shelf of 0 s (the log names it).
  ASSERT_EQ(obs.publish(dcmd, encode_or_fail({{"timestamp", 1}, {"metrics", {{{"name", kAlarm + "/shelve_s"}, {"type", "Double"}, {"value", 0.0}}}}}), 1), 0);
  EXPECT_TRUE(d->log_contains("shelve_s", kWait)) << d->log();

  // 300 commands (shelve, unshelve, ...) through the native path: one DDATA each.
  for (int i = 0; i < 300; ++i) {
    const std::string name = i % 2 == 0 ? "shelve" : "unshelve";
    json body = {{"alarm", "sensor/winder-speed"}, {"by", "test"}};
    if (i % 2 == 0) body["duration_s"] = 600;
    ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/" + name, body.dump(), 1), 0);
  }
  // The last one unshelves: wait for the DDATA that says shelved = false after it.
  std::this_thread::sleep_for(1500ms);

  // A rebirth request: NBIRTH seq 0 with the same bdSeq, DBIRTH seq 1.
  const size_t before_rebirth = obs.received().size();
  ASSERT_EQ(obs.publish(node_topic("NCMD"), encode_or_fail({{"timestamp", 1}, {"metrics", {{{"name", "Node Control/Rebirth"}, {"type", "Boolean"}, {"value", true}}}}}), 1), 0);
  const auto rebirth = next_on(obs, node_topic("NBIRTH"), before_rebirth);
  ASSERT_TRUE(rebirth) << d->log();
  EXPECT_EQ(as_int(rebirth->payload["seq"]), 0);
  EXPECT_EQ(as_int((*metric(rebirth->payload, "bdSeq"))["value"]), 0);
  const auto redbirth = next_on(obs, device_topic("DBIRTH"), before_rebirth);
  ASSERT_TRUE(redbirth);
  EXPECT_EQ(as_int(redbirth->payload["seq"]), 1);

  // Every message of the first session, decoded: seq runs 0, 1, 2, ... modulo 256 with no gap.
  const auto all = decode_all(obs.received());
  std::vector<std::int64_t> seqs;
  size_t ddata = 0, shelved_changes = 0;
  bool in_first = false;
  for (const auto& m : all) {
    if (m.topic == node_topic("NBIRTH")) {
      if (in_first) break;  // the rebirth starts again at 0
      in_first = true;
    }
    // The commands this test sent (NCMD, DCMD: no seq) are not the edge node's.
    if (!in_first || m.topic.find("CMD/") != std::string::npos) continue;
    seqs.push_back(as_int(m.payload["seq"]));
    if (m.topic == device_topic("DDATA")) {
      ++ddata;
      for (const auto& x : m.payload["metrics"]) {
        EXPECT_TRUE(x["name"].is_null()) << "DDATA goes by alias only: " << x;
        EXPECT_TRUE(x["datatype"].is_null() || x["datatype"] == 0) << x;
        if (as_int(x["alias"]) == alias_of_shelved) ++shelved_changes;
      }
    }
  }
  RecordProperty("seq_checked_messages", static_cast<int>(seqs.size()));
  RecordProperty("ddata_messages", static_cast<int>(ddata));
  ASSERT_GE(seqs.size(), 300u);
  for (size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], static_cast<std::int64_t>(i % 256)) << "message " << i;
  EXPECT_GE(ddata, 300u);
  // 300 shelve/unshelve, each one change of alarm/.../shelved.
  EXPECT_GE(shelved_changes, 300u);
  EXPECT_NE(alias_of_acked, 0);

  // SIGKILL: the broker publishes the will, an NDEATH with this connection's bdSeq (0).
  const size_t before_kill = obs.received().size();
  d->signal(SIGKILL);
  d->wait(kWait);
  const auto will = next_on(obs, node_topic("NDEATH"), before_kill);
  ASSERT_TRUE(will) << broker_.log();
  EXPECT_EQ(as_int((*metric(will->payload, "bdSeq"))["value"]), 0);
  EXPECT_TRUE(will->payload["seq"].is_null()) << will->payload;

  // Restarted: bdSeq 1, read back from the state directory.
  size_t mark = obs.received().size();
  d = std::make_unique<DaemonProcess>(std::vector<std::string>{"--config", config}, dir_.file("daemon2.log"));
  const auto nbirth2 = next_on(obs, node_topic("NBIRTH"), mark);
  ASSERT_TRUE(nbirth2) << d->log();
  EXPECT_EQ(as_int((*metric(nbirth2->payload, "bdSeq"))["value"]), 1);
  ASSERT_TRUE(next_on(obs, device_topic("DBIRTH"), mark));

  // The broker restarts: the same client reconnects with a new bdSeq (+1 per connection
  // attempt: attempts while the broker is down count too, so it is at least 2), and the will
  // of that new CONNECT carries it (the will is set again before each connect).
  obs.close();
  ASSERT_TRUE(broker_.restart());
  TestObserver obs2(broker_.port(), "spb-obs2-" + prefix_.substr(5));
  ASSERT_TRUE(obs2.subscribe("spBv1.0/#", 1));
  const auto nbirth3 = next_on(obs2, node_topic("NBIRTH"), 0);
  ASSERT_TRUE(nbirth3) << d->log();
  const std::int64_t bd3 = as_int((*metric(nbirth3->payload, "bdSeq"))["value"]);
  EXPECT_GE(bd3, 2);
  EXPECT_EQ(parse(read_text(dir_.file("state/sparkplug.json"))).value("bd_seq", -1), bd3);
  mark = obs2.received().size();
  d->signal(SIGKILL);
  d->wait(kWait);
  const auto will2 = next_on(obs2, node_topic("NDEATH"), mark);
  ASSERT_TRUE(will2) << broker_.log();
  EXPECT_EQ(as_int((*metric(will2->payload, "bdSeq"))["value"]), bd3);

  // A clean stop (SIGTERM) sends the NDEATH of its connection (the next bdSeq after the restart).
  mark = obs2.received().size();
  d = std::make_unique<DaemonProcess>(std::vector<std::string>{"--config", config}, dir_.file("daemon3.log"));
  const auto nbirth4 = next_on(obs2, node_topic("NBIRTH"), mark);
  ASSERT_TRUE(nbirth4) << d->log();
  EXPECT_EQ(as_int((*metric(nbirth4->payload, "bdSeq"))["value"]), bd3 + 1);
  ASSERT_TRUE(next_on(obs2, device_topic("DBIRTH"), mark));
  mark = obs2.received().size();
  d->signal(SIGTERM);
  EXPECT_EQ(d->wait(kWait), 0) << d->log();
  const auto ndeath = next_on(obs2, node_topic("NDEATH"), mark);
  ASSERT_TRUE(ndeath) << d->log();
  EXPECT_EQ(as_int((*metric(ndeath->payload, "bdSeq"))["value"]), bd3 + 1);
}

TEST_F(SparkplugDaemonTest, WaitsForThePrimaryHostAndForwardsEveryAlarmTransitionOfItsOutage) {
  ASSERT_TRUE(broker_.start());
  TestObserver obs(broker_.port(), "spb-host-" + prefix_.substr(5));
  ASSERT_TRUE(obs.subscribe("spBv1.0/#", 1));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  const std::string state = "spBv1.0/STATE/scada";
  const auto state_payload = [](bool online, std::int64_t ms) {
    return json{{"online", online}, {"timestamp", ms}}.dump();
  };
  const std::string config = write_config({{"output", "both"}, {"primary_host_id", "scada"}});
  DaemonProcess d({"--config", config}, dir_.file("daemon.log"));
  ASSERT_TRUE(d.started());

  // No host yet: no births (the sensor alarms fire meanwhile, natively).
  ASSERT_TRUE(obs.wait_for([&](const auto& m) { return m.topic == prefix_ + "/alarm/sensor/winder-speed" &&
                                                       parse(m.payload).value("active", false); }, kWait));
  EXPECT_EQ(obs.count(node_topic("NBIRTH")), 0u);
  // The host comes online (retained, as a host application publishes it): births.
  size_t mark = obs.received().size();
  ASSERT_EQ(obs.publish(state, state_payload(true, 1000), 1, true), 0);
  ASSERT_TRUE(next_on(obs, node_topic("NBIRTH"), mark)) << d.log();

  // The host goes offline: NDEATH, then a new connection waits for it.
  mark = obs.received().size();
  ASSERT_EQ(obs.publish(state, state_payload(false, 2000), 1, true), 0);
  ASSERT_TRUE(next_on(obs, node_topic("NDEATH"), mark)) << d.log();
  std::this_thread::sleep_for(500ms);
  const size_t outage_start = obs.received().size();
  // Transitions during the outage: ack, shelve, unshelve (each an event/alarm with its id).
  ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/ack", R"({"alarm":"sensor/winder-speed","by":"test"})", 1), 0);
  ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/shelve", R"({"alarm":"sensor/winder-speed","by":"test","duration_s":60})", 1), 0);
  ASSERT_EQ(obs.publish(prefix_ + "/cmd/alarm/unshelve", R"({"alarm":"sensor/winder-speed","by":"test"})", 1), 0);
  std::this_thread::sleep_for(1500ms);
  const size_t outage_end = obs.received().size();
  std::set<std::uint64_t> outage_events;
  size_t ddata_in_outage = 0;
  {
    const auto all = obs.received();
    for (size_t i = outage_start; i < outage_end; ++i) {
      if (all[i].topic == device_topic("DDATA")) ++ddata_in_outage;
      if (all[i].topic != prefix_ + "/event/alarm") continue;
      const json j = parse(all[i].payload);
      if (j.is_object() && j.value("subject", "") == "winder-speed") outage_events.insert(j["id"].get<std::uint64_t>());
    }
  }
  EXPECT_EQ(ddata_in_outage, 0u);
  ASSERT_GE(outage_events.size(), 3u);

  // The host returns (a newer timestamp): births, then the stored records as historical DDATA.
  mark = obs.received().size();
  ASSERT_EQ(obs.publish(state, state_payload(true, 3000), 1, true), 0);
  const auto dbirth = next_on(obs, device_topic("DBIRTH"), mark);
  ASSERT_TRUE(dbirth) << d.log();
  std::this_thread::sleep_for(1500ms);
  const auto names = aliases(dbirth->payload);
  std::vector<TestObserver::Received> after;
  {
    const auto all = obs.received();
    after.assign(all.begin() + static_cast<std::ptrdiff_t>(mark), all.end());
  }
  std::set<std::uint64_t> forwarded_events;
  size_t historical = 0;
  for (const auto& m : decode_all(after)) {
    if (m.topic != device_topic("DDATA")) continue;
    for (const auto& x : m.payload["metrics"]) {
      if (!x["isHistorical"].get<bool>()) continue;
      ++historical;
      const auto it = names.find(as_int(x["alias"]));
      ASSERT_NE(it, names.end()) << x;
      if (it->second == kAlarm + "/event_id" && !x["isNull"].get<bool>())
        forwarded_events.insert(static_cast<std::uint64_t>(as_int(value_of(x))));
    }
  }
  RecordProperty("historical_metrics", static_cast<int>(historical));
  RecordProperty("outage_transitions", static_cast<int>(outage_events.size()));
  EXPECT_GT(historical, 0u);
  for (const std::uint64_t id : outage_events)
    EXPECT_TRUE(forwarded_events.count(id)) << "alarm transition " << id << " of the outage was not forwarded";
  EXPECT_TRUE(std::filesystem::is_empty(dir_.file("state/sparkplug-forward")));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

}  // namespace
}  // namespace catenary::test
