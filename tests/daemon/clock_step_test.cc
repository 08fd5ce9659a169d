// The monitor run as the daemon runs it (Daemon::service_now_s): every reading of an injected
// clock through the service clock, the monitor on service time, a detected wall-clock step
// setting its shown offset. Steps of +1 h and -1 h in the middle of a delay, a shelf and a
// live stream: durations are kept, what is shown follows the new wall clock.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "catenary/config/daemon_config.h"
#include "catenary/daemon/service_clock.h"
#include "catenary/service/monitor.h"

namespace catenary::daemon {
namespace {

constexpr double kT0 = 1765650000.0;  // the wall clock at start (epoch s)
constexpr double kMono0 = 5000;       // the monotonic clock at start (any origin)
constexpr double kLoopS = 0.1;        // the daemon's tick period
constexpr double kOnDelayS = 20;      // configured on daemon/commands below
constexpr double kOffDelayS = 30;
constexpr double kShelveS = 600;
// Delays end and shelves expire in Monitor::tick, which evaluates every publish interval
// (1 s in the bundled configuration): a transition is seen at most that (plus one loop) after
// its deadline. Its published "t" is the deadline itself.
constexpr double kSeenWithinS = 1.0 + kLoopS + 1e-6;
constexpr double kTimeTolS = 1e-3;  // exact in arithmetic; epoch s near 1.8e9 as doubles

const double kSteps[] = {3600, -3600};

config::MonitorConfig live_config() {
  std::string error;
  auto c = config::load_daemon_config(std::string(CATENARY_SOURCE_DIR) + "/config/catenaryd.json", &error);
  EXPECT_TRUE(c) << error;
  c->monitor.estimation.startup_grace_s = 0;
  for (alarm::AlarmRule& r : c->monitor.rules)
    if (r.id == alarm::daemon_id("commands")) {
      r.on_delay_s = kOnDelayS;
      r.off_delay_s = kOffDelayS;
    }
  return c->monitor;
}

std::string speed_block(double t0_s) {
  char s[96];
  std::snprintf(s, sizeof s, "{\"t0\": %.6f, \"dt\": 0.05, \"v\": [0.0, 0.0]}", t0_s);
  return s;
}

struct Seen {
  nlohmann::json payload;
  double mono_s = 0;  // when the loop saw it
  double wall_s = 0;  // ... and what the wall clock then said
};

struct Live {
  config::MonitorConfig config = live_config();
  service::InlinePredictor predictor;
  service::Monitor monitor{config, predictor};
  double wall_s = kT0, mono_s = kMono0;  // the injected clock
  ServiceClock clock{{wall_s, mono_s}};
  std::uint64_t steps_reported = 0;
  std::vector<Seen> seen;  // every message published, with when
  std::vector<wire::OutMessage> out;
  bool stream = false;     // feed winder speed at 10 Hz, stamped by the sensor's own clock
  double sensor_s = kT0;   // the sensor's clock: true elapsed time, steps of the box's clock
                           // do not move it

  double now() {
    if (clock.observe({wall_s, mono_s})) {
      ++steps_reported;
      monitor.set_wall_offset_s(clock.wall_offset_s());
      for (auto& m : monitor.alarm_states()) out.push_back(std::move(m));
      EXPECT_TRUE(monitor.take_alarms_changed());  // the daemon saves the states then
    }
    return clock.now_s();
  }
  void collect() {
    for (const auto& m : out)
      if (!m.payload.empty()) seen.push_back({nlohmann::json::parse(m.payload), mono_s, wall_s});
    out.clear();
  }
  // The main loop for duration_s: the clocks advance, the stream arrives, the monitor ticks.
  void run(double duration_s) {
    const double end = mono_s + duration_s - 1e-9;
    while (mono_s < end) {
      wall_s += kLoopS;
      mono_s += kLoopS;
      sensor_s += kLoopS;
      const double t = now();
      if (stream) monitor.on_message(config.topic_prefix + "/in/winder/speed", speed_block(sensor_s - 0.1), t, out);
      monitor.tick(t, out);
      collect();
    }
  }
  void step(double size_s) { wall_s += size_s; }
  void command(const std::string& verb, const std::string& json) {
    monitor.on_message(config.topic_prefix + "/cmd/alarm/" + verb, json, now(), out);
    collect();
  }
  void commands_condition(bool present) {
    monitor.report_daemon_condition("commands", present, present ? "refused" : "granted", now(), out);
    collect();
  }
  // The first event of alarm type/subject going to `to` (an ISA state) seen at or after
  // mono_s_from.
  std::optional<Seen> event(const std::string& type, const std::string& subject, const std::string& to,
                            double mono_s_from) const {
    for (const Seen& s : seen)
      if (s.mono_s >= mono_s_from && s.payload.contains("from") && s.payload["type"] == type &&
          s.payload["subject"] == subject && s.payload["to"] == to)
        return s;
    return std::nullopt;
  }
};

TEST(ClockStep, AnOnDelayLastsItsElapsedTimeAcrossAStep) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    Live live;
    live.run(5);
    const double began_mono = live.mono_s, began_wall = live.wall_s;
    live.commands_condition(true);
    live.run(kOnDelayS / 2);
    live.step(step);
    live.run(kOnDelayS);
    const auto raised = live.event("daemon", "commands", "unack_active", began_mono);
    ASSERT_TRUE(raised);
    EXPECT_GE(raised->mono_s - began_mono, kOnDelayS);
    EXPECT_LE(raised->mono_s - began_mono, kOnDelayS + kSeenWithinS);
    // Shown on the new wall clock: the deadline, moved by the step.
    EXPECT_NEAR(raised->payload["t"].get<double>(), began_wall + kOnDelayS + step, kTimeTolS);
    EXPECT_EQ(live.steps_reported, 1u);
  }
}

