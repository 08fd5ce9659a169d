#include "catenary/service/monitor.h"

#include "catenary/config/daemon_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace catenary::service {
namespace {

constexpr double kT0 = 1765650000.0;

config::MonitorConfig test_config() {
  std::string error;
  auto c = config::load_daemon_config(std::string(CATENARY_SOURCE_DIR) + "/config/catenaryd.json", &error);
  EXPECT_TRUE(c) << error;
  c->monitor.estimation.startup_grace_s = 0;
  return c->monitor;
}

std::string block(double t0, double dt, const std::vector<double>& v) {
  char head[96];
  std::snprintf(head, sizeof head, "{\"t0\": %.6f, \"dt\": %.6f, \"v\": [", t0, dt);
  std::string s = head;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(v[i]);
  }
  s += "]}";
  return s;
}

struct Harness {
  config::MonitorConfig config = test_config();
  InlinePredictor predictor;
  Monitor monitor{config, predictor};
  std::vector<wire::OutMessage> out;
  std::string topic(const std::string& suffix) const { return config.topic_prefix + "/" + suffix; }
  void send(const std::string& suffix, const std::string& payload, double now) {
    monitor.on_message(topic(suffix), payload, now, out);
  }
  // The payloads published on a topic, in order.
  std::vector<nlohmann::json> on(const std::string& suffix) const {
    std::vector<nlohmann::json> r;
    for (const auto& m : out)
      if (m.path == suffix) r.push_back(nlohmann::json::parse(m.payload));
    return r;
  }
};

TEST(Monitor, BadCommandsAreRefusedWithAReason) {
  Harness h;
  h.send("cmd/alarm/ack", "{not json", kT0);
  h.send("cmd/alarm/ack", R"({"alarm": "collision/catenary-9-10"})", kT0);
  h.send("cmd/alarm/ack", R"({"alarm": "deflection/sheave-4"})", kT0);  // exists, but normal
  h.send("cmd/alarm/shelve", R"({"alarm": "deflection/sheave-4"})", kT0);
  h.send("cmd/reboot", "{}", kT0);
  const auto replies = h.on("event/command");
  ASSERT_EQ(replies.size(), 5u);
  for (const auto& r : replies) {
    EXPECT_FALSE(r["ok"].get<bool>()) << r.dump();
    EXPECT_FALSE(r["reason"].get<std::string>().empty());
  }
  EXPECT_NE(replies[3]["reason"].get<std::string>().find("duration_s"), std::string::npos);
  EXPECT_EQ(h.monitor.counters().commands_refused, 5u);
  EXPECT_TRUE(h.on("event/alarm").empty());
}

// A speed stream that stops raises its sensor alarm; an operator's acknowledgement moves it
// to acknowledged-active, retained and announced as a transition.
TEST(Monitor, StoppedStreamRaisesASensorAlarmThatCanBeAcknowledged) {
  Harness h;
  for (int i = 0; i < 50; ++i) {
    const double t = kT0 + 0.1 * i;
    h.send("in/winder/speed", block(t, 0.05, {0.0, 0.0}), t + 0.12);
    h.monitor.tick(t + 0.12, h.out);
  }
  h.monitor.tick(kT0 + 10, h.out);  // 5 s of silence from a 10 Hz stream
  auto states = h.on("alarm/sensor/winder-speed");
  ASSERT_FALSE(states.empty());
  EXPECT_TRUE(states.back()["active"].get<bool>());
  EXPECT_FALSE(states.back()["acked"].get<bool>());
  EXPECT_NE(states.back()["message"].get<std::string>().find("no samples"), std::string::npos);

  h.out.clear();
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed", "by": "shift-lead"})", kT0 + 11);
  const auto replies = h.on("event/command");
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(replies[0]["ok"].get<bool>());
  states = h.on("alarm/sensor/winder-speed");
  ASSERT_EQ(states.size(), 1u);
  EXPECT_TRUE(states[0]["active"].get<bool>());
  EXPECT_TRUE(states[0]["acked"].get<bool>());
  const auto events = h.on("event/alarm");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["cause"], "ack");
  EXPECT_EQ(events[0]["by"], "shift-lead");
  ASSERT_TRUE(h.out.size() >= 2);
  for (const auto& m : h.out) {
    if (m.path == "event/alarm") {
      EXPECT_TRUE(m.event_id.has_value());
      EXPECT_EQ(m.kind, wire::Kind::kAlarmEvent);
      EXPECT_TRUE(m.durable());
      EXPECT_EQ(m.qos(), 1);
      EXPECT_FALSE(m.retain());
    }
    if (m.path.rfind("alarm/", 0) == 0) {
      EXPECT_EQ(m.kind, wire::Kind::kAlarmState);
      EXPECT_TRUE(m.retain());
    }
  }
}

