// Primary alarms that keep working (issue "Safety alarms that keep working"): a lost speed
// stream must not hide a hazard (the state comes from the fallback and the alarms say they are
// degraded), and a condition that persists while it cannot be observed is one standing alarm,
// not one per trip. Logs come from catenary-synth's generator, replayed by replay_log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "catenary/config/daemon_config.h"
#include "catenary/service/replay.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"
#include "catenary/wire/recorded_log.h"

namespace catenary::service {
namespace {

const std::string kSource = CATENARY_SOURCE_DIR;

config::MonitorConfig bundled_config(const std::string& file) {
  std::string error;
  auto c = config::load_daemon_config(kSource + "/config/" + file, &error);
  EXPECT_TRUE(c) << error;
  return c->monitor;
}

synth::Scenario load(const std::string& name) {
  std::string error;
  auto s = synth::load_scenario_file(kSource + "/config/scenarios/" + name + ".json", &error);
  EXPECT_TRUE(s) << error;
  return *s;
}

// The scenario's log; `drop` removes every record whose topic ends with one of its suffixes
// (a failed gateway: those streams never arrive).
std::string synthesize(const synth::Scenario& scenario, const std::vector<std::string>& drop = {}) {
  const synth::GenerateResult g = synth::generate(scenario);
  EXPECT_TRUE(g.ok) << g.message;
  std::ostringstream log;
  for (const auto& r : g.records) {
    const bool dropped = std::any_of(drop.begin(), drop.end(), [&](const std::string& suffix) {
      return r.topic.size() >= suffix.size() && r.topic.compare(r.topic.size() - suffix.size(), suffix.size(), suffix) == 0;
    });
    if (!dropped) wire::write_log_record(log, {r.receive_time_s, r.topic, r.payload, std::nullopt});
  }
  return log.str();
}

const std::vector<std::string> kSpeedStreams = {"/in/winder/speed", "/in/winder/position"};

int severity_rank(const std::string& s) { return s == "warning" ? 1 : s == "alarm" ? 2 : s == "critical" ? 3 : 0; }

struct ReplayRun {
  std::vector<nlohmann::json> transitions;                 // event/alarm payloads, in order
  std::map<std::string, std::vector<nlohmann::json>> states;  // alarm/<type>/<subject> payloads
  std::map<std::string, int> raised;                       // type/subject -> highest severity rank
  double first_t_s = 0, last_t_s = 0;
};

ReplayRun replay(const std::string& log_text, const config::MonitorConfig& config) {
  ReplayRun run;
  std::istringstream log(log_text);
  std::ostringstream out;
  replay_log(config, log, out);
  std::istringstream lines(out.str());
  bool first = true;
  const std::string alarm_prefix = config.topic_prefix + "/alarm/";
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    const double t = j["t"].get<double>();
    if (first) run.first_t_s = t;
    first = false;
    run.last_t_s = t;
    const std::string topic = j["topic"].get<std::string>();
    if (topic == config.topic_prefix + "/event/alarm") {
      auto p = nlohmann::json::parse(j["payload"].get<std::string>());
      const std::string key = p["type"].get<std::string>() + "/" + p["subject"].get<std::string>();
      if (p["active"].get<bool>()) run.raised[key] = std::max(run.raised[key], severity_rank(p["severity"]));
      run.transitions.push_back(std::move(p));
    } else if (topic.rfind(alarm_prefix, 0) == 0) {
      run.states[topic.substr(alarm_prefix.size())].push_back(nlohmann::json::parse(j["payload"].get<std::string>()));
    }
  }
  return run;
}

bool primary(const std::string& type) {
  return type == "collision" || type == "amplitude" || type == "resonance" || type == "deflection" ||
         type == "imbalance" || type == "equalizer";
}

struct HoistCase {
  std::string scenario, config;
};

class LostSpeedStream : public ::testing::TestWithParam<HoistCase> {};

// With the winder's speed and position streams removed, every groove stream is still there:
// the rotation comes from their spectrum and the acceleration phases from the cylinder
// pressures. The deflection, resonance and collision alarms raised with the speed stream must
// all be raised without it, and every primary alarm says it is degraded. A deflection is
// measured the same way with or without the speed: at least as severe. A resonance margin
// and a predicted collision depend on the rotation frequency, which without the speed comes
// from the groove spectrum: on the paper's case its estimate is about 2 % off (the margins
// come out 2.1 / 2.8 / 3.7 % instead of 0.1 / 1.5 / 1.3 % on catenaries 2-4), which can cost
// one severity level of a 5 / 3 / 1 % rule, never the alarm itself.
TEST_P(LostSpeedStream, RaisesTheSamePrimaryAlarmsMarkedDegraded) {
  const synth::Scenario scenario = load(GetParam().scenario);
  const config::MonitorConfig config = bundled_config(GetParam().config);
  const ReplayRun with = replay(synthesize(scenario), config);
  const ReplayRun without = replay(synthesize(scenario, kSpeedStreams), config);

  size_t compared = 0;
  for (const auto& [alarm, rank] : with.raised) {
    const std::string type = alarm.substr(0, alarm.find('/'));
    if (type != "deflection" && type != "resonance" && type != "collision") continue;
    ++compared;
    ASSERT_TRUE(without.raised.count(alarm)) << alarm << " is raised only with the speed stream";
    const int allowed_shortfall = type == "deflection" ? 0 : 1;
    EXPECT_GE(without.raised.at(alarm), rank - allowed_shortfall) << alarm << " is less severe without the speed stream";
  }
  // The scenario raises deflection on the worn sheaves and a collision at least.
  EXPECT_GE(compared, 3u);

  size_t marked = 0;
  for (const auto& t : without.transitions) {
    if (!primary(t["type"].get<std::string>())) continue;
    // Never a speed stream: no primary alarm is evaluated from a current one.
    ASSERT_TRUE(t["degraded"].is_string()) << t.dump();
    EXPECT_FALSE(t["degraded"].get<std::string>().empty());
    ++marked;
  }
  EXPECT_GT(marked, 0u);
  // Its retained state says so too.
  for (const auto& [alarm, payloads] : without.states) {
    if (!primary(alarm.substr(0, alarm.find('/')))) continue;
    ASSERT_FALSE(payloads.empty());
    EXPECT_TRUE(payloads.back()["degraded"].is_string()) << alarm << ": " << payloads.back().dump();
  }
}

// The paper's four-rope hoist and the six-rope example hoist (another rope count, span,
// sheave radius and speed).
INSTANTIATE_TEST_SUITE_P(Hoists, LostSpeedStream,
                         ::testing::Values(HoistCase{"paper-fault", "catenaryd.json"},
                                           HoistCase{"six-rope-fault", "north.json"}),
                         [](const ::testing::TestParamInfo<HoistCase>& i) {
                           std::string n = i.param.scenario;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

bool is_active(const std::string& state) { return state == "unack_active" || state == "ack_active"; }

// The paper's fault case over three trips: a worn groove stays worn while the wheels stand.
// Each worn sheave's deflection alarm is raised once and stays active (held through every
// stop, never suppressed); it is not raised again at each trip.
TEST(HeldAlarms, WornSheaveIsOneStandingAlarmOverThreeTrips) {
  synth::Scenario scenario = load("paper-fault");
  ASSERT_FALSE(scenario.trips.empty());
  while (scenario.trips.size() < 3) scenario.trips.push_back(scenario.trips.back());
  const ReplayRun run = replay(synthesize(scenario), bundled_config("catenaryd.json"));

  for (int k : {2, 3, 4}) {
    const std::string subject = "sheave-" + std::to_string(k);
    int raised = 0, suppressed = 0, cleared = 0;
    for (const auto& t : run.transitions) {
      if (t["type"] != "deflection" || t["subject"] != subject) continue;
      if (is_active(t["to"]) && !is_active(t["from"])) ++raised;
      if (t["to"] == "suppressed") ++suppressed;
      if (!is_active(t["to"]) && is_active(t["from"])) ++cleared;
    }
    EXPECT_EQ(raised, 1) << subject;
    EXPECT_EQ(suppressed, 0) << subject;
    EXPECT_EQ(cleared, 0) << subject;
    // Held while the wheels stood between trips, with when the hold began; active at the end.
    const auto& states = run.states.at("deflection/" + subject);
    const bool held_while_active = std::any_of(states.begin(), states.end(), [](const nlohmann::json& s) {
      return s["held"] == true && s["active"] == true && s["held_since"].is_number() && s["held_reason"].is_string();
    });
    EXPECT_TRUE(held_while_active) << subject;
    EXPECT_TRUE(states.back()["active"].get<bool>()) << subject;
  }
  // The sound sheave is never raised, held or not.
  for (const auto& t : run.transitions) {
    if (t["type"] == "deflection" && t["subject"] == "sheave-1") {
      EXPECT_FALSE(t["active"].get<bool>()) << t.dump();
    }
  }
}

// The alarm rate on each bundled scenario, in transitions per hour of event time (EEMUA 191's
// measure; the figures are in docs/alarms.md). Whatever the rate, a held type never changes
// state for the operating state alone: no suppress or unsuppress transition of a deflection
// or resonance alarm.
TEST(HeldAlarms, NoHeldTypeIsSuppressedOnAnyBundledScenario) {
  for (const auto& [name, file] : std::vector<std::pair<std::string, std::string>>{
           {"paper-fault", "catenaryd.json"}, {"equalizer-replaced", "catenaryd.json"}, {"repaired", "catenaryd.json"},
           {"repaired-loaded", "catenaryd.json"}, {"sensor-faults", "catenaryd.json"},
           {"six-rope-fault", "north.json"}, {"slow-drift", "catenaryd.json"}}) {
    const config::MonitorConfig config = bundled_config(file);
    std::istringstream log(synthesize(load(name)));
    std::ostringstream out;
    const ReplaySummary summary = replay_log(config, log, out);
    std::printf("%s: %zu alarm transitions over %.1f min of event time: %.0f per hour\n", name.c_str(),
                summary.alarm_transitions, (summary.last_t_s - summary.first_t_s) / 60, summary.transitions_per_hour());
    RecordProperty(name + "_transitions_per_hour", std::to_string(summary.transitions_per_hour()));
    std::istringstream lines(out.str());
    for (std::string line; std::getline(lines, line);) {
      const auto j = nlohmann::json::parse(line);
      if (j["topic"] != config.topic_prefix + "/event/alarm") continue;
      const auto t = nlohmann::json::parse(j["payload"].get<std::string>());
      if (t["type"] != "deflection" && t["type"] != "resonance") continue;
      EXPECT_NE(t["cause"], "suppress") << name << ": " << t.dump();
      EXPECT_NE(t["cause"], "unsuppress") << name << ": " << t.dump();
    }
  }
}

}  // namespace
}  // namespace catenary::service