TEST(ClockStep, AnOffDelayLastsItsElapsedTimeAcrossAStep) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    Live live;
    live.commands_condition(true);
    live.run(kOnDelayS + 2);
    ASSERT_TRUE(live.event("daemon", "commands", "unack_active", kMono0));
    const double cleared_mono = live.mono_s, cleared_wall = live.wall_s;
    live.commands_condition(false);
    live.run(kOffDelayS / 3);
    live.step(step);
    live.run(kOffDelayS);
    const auto back = live.event("daemon", "commands", "rtn_unack", cleared_mono);
    ASSERT_TRUE(back);
    EXPECT_GE(back->mono_s - cleared_mono, kOffDelayS);
    EXPECT_LE(back->mono_s - cleared_mono, kOffDelayS + kSeenWithinS);
    EXPECT_NEAR(back->payload["t"].get<double>(), cleared_wall + kOffDelayS + step, kTimeTolS);
  }
}

TEST(ClockStep, AShelfLastsItsDurationAcrossAStep) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    Live live;
    live.commands_condition(true);
    live.run(kOnDelayS + 2);
    const double shelved_mono = live.mono_s, shelved_wall = live.wall_s;
    live.command("shelve", R"({"alarm": "daemon/commands", "duration_s": 600, "by": "shift-lead"})");
    const auto shelved = live.event("daemon", "commands", "shelved", shelved_mono);
    ASSERT_TRUE(shelved);
    live.run(kShelveS / 2);
    live.step(step);
    live.run(kShelveS);
    // The condition is still present: the shelf's end raises it again.
    const auto ended = live.event("daemon", "commands", "unack_active", shelved_mono);
    ASSERT_TRUE(ended);
    EXPECT_EQ(ended->payload["cause"], "expiry");
    EXPECT_GE(ended->mono_s - shelved_mono, kShelveS);
    EXPECT_LE(ended->mono_s - shelved_mono, kShelveS + kSeenWithinS);
    EXPECT_NEAR(ended->payload["t"].get<double>(), shelved_wall + kShelveS + step, kTimeTolS);
  }
}

TEST(ClockStep, TheStepIsReportedOnceWithItsSize) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    ServiceClock clock({kT0, kMono0});
    std::vector<ClockStep> reported;
    for (int i = 1; i <= 100; ++i) {
      const double wall = kT0 + 0.1 * i + (i > 50 ? step : 0);
      if (auto s = clock.observe({wall, kMono0 + 0.1 * i})) reported.push_back(*s);
    }
    ASSERT_EQ(reported.size(), 1u);
    EXPECT_NEAR(reported[0].size_s, step, 1e-6);
    EXPECT_EQ(reported[0].forward(), step > 0);
  }
}

