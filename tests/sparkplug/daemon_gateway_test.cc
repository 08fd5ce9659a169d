// catenaryd reading a channel from a Sparkplug B gateway (docs/sparkplug.md, "Gateways in")
// through a real mosquitto on loopback. The gateway's messages are written by the independent
// codec (sparkplug-payload via node, spb.js): its winder speed feeds the pipeline with the
// channel's scale applied once, its NDEATH makes the channel stale at once (the sensor alarm
// names the death, not an age), and data with an alias its birth lacked asks for a rebirth.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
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
#include "temp_dir.h"
#include "text_file.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

constexpr auto kWait = 15s;
const std::string kGroup = "site", kEdge = "gw", kDevice = "plc1";
std::string node_topic(const std::string& type) { return "spBv1.0/" + kGroup + "/" + type + "/" + kEdge; }
std::string device_topic(const std::string& type) { return node_topic(type) + "/" + kDevice; }

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string encode_or_fail(const json& description) {
  std::string error;
  const auto bytes = sparkplug::testing::node_encode(description, &error);
  EXPECT_TRUE(bytes) << error;
  return bytes.value_or("");
}

// The first message after the first `after` received ones that satisfies pred.
std::optional<TestObserver::Received> wait_after(TestObserver& obs, size_t after,
                                                 const std::function<bool(const TestObserver::Received&)>& pred) {
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < kWait) {
    const auto all = obs.received();
    for (size_t i = after; i < all.size(); ++i)
      if (pred(all[i])) return all[i];
    std::this_thread::sleep_for(20ms);
  }
  return std::nullopt;
}

class DaemonGatewayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    REQUIRE_NODE_TOOL();
    std::filesystem::create_directories(dir_.file("state"));
  }
  // The gateway's births: NBIRTH (bdSeq, seq 0), DBIRTH (seq 1) declaring the speed as a
  // DoubleArray at 10 Hz (dt_s) under alias 10, in cm/s.
  void birth(TestObserver& gw, int bd_seq) {
    seq_ = 0;
    ASSERT_EQ(gw.publish(node_topic("NBIRTH"),
                         encode_or_fail({{"timestamp", now_ms()}, {"seq", seq_++},
                                         {"metrics", {{{"name", "bdSeq"}, {"type", "Int64"}, {"value", bd_seq}},
                                                      {{"name", "Node Control/Rebirth"}, {"type", "Boolean"}, {"value", false}}}}}),
                         1), 0);
    ASSERT_EQ(gw.publish(device_topic("DBIRTH"),
                         encode_or_fail({{"timestamp", now_ms()}, {"seq", seq_++},
                                         {"metrics", {{{"name", "Winder/Speed"}, {"alias", 10}, {"type", "DoubleArray"},
                                                       {"value", json::array()},
                                                       {"properties", {{"dt_s", {{"type", "Double"}, {"value", 0.1}}}}}}}}}),
                         1), 0);
  }
  // One DDATA: 5 samples of raw_cm_per_s at 10 Hz from t0_ms.
  void data(TestObserver& gw, double raw_cm_per_s, std::int64_t t0, int alias = 10) {
    ASSERT_EQ(gw.publish(device_topic("DDATA"),
                         encode_or_fail({{"timestamp", now_ms()}, {"seq", seq_++ % 256},
                                         {"metrics", {{{"alias", alias}, {"type", "DoubleArray"}, {"timestamp", t0},
                                                       {"value", std::vector<double>(5, raw_cm_per_s)}}}}}),
                         1), 0);
  }

  TempDir dir_{"catenaryd-gateway-test"};
  MosquittoBroker broker_;
  std::string prefix_ = "test/g" + std::to_string(getpid());
  int seq_ = 0;
};