// An absurd value is flagged by sensor health and never reaches the estimators: the tension
// estimate goes invalid instead of reporting 1e6 MPa times the piston area.
TEST(Monitor, OutOfRangeValuesNeverBecomePhysicalValues) {
  Harness h;
  for (int i = 0; i < 30; ++i) {
    const double t = kT0 + 0.2 * i;
    for (int k = 1; k <= 4; ++k) {
      const double p = (i == 29 && k == 2) ? 1e6 : 6.44;
      h.send("in/equalizer/" + std::to_string(k) + "/pressure", block(t, 0.02, std::vector<double>(10, p)), t + 0.21);
    }
    h.monitor.tick(t + 0.21, h.out);
  }
  h.monitor.tick(kT0 + 7, h.out);
  const auto tension = h.on("estimate/tension");
  ASSERT_FALSE(tension.empty());
  for (const auto& e : tension) {
    if (!e["valid"].get<bool>()) continue;
    EXPECT_LT(e["mean_tension_n"].get<double>(), 140e3) << e.dump();
  }
  EXPECT_FALSE(tension.back()["valid"].get<bool>());
  const auto sensor = h.on("alarm/sensor/cylinder-2-pressure");
  ASSERT_FALSE(sensor.empty());
  EXPECT_TRUE(sensor.back()["active"].get<bool>());
}

// No speed stream: the rotation frequency comes from the deflection spectrum, the groove
// harmonics are fitted at it, and the estimates say where it came from.
TEST(Monitor, WithoutSpeedTheRotationComesFromTheDeflectionSpectrum) {
  Harness h;
  const double c = 9.47, radius = 2.25;  // the paper's cruise: f_rot = c / (2 pi R) = 0.670 Hz
  const double f_rot = c / (2 * M_PI * radius);
  for (int block_i = 0; block_i < 250; ++block_i) {  // 25 s at 500 Hz in 0.1 s blocks
    const double t0 = kT0 + 0.1 * block_i;
    std::vector<double> v(50);
    for (int i = 0; i < 50; ++i) {
      const double theta = 2 * M_PI * f_rot * (t0 + 0.002 * i - kT0);
      v[size_t(i)] = 1.0 * std::sin(theta + 0.3) + 4.53 * std::sin(2 * theta - 1.1);
    }
    for (int k = 1; k <= 4; ++k) h.send("in/sheave/" + std::to_string(k) + "/deflection", block(t0, 0.002, v), t0 + 0.11);
    h.monitor.tick(t0 + 0.11, h.out);
  }
  const auto groove = h.on("estimate/groove/sheave-4");
  ASSERT_FALSE(groove.empty());
  const auto& last = groove.back();
  ASSERT_TRUE(last["valid"].get<bool>()) << last.dump();
  EXPECT_EQ(last["source"], "spectrum");
  // Noise-free signal: the spectrum's interpolated peak is good to 0.2 %, the fit then to 1 %.
  EXPECT_NEAR(last["rotation_hz"].get<double>() / f_rot, 1.0, 0.002);
  EXPECT_NEAR(last["harmonics"][1]["amplitude_mm"].get<double>() / 4.53, 1.0, 0.01);
}

