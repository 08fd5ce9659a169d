// A reload's new Monitor takes the windows of the one it replaces when the hoist and the
// estimation inputs are unchanged (Monitor::take_windows, service/window_inputs.h): its
// estimates go on as if nothing had happened; with another hoist they start empty.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

#include "catenary/config/daemon_config.h"
#include "catenary/service/monitor.h"
#include "catenary/service/window_inputs.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"

namespace catenary::service {
namespace {

const std::string kSource = CATENARY_SOURCE_DIR;

config::MonitorConfig paper_config() {
  std::string error;
  auto c = config::load_daemon_config(kSource + "/config/catenaryd.json", &error);
  EXPECT_TRUE(c) << error;
  return c ? c->monitor : config::MonitorConfig{};
}

// The first trip of the repaired hoist's scenario (the paper's hoist, all streams at their
// rates), without the transverse simulation: what the estimators need, quickly.
const std::vector<synth::SynthRecord>& records() {
  static const std::vector<synth::SynthRecord> r = [] {
    std::string error;
    auto s = synth::load_scenario_file(kSource + "/config/scenarios/repaired.json", &error);
    EXPECT_TRUE(s) << error;
    s->trips.resize(1);
    s->transverse.stream.enabled = false;
    const synth::GenerateResult g = synth::generate(*s);
    EXPECT_TRUE(g.ok) << g.message;
    return g.records;
  }();
  return r;
}

// The estimate/... payloads (the health's counters aside) a monitor published, in order.
std::vector<std::string> estimates(const std::vector<wire::OutMessage>& out) {
  std::vector<std::string> e;
  for (const auto& m : out)
    if (m.kind == wire::Kind::kEstimate && m.path != "estimate/health") e.push_back(m.path + " " + m.payload);
  return e;
}

// Feeds the records received in [from_s, to_s) of the log (relative to its first), a tick
// before each as --replay does.
void feed(Monitor& m, double from_s, double to_s, std::vector<wire::OutMessage>& out) {
  const double t0 = records().front().receive_time_s;
  for (const auto& r : records()) {
    const double rel = r.receive_time_s - t0;
    if (rel < from_s || rel >= to_s) continue;
    m.tick(r.receive_time_s, out);
    m.on_message(r.topic, r.payload, r.receive_time_s, out);
  }
}

// 10 s of rest, then the trip: at 50 s the harmonic window (20 s) is full of the trip.
constexpr double kReloadS = 50;
constexpr double kEndS = 62;

TEST(WindowInputs, AlarmPredictionAndCommandChangesKeepTheWindowsTheHoistAndTheEstimatorsDoNot) {
  const config::MonitorConfig a = paper_config();
  config::MonitorConfig b = a;
  b.rules.front().warning = 1;  // an alarm limit
  b.rules.pop_back();           // an alarm fewer
  b.prediction.interval_s = 30;
  b.commands.max_age_s = 5;
  EXPECT_EQ(window_inputs_change(a, b), "");

  auto changed = [&](auto edit) {
    config::MonitorConfig c = a;
    edit(c);
    return window_inputs_change(a, c);
  };
  EXPECT_NE(changed([](auto& c) { c.hoist.standard_trip.cruise_speed_m_per_s += 0.1; }).find("hoist"), std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.hoist.parameters.main_rope_count = 6; }).find("hoist"), std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.estimation.harmonics.window_s = 30; }).find("estimation"), std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.estimation.tension.cylinders[0].effective_area_m2 = 0.02; }).find("estimation"),
            std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.buffers.horizon_s = 30; }).find("buffers"), std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.topics.catenary_transverse = false; }).find("topics"), std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.health.kinds[0].min_stale_s = 2; }).find("health"), std::string::npos);
  EXPECT_NE(changed([](auto& c) { c.event_clock = true; }).find("clock"), std::string::npos);
}

// A reload with another imbalance limit in the middle of a trip: from then on the reloaded
// pipeline publishes exactly the estimates of one that never reloaded. Equal bytes, not a
// tolerance: both run the same arithmetic on the same samples, so any difference is a window
// that was not carried over (and one restarted 50 s in has 0 samples in its 20 s window).
TEST(MonitorReload, AnUnchangedHoistKeepsEveryWindowThroughAnAlarmLimitChange) {
  const config::MonitorConfig base = paper_config();
  InlinePredictor p1, p2;
  Monitor steady(base, p1);
  auto before = std::make_unique<Monitor>(base, p2);
  std::vector<wire::OutMessage> out_steady, out_before;
  feed(steady, 0, kReloadS, out_steady);
  feed(*before, 0, kReloadS, out_before);
  ASSERT_EQ(estimates(out_steady), estimates(out_before));

  auto changed = std::make_unique<config::MonitorConfig>(base);
  for (auto& r : changed->rules)
    if (r.id.type == alarm::AlarmType::kImbalance) r.warning = *r.warning + 1;
  Monitor after(*changed, p2);
  after.restore_alarms(before->alarm_snapshot());
  EXPECT_EQ(after.take_windows(*before), "");
  before.reset();  // the reloaded monitor must not need the old one (nor its configuration)

  std::vector<wire::OutMessage> out_steady2, out_after;
  feed(steady, kReloadS, kEndS, out_steady2);
  feed(after, kReloadS, kEndS, out_after);
  const auto want = estimates(out_steady2), got = estimates(out_after);
  ASSERT_FALSE(want.empty());
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << "estimate " << i;
  // And they are estimates of a full window, not of an empty one.
  int valid_grooves = 0;
  for (const auto& m : out_after)
    if (m.path == "estimate/groove/sheave-1") {
      const auto j = nlohmann::json::parse(m.payload);
      EXPECT_GE(j["samples"].get<double>(), 500.0 * 19) << m.payload;  // 500 Hz over the 20 s window
      valid_grooves += j["valid"].get<bool>();
    }
  EXPECT_GT(valid_grooves, 0);
}

// With another hoist (its standard trip 0.5 m/s faster) the windows start empty: the first
// groove estimate after the reload holds only the samples received since.
TEST(MonitorReload, AnotherHoistStartsTheWindowsEmpty) {
  const config::MonitorConfig base = paper_config();
  InlinePredictor p;
  auto before = std::make_unique<Monitor>(base, p);
  std::vector<wire::OutMessage> out;
  feed(*before, 0, kReloadS, out);

  config::MonitorConfig other = base;
  other.hoist.standard_trip.cruise_speed_m_per_s += 0.5;
  Monitor after(other, p);
  EXPECT_NE(after.take_windows(*before).find("hoist"), std::string::npos);
  before.reset();
  std::vector<wire::OutMessage> out_after;
  const double window_s = 5;
  feed(after, kReloadS, kReloadS + window_s, out_after);
  bool seen = false;
  for (const auto& m : out_after)
    if (m.path == "estimate/groove/sheave-1") {
      const auto j = nlohmann::json::parse(m.payload);
      // 500 Hz since the reload, plus one 0.1 s block received late.
      EXPECT_LE(j["samples"].get<double>(), 500.0 * (window_s + 0.1)) << m.payload;
      seen = true;
    }
  EXPECT_TRUE(seen);
}

}  // namespace
}  // namespace catenary::service