TEST_F(DaemonGatewayTest, AGatewayFeedsItsChannelItsDeathMakesItStaleAtOnceAndAnUnknownAliasAsksForARebirth) {
  ASSERT_TRUE(broker_.start());
  TestObserver obs(broker_.port(), "gw-obs-" + std::to_string(getpid()));
  ASSERT_TRUE(obs.subscribe(prefix_ + "/#", 1));
  ASSERT_TRUE(obs.subscribe("spBv1.0/" + kGroup + "/NCMD/#", 1));
  TestObserver gw(broker_.port(), "gw-" + std::to_string(getpid()));

  // The winder speed from the gateway, in cm/s: scale 0.01 gives m/s.
  json c = paper_daemon_config(broker_.port(), prefix_, dir_.file("state"), "catenaryd-gw-" + std::to_string(getpid()));
  c["channels"] = {{{"channel", "winder-speed"}, {"scale", 0.01},
                    {"sparkplug", {{"group_id", kGroup}, {"edge_node_id", kEdge}, {"device_id", kDevice},
                                   {"metric", "Winder/Speed"}}}}};
  const std::string config = dir_.file("catenaryd.json");
  write_text(config, c.dump(2));
  ChildProcess d(command_line(CATENARYD_BINARY, {"--config", config}), dir_.file("daemon.log"));
  ASSERT_TRUE(d.started());
  ASSERT_TRUE(d.log_contains("1 channels read from Sparkplug gateways", kWait)) << d.log();
  ASSERT_TRUE(obs.wait_for([&](const auto& m) { return m.topic == prefix_ + "/status" && parse(m.payload).value("state", "") == "online"; }, kWait));
  // The subscriptions are in place once the daemon reports its connection.
  ASSERT_TRUE(d.log_contains("connected to", kWait)) << d.log();

  // Births, then 150 cm/s for 14 s: estimate/rotation reads 1.5 m/s from the speed stream (the
  // scale applied once: 150 m/s or 0.015 m/s would be applied twice or not at all).
  birth(gw, 4);
  auto speed_seen = [&](double v) {
    return [&, v](const TestObserver::Received& m) {
      if (m.topic != prefix_ + "/estimate/rotation") return false;
      const json j = parse(m.payload);
      return j.value("source", "") == "speed" && j["speed_m_per_s"].is_number() &&
             std::abs(j["speed_m_per_s"].get<double>() - v) < 1e-9;
    };
  };
  // A real-time stream: block i holds [t0 + 0.5 i, t0 + 0.5 (i + 1)) and is sent once its
  // last sample is due (the encoder takes ~0.2 s of the 0.5).
  const size_t before_data = obs.received().size();
  const std::int64_t t0 = now_ms();
  for (int i = 0; i < 28; ++i) {
    std::this_thread::sleep_until(std::chrono::system_clock::time_point(std::chrono::milliseconds(t0 + 500 * (i + 1))));
    data(gw, 150, t0 + 500 * i);
  }
  EXPECT_TRUE(wait_after(obs, before_data, speed_seen(1.5))) << [&] {
    std::string last;
    for (const auto& m : obs.received())
      if (m.topic == prefix_ + "/estimate/rotation" || m.topic == prefix_ + "/estimate/health") last = m.topic + " " + m.payload;
    return last;
  }();
  // The sensor alarm of the speed (active since the start: no data) has cleared, after its
  // off-delay of 10 s.
  EXPECT_TRUE(wait_after(obs, before_data, [&](const auto& m) {
    return m.topic == prefix_ + "/alarm/sensor/winder-speed" && !parse(m.payload).value("active", true);
  })) << d.log();

  // NDEATH with the birth's bdSeq: the speed is stale at once, the alarm says why.
  const size_t before_death = obs.received().size();
  ASSERT_EQ(gw.publish(node_topic("NDEATH"),
                       encode_or_fail({{"timestamp", now_ms()}, {"metrics", {{{"name", "bdSeq"}, {"type", "Int64"}, {"value", 4}}}}}),
                       1), 0);
  const auto stale = wait_after(obs, before_death, [&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix_ + "/alarm/sensor/winder-speed" && j.value("active", false) &&
           j.value("message", "").find("NDEATH of site/gw") != std::string::npos;
  });
  ASSERT_TRUE(stale) << d.log();

  // Born again; data under an alias the DBIRTH did not declare: catenaryd asks the node for a
  // rebirth (NCMD Node Control/Rebirth = true).
  birth(gw, 5);
  const size_t before_unknown = obs.received().size();
  data(gw, 150, now_ms() - 500, 99);
  const auto ncmd = wait_after(obs, before_unknown, [&](const auto& m) { return m.topic == node_topic("NCMD"); });
  ASSERT_TRUE(ncmd) << d.log();
  std::string error;
  const auto decoded = sparkplug::testing::node_decode(ncmd->payload, &error);
  ASSERT_TRUE(decoded) << error;
  bool rebirth = false;
  for (const auto& m : (*decoded)["metrics"])
    rebirth = rebirth || (m["name"] == "Node Control/Rebirth" && m["value"] == true);
  EXPECT_TRUE(rebirth) << decoded->dump();

  // A reload (SIGHUP) starts a new gateway input: born again, the gateway feeds it.
  d.signal(SIGHUP);
  ASSERT_TRUE(d.log_contains("configuration reloaded", kWait)) << d.log();
  birth(gw, 6);
  const size_t before_reload_data = obs.received().size();
  const std::int64_t t1 = now_ms();
  for (int i = 0; i < 6; ++i) {
    std::this_thread::sleep_until(std::chrono::system_clock::time_point(std::chrono::milliseconds(t1 + 500 * (i + 1))));
    data(gw, 200, t1 + 500 * i);
  }
  EXPECT_TRUE(wait_after(obs, before_reload_data, speed_seen(2.0))) << d.log();
}

}  // namespace
}  // namespace catenary::test
