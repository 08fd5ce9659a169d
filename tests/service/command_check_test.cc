// Operator commands that must not act: retained ones, stale ones, and acks or shelves meant
// for another episode (docs/interface.md "Commands"). The pure check first, then through the
// Monitor, where each refusal is published with its reason on event/command.
#include "catenary/service/command_check.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "catenary/config/daemon_config.h"
#include "catenary/service/monitor.h"

namespace catenary::service {
namespace {

constexpr double kT0 = 1765650000.0;

alarm::AlarmState active_state(std::uint64_t last_event_id, double since_s) {
  alarm::AlarmState s;
  s.id = alarm::sensor_id("winder-speed");
  s.isa = alarm::IsaState::kUnackActive;
  s.active = true;
  s.acked = false;
  s.since_s = since_s;
  s.last_event_id = last_event_id;
  return s;
}

wire::AlarmCommand ack() {
  wire::AlarmCommand c;
  c.verb = wire::CommandVerb::kAck;
  c.alarm = alarm::sensor_id("winder-speed");
  return c;
}

TEST(CommandCheck, ACommandOlderThanTheMaximumAgeIsRefused) {
  const config::CommandConfig options;  // 60 s
  const alarm::AlarmState s = active_state(7, kT0);
  wire::AlarmCommand c = ack();
  c.t_s = kT0 + 100 - 61;
  const std::string why = command_refusal(c, {&s, 7}, kT0 + 100, options);
  EXPECT_NE(why.find("61 s before"), std::string::npos) << why;
  EXPECT_NE(why.find("commands.max_age_s"), std::string::npos) << why;
  c.t_s = kT0 + 100 - 59;
  EXPECT_EQ(command_refusal(c, {&s, 7}, kT0 + 100, options), "");
  // From the future by more than the age: a wrong clock at the sender.
  c.t_s = kT0 + 100 + 61;
  EXPECT_NE(command_refusal(c, {&s, 7}, kT0 + 100, options).find("after"), std::string::npos);
  // Switched off.
  c.t_s = kT0 - 86400;
  EXPECT_EQ(command_refusal(c, {&s, 7}, kT0 + 100, config::CommandConfig{.max_age_s = 0}), "");
}

TEST(CommandCheck, AnAckNamingAnotherEpisodeIsRefused) {
  const config::CommandConfig options;
  // The current episode began with event 12 (raised) and went on to 15 (an escalation).
  const alarm::AlarmState s = active_state(15, kT0 + 50);
  wire::AlarmCommand c = ack();
  c.event_id = 12;
  EXPECT_EQ(command_refusal(c, {&s, 12}, kT0 + 60, options), "");
  c.event_id = 15;
  EXPECT_EQ(command_refusal(c, {&s, 12}, kT0 + 60, options), "");
  c.event_id = 9;  // yesterday's episode
  EXPECT_NE(command_refusal(c, {&s, 12}, kT0 + 60, options).find("event 9"), std::string::npos);
  c.event_id = 16;  // not issued yet
  EXPECT_FALSE(command_refusal(c, {&s, 12}, kT0 + 60, options).empty());
  // After a restart the episode's first id is unknown: only the latest names it.
  c.event_id = 12;
  EXPECT_FALSE(command_refusal(c, {&s, std::nullopt}, kT0 + 60, options).empty());
  c.event_id = 15;
  EXPECT_EQ(command_refusal(c, {&s, std::nullopt}, kT0 + 60, options), "");
  // By `since`.
  c.event_id.reset();
  c.since_s = kT0 + 50;
  EXPECT_EQ(command_refusal(c, {&s, 12}, kT0 + 60, options), "");
  c.since_s = kT0 + 10;
  EXPECT_NE(command_refusal(c, {&s, 12}, kT0 + 60, options).find("since"), std::string::npos);
  // An episode named while the alarm is normal has ended.
  alarm::AlarmState normal = s;
  normal.isa = alarm::IsaState::kNormal;
  normal.active = false;
  normal.since_s.reset();
  c.since_s.reset();
  c.event_id = 15;
  EXPECT_NE(command_refusal(c, {&normal, 12}, kT0 + 60, options).find("normal"), std::string::npos);
}

TEST(CommandCheck, StrictCommandsMustCarryTheirTimeAndEpisode) {
  const config::CommandConfig strict{.max_age_s = 60, .strict = true};
  const alarm::AlarmState s = active_state(15, kT0 + 50);
  wire::AlarmCommand c = ack();
  EXPECT_NE(command_refusal(c, {&s, 12}, kT0 + 60, strict).find("\"t\""), std::string::npos);
  c.t_s = kT0 + 59;
  EXPECT_NE(command_refusal(c, {&s, 12}, kT0 + 60, strict).find("episode"), std::string::npos);
  c.event_id = 12;
  EXPECT_EQ(command_refusal(c, {&s, 12}, kT0 + 60, strict), "");
  // Unshelve names no episode.
  wire::AlarmCommand u = c;
  u.verb = wire::CommandVerb::kUnshelve;
  u.event_id.reset();
  EXPECT_EQ(command_refusal(u, {&s, 12}, kT0 + 60, strict), "");
}

TEST(CommandParse, EpisodeAndTimeFieldsAreRead) {
  const auto p = wire::parse_command("alarm/ack", R"({"alarm": "sensor/winder-speed", "t": 1765650000.5, "event_id": 42, "since": 1765649990.25})");
  ASSERT_TRUE(p.command) << p.refusal;
  EXPECT_EQ(p.command->t_s.value_or(0), 1765650000.5);
  EXPECT_EQ(p.command->event_id.value_or(0), 42u);
  EXPECT_EQ(p.command->since_s.value_or(0), 1765649990.25);
  for (const char* bad : {R"({"alarm": "sensor/winder-speed", "t": "now"})",
                          R"({"alarm": "sensor/winder-speed", "event_id": -3})",
                          R"({"alarm": "sensor/winder-speed", "event_id": 0})",
                          R"({"alarm": "sensor/winder-speed", "event_id": 1.5})",
                          R"({"alarm": "sensor/winder-speed", "since": null})"}) {
    const auto r = wire::parse_command("alarm/ack", bad);
    EXPECT_FALSE(r.command) << bad;
    EXPECT_FALSE(r.refusal.empty()) << bad;
  }
}

// Through the pipeline: a stopped speed stream raises sensor/winder-speed (as in
// monitor_test.cc); commands on it are then refused or carried out.
struct Harness {
  config::MonitorConfig config = [] {
    std::string error;
    auto c = config::load_daemon_config(std::string(CATENARY_SOURCE_DIR) + "/config/catenaryd.json", &error);
    EXPECT_TRUE(c) << error;
    c->monitor.estimation.startup_grace_s = 0;
    return c->monitor;
  }();
  InlinePredictor predictor;
  Monitor monitor{config, predictor};
  std::vector<wire::OutMessage> out;
  void send(const std::string& suffix, const std::string& payload, double now, bool retained = false) {
    monitor.on_message(config.topic_prefix + "/" + suffix, payload, now, out, retained);
  }
  std::vector<nlohmann::json> on(const std::string& path) const {
    std::vector<nlohmann::json> r;
    for (const auto& m : out)
      if (m.path == path) r.push_back(nlohmann::json::parse(m.payload));
    return r;
  }
  void raise_speed_alarm() {
    for (int i = 0; i < 50; ++i) {
      const double t = kT0 + 0.1 * i;
      char block[96];
      std::snprintf(block, sizeof block, R"({"t0": %.6f, "dt": 0.05, "v": [0.0, 0.0]})", t);
      send("in/winder/speed", block, t + 0.12);
      monitor.tick(t + 0.12, out);
    }
    monitor.tick(kT0 + 10, out);
  }
};

TEST(MonitorCommands, ARetainedAckIsRefusedWithItsReasonAndChangesNothing) {
  Harness h;
  h.raise_speed_alarm();
  const auto raised = h.on("alarm/sensor/winder-speed");
  ASSERT_FALSE(raised.empty());
  ASSERT_TRUE(raised.back()["active"].get<bool>());
  h.out.clear();
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed"})", kT0 + 11, /*retained=*/true);
  auto replies = h.on("event/command");
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_FALSE(replies[0]["ok"].get<bool>());
  EXPECT_NE(replies[0]["reason"].get<std::string>().find("retained"), std::string::npos) << replies[0].dump();
  EXPECT_TRUE(h.on("event/alarm").empty());
  // The same command live acknowledges.
  h.out.clear();
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed"})", kT0 + 11);
  replies = h.on("event/command");
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(replies[0]["ok"].get<bool>());
}