TEST(Monitor, RestoredAlarmsKeepTheirStateAndIds) {
  alarm::EngineSnapshot saved;
  std::uint64_t last_id = 0;
  {
    Harness h;
    for (int i = 0; i < 20; ++i) h.send("in/winder/speed", block(kT0 + 0.1 * i, 0.05, {0, 0}), kT0 + 0.1 * i + 0.1);
    h.monitor.tick(kT0 + 10, h.out);
    for (const auto& m : h.out) if (m.event_id) last_id = std::max(last_id, *m.event_id);
    ASSERT_GT(last_id, 0u);
    saved = h.monitor.alarm_snapshot();
  }
  Harness h2;
  EXPECT_TRUE(h2.monitor.restore_alarms(saved).empty());
  bool active = false;
  for (const auto& m : h2.monitor.alarm_states()) {
    if (m.path != "alarm/sensor/winder-speed") continue;
    active = nlohmann::json::parse(m.payload)["active"].get<bool>();
  }
  EXPECT_TRUE(active);
  h2.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed"})", kT0 + 20);
  for (const auto& m : h2.out) {
    if (m.event_id) {
      EXPECT_GT(*m.event_id, last_id);
    }
  }
}

}  // namespace
}  // namespace catenary::service

namespace catenary::service {
namespace {

// One alarm, one current value: an active alarm's retained state follows its value (more than
// kValueRepublishShare of the limit moved, at most every kValueRepublishS), not only its
// transitions. Rope 1's share rises from 1.25 to 1.40 over 120 s: imbalance critical
// (>= 20 %) throughout, no transition after the first, while the value climbs 15 points.
TEST(Monitor, AnActiveAlarmsStateFollowsItsValue) {
  Harness h;
  const double rise_s = 120, end_s = 150;
  std::vector<double> publish_t;  // when a state of imbalance/rope-1 was published
  for (int i = 0; i * 0.2 < end_s; ++i) {
    const double t = kT0 + 0.2 * i;
    const double b1 = 1.25 + 0.15 * std::min(0.2 * i / rise_s, 1.0);
    for (int k = 1; k <= 4; ++k) {
      const double share = k == 1 ? b1 : (4 - b1) / 3;
      std::vector<double> v(10);
      for (size_t j = 0; j < v.size(); ++j) v[j] = share * 6.44 + 0.005 * std::sin(1.7 * double(i * 10 + j) + k);
      h.send("in/equalizer/" + std::to_string(k) + "/pressure", block(t, 0.02, v), t + 0.21);
    }
    const size_t before = h.out.size();
    h.monitor.tick(t + 0.21, h.out);
    for (size_t m = before; m < h.out.size(); ++m)
      if (h.out[m].path == "alarm/imbalance/rope-1") publish_t.push_back(t + 0.21);
  }
  const auto states = h.on("alarm/imbalance/rope-1");
  ASSERT_FALSE(states.empty());
  const auto& last = states.back();
  ASSERT_TRUE(last["active"].get<bool>()) << last.dump();
  EXPECT_EQ(last["severity"], "critical");
  const double limit = last["limit"].get<double>();
  // The final share is 1.40: |b - 1| = 40 %. The state trails it by at most the share of the
  // limit plus what the value climbs in kValueRepublishS (0.125 points/s), and the smoothing.
  const double slack = kValueRepublishShare * limit + 0.15 * 100 / rise_s * kValueRepublishS + 0.5;
  EXPECT_NEAR(last["value"].get<double>(), 40.0, slack) << last.dump();
  // Republished as it climbed: not only at the transition (the first states).
  EXPECT_GE(publish_t.size(), 5u);
  for (size_t i = 1; i < publish_t.size(); ++i)
    if (publish_t[i - 1] > kT0 + 30) {
      EXPECT_GE(publish_t[i] - publish_t[i - 1], kValueRepublishS - 1e-6);
    }
}

}  // namespace
}  // namespace catenary::service