TEST(ClockStep, ShownAndSavedTimesFollowTheNewWallClock) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    Live live;
    live.commands_condition(true);
    live.run(kOnDelayS + 2);
    const double raised_wall = live.wall_s - 2;  // the deadline, to the loop's resolution
    live.step(step);
    live.run(3);
    const double seen_from = live.mono_s;
    live.run(2);
    // Every estimate/health published since carries the wall clock of its tick (the injected
    // clock has no reading jitter: to the double's resolution).
    int health = 0;
    for (const Seen& s : live.seen)
      if (s.mono_s >= seen_from && s.payload.contains("accepted_samples")) {
        ++health;
        EXPECT_NEAR(s.payload["t"].get<double>(), s.wall_s, kTimeTolS);
      }
    EXPECT_GE(health, 1);
    // The saved states: every time as the wall clock now says; the alarm's since moved with it.
    const alarm::EngineSnapshot saved = live.monitor.alarm_snapshot();
    const alarm::AlarmRecord* rec = nullptr;
    for (const auto& r : saved.alarms)
      if (r.state.id == alarm::daemon_id("commands")) rec = &r;
    ASSERT_TRUE(rec);
    ASSERT_TRUE(rec->state.since_s && rec->state.updated_s && rec->tracker.last_t_s);
    EXPECT_NEAR(*rec->state.since_s, raised_wall + step, kLoopS + kTimeTolS);
    EXPECT_NEAR(*rec->state.updated_s, live.wall_s, 1.0 + kTimeTolS);
    EXPECT_NEAR(*rec->tracker.last_t_s, live.wall_s, 1.0 + kTimeTolS);
    for (const auto& r : saved.alarms) {
      if (r.tracker.last_t_s) {
        EXPECT_NEAR(*r.tracker.last_t_s, live.wall_s, 1.0 + kTimeTolS) << r.state.id.text();
      }
    }

    // A restart: the next run starts on the new wall clock and takes the saved states as they are.
    config::MonitorConfig next_config = live_config();
    service::InlinePredictor next_predictor;
    service::Monitor next(next_config, next_predictor);
    EXPECT_TRUE(next.restore_alarms(saved).empty());
    const alarm::EngineSnapshot again = next.alarm_snapshot();
    for (const auto& r : again.alarms) {
      if (r.state.id == alarm::daemon_id("commands")) {
        EXPECT_EQ(r.state.since_s, rec->state.since_s);
      }
    }
  }
}

TEST(ClockStep, ACommandStampedWithTheNewWallClockIsTakenAfterAStep) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    Live live;
    live.config.commands.strict = true;  // "t" and the episode's "since" required, and checked
    live.commands_condition(true);
    live.run(kOnDelayS + 2);
    live.step(step);
    live.run(1);
    const auto raised = live.event("daemon", "commands", "unack_active", kMono0);
    ASSERT_TRUE(raised);
    // What an operator's display knows: the state as published since the step.
    double since = 0;
    for (const Seen& s : live.seen)
      if (!s.payload.contains("from") && s.payload.contains("since") && s.payload["type"] == "daemon" &&
          s.payload["subject"] == "commands" && s.payload["since"].is_number())
        since = s.payload["since"].get<double>();
    EXPECT_NEAR(since, raised->payload["t"].get<double>() + step, kTimeTolS);
    char ack[200];
    std::snprintf(ack, sizeof ack, R"({"alarm": "daemon/commands", "by": "shift-lead", "t": %.6f, "since": %.6f})",
                  live.wall_s, since);
    const std::size_t before = live.seen.size();
    live.command("ack", ack);
    bool accepted = false;
    for (std::size_t i = before; i < live.seen.size(); ++i)
      if (live.seen[i].payload.contains("ok")) {
        accepted = live.seen[i].payload["ok"].get<bool>();
        EXPECT_TRUE(accepted) << live.seen[i].payload.dump();
        EXPECT_NEAR(live.seen[i].payload["t"].get<double>(), live.wall_s, kTimeTolS);
      }
    EXPECT_TRUE(accepted);
  }
}

TEST(ClockStep, AStreamThatKeepsArrivingStaysFreshAndOneThatStopsGoesStaleOnTime) {
  for (const double step : kSteps) {
    SCOPED_TRACE(step);
    Live live;
    live.stream = true;
    live.run(5);
    live.step(step);
    live.run(20);
    EXPECT_FALSE(live.event("sensor", "winder-speed", "unack_active", kMono0)) << "stale across the step";
    EXPECT_EQ(live.monitor.ingest_counters().accepted_messages, live.monitor.ingest_counters().messages);

    // Stopped: stale after its threshold (5 usual intervals of 0.1 s, floor 0.5 s: health.h)
    // of elapsed time, as without a step: not at once, not an hour later.
    const double stopped_mono = live.mono_s;
    live.stream = false;
    live.run(5);
    const auto stale = live.event("sensor", "winder-speed", "unack_active", stopped_mono);
    ASSERT_TRUE(stale);
    EXPECT_GE(stale->mono_s - stopped_mono, 0.5 - kLoopS);
    EXPECT_LE(stale->mono_s - stopped_mono, 0.5 + kSeenWithinS + kLoopS);
  }
}

}  // namespace
}  // namespace catenary::daemon