TEST(MonitorCommands, AnAckIsCarriedOutOnlyOnTheEpisodeItNames) {
  Harness h;
  h.raise_speed_alarm();
  const auto raised = h.on("alarm/sensor/winder-speed");
  ASSERT_FALSE(raised.empty());
  const std::uint64_t id = raised.back()["event_id"].get<std::uint64_t>();
  const double since = raised.back()["since"].get<double>();
  h.out.clear();
  // A stale ack for an earlier episode, then one too old, then the right one.
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed", "event_id": )" + std::to_string(id - 1) + "}", kT0 + 11);
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed", "t": )" + std::to_string(kT0 - 3600) + "}", kT0 + 11);
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed", "since": )" + std::to_string(since - 100) + "}", kT0 + 11);
  EXPECT_TRUE(h.on("event/alarm").empty());
  h.send("cmd/alarm/ack", R"({"alarm": "sensor/winder-speed", "t": )" + std::to_string(kT0 + 10.5) +
                              R"(, "event_id": )" + std::to_string(id) + "}",
         kT0 + 11);
  const auto replies = h.on("event/command");
  ASSERT_EQ(replies.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(replies[size_t(i)]["ok"].get<bool>()) << replies[size_t(i)].dump();
    EXPECT_FALSE(replies[size_t(i)]["reason"].get<std::string>().empty());
  }
  EXPECT_TRUE(replies[3]["ok"].get<bool>()) << replies[3].dump();
  const auto events = h.on("event/alarm");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["cause"], "ack");
}

TEST(MonitorCommands, ARefusedCommandSubscriptionRaisesTheDaemonAlarm) {
  Harness h;
  h.monitor.tick(kT0, h.out);
  h.out.clear();
  h.monitor.report_daemon_condition("commands", true, "the broker refused the subscription (0x87)", kT0 + 1, h.out);
  auto states = h.on("alarm/daemon/commands");
  ASSERT_EQ(states.size(), 1u);
  EXPECT_TRUE(states[0]["active"].get<bool>());
  EXPECT_EQ(states[0]["severity"], "alarm");
  EXPECT_NE(states[0]["message"].get<std::string>().find("0x87"), std::string::npos);
  // It stays through evaluations, and clears when a later subscription is granted.
  h.monitor.tick(kT0 + 5, h.out);
  h.out.clear();
  h.monitor.report_daemon_condition("commands", false, "granted", kT0 + 6, h.out);
  states = h.on("alarm/daemon/commands");
  ASSERT_EQ(states.size(), 1u);
  EXPECT_FALSE(states[0]["active"].get<bool>());
}

}  // namespace
}  // namespace catenary::service
