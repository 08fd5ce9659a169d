// The bundled scenarios end to end without a broker: catenary-synth's generator makes the
// log, replay_log runs it through the whole pipeline, and the alarms raised must be exactly
// those each scenario's `expect` states.
#include <gtest/gtest.h>

#include "catenary/config/daemon_config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "catenary/model/simulation.h"
#include "catenary/model/speed_profile.h"
#include "catenary/wire/recorded_log.h"
#include "catenary/service/replay.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"

namespace catenary::service {
namespace {

const std::string kSource = CATENARY_SOURCE_DIR;

// config/catenaryd.json (the paper's hoist) unless another bundled configuration is named.
config::MonitorConfig bundled_config(const std::string& file = "catenaryd.json") {
  std::string error;
  auto c = config::load_daemon_config(kSource + "/config/" + file, &error);
  EXPECT_TRUE(c) << error;
  return c->monitor;
}

struct ScenarioRun {
  std::string output;            // what the service would publish, one JSON line each
  std::set<std::string> raised;  // type/subject of every alarm that became active
  nlohmann::json expect;
};

std::string read_scenario_text(const std::string& name) {
  std::ifstream in(kSource + "/config/scenarios/" + name + ".json");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string synthesize(const std::string& name, nlohmann::json* expect) {
  std::string error;
  const auto scenario = synth::load_scenario_file(kSource + "/config/scenarios/" + name + ".json", &error);
  EXPECT_TRUE(scenario) << error;
  const synth::GenerateResult g = synth::generate(*scenario);
  EXPECT_TRUE(g.ok) << g.message;
  std::ostringstream log;
  for (const auto& r : g.records) wire::write_log_record(log, {r.receive_time_s, r.topic, r.payload, std::nullopt});
  *expect = nlohmann::json::parse(scenario->expect_json);
  return log.str();
}

ScenarioRun replay(const std::string& log_text, const config::MonitorConfig& config) {
  ScenarioRun run;
  std::istringstream log(log_text);
  std::ostringstream out;
  replay_log(config, log, out);
  run.output = out.str();
  std::istringstream lines(run.output);
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["topic"].get<std::string>() != config.topic_prefix + "/event/alarm") continue;
    const auto t = nlohmann::json::parse(j["payload"].get<std::string>());
    if (t["active"].get<bool>()) run.raised.insert(t["type"].get<std::string>() + "/" + t["subject"].get<std::string>());
  }
  return run;
}

void expect_exactly(const std::string& name, const ScenarioRun& run, const nlohmann::json& e) {
  auto list = [&](const char* key) {
    std::vector<std::string> v;
    if (e.contains(key)) {
      for (const auto& a : e[key]) v.push_back(a.get<std::string>());
    }
    return v;
  };
  std::set<std::string> allowed;
  for (const char* key : {"raise", "may_raise"}) {
    for (const std::string& a : list(key)) allowed.insert(a);
  }
  for (const std::string& a : list("raise")) EXPECT_TRUE(run.raised.count(a)) << name << ": not raised: " << a;
  for (const std::string& a : run.raised) {
    EXPECT_TRUE(allowed.count(a)) << name << ": raised but not expected: " << a;
    for (const std::string& n : list("not_raise")) EXPECT_NE(a, n) << name;
    for (const std::string& t : list("not_raise_types")) EXPECT_NE(a.substr(0, a.find('/')), t) << name << ": " << a;
  }
  // Every prediction the log produced under the scenario's bound, when it states one.
  if (e.contains("max_predicted_amplitude_mm")) {
    const double bound_mm = e["max_predicted_amplitude_mm"].get<double>();
    int predictions = 0;
    std::istringstream lines(run.output);
    for (std::string line; std::getline(lines, line);) {
      const auto j = nlohmann::json::parse(line);
      const std::string topic = j["topic"].get<std::string>();
      if (topic.find("/prediction/catenary-") == std::string::npos) continue;
      const auto p = nlohmann::json::parse(j["payload"].get<std::string>());
      ++predictions;
      EXPECT_TRUE(p["ok"].get<bool>()) << name << ": " << p.dump();
      EXPECT_LE(p["max_amplitude_mm"].get<double>(), bound_mm) << name << ": " << topic << " " << p.dump();
    }
    EXPECT_GT(predictions, 0) << name << ": no prediction to check";
  }
}

// A bundled scenario and the bundled configuration of its hoist.
struct ScenarioCase {
  std::string scenario;
  std::string config;
};

class BundledScenario : public ::testing::TestWithParam<ScenarioCase> {};

TEST_P(BundledScenario, RaisesExactlyTheAlarmsItStates) {
  nlohmann::json expect;
  const std::string log = synthesize(GetParam().scenario, &expect);
  const ScenarioRun run = replay(log, bundled_config(GetParam().config));
  expect_exactly(GetParam().scenario, run, expect);
}

// The paper's four-rope hoist (catenaryd.json) and the six-rope example hoist (north.json:
// another rope count, span, sheave radius and speed).
INSTANTIATE_TEST_SUITE_P(Scenarios, BundledScenario,
                         ::testing::Values(ScenarioCase{"paper-fault", "catenaryd.json"},
                                           ScenarioCase{"paper-fault-slow", "catenaryd.json"},
                                           ScenarioCase{"equalizer-replaced", "catenaryd.json"},
                                           ScenarioCase{"repaired", "catenaryd.json"},
                                           ScenarioCase{"repaired-loaded", "catenaryd.json"},
                                           ScenarioCase{"sensor-faults", "catenaryd.json"},
                                           ScenarioCase{"six-rope-fault", "north.json"}),
                         [](const ::testing::TestParamInfo<ScenarioCase>& i) {
                           std::string n = i.param.scenario;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// The paper's fault case at 6 m/s: each catenary's last prediction states the profile it
// used, a 6 m/s trip seen on the speed stream, and its maximum is what the Newmark
// trip run here directly gives for that profile and band.
TEST(SlowScenario, PredictsTheTripsRunAsNewmarkDoes) {
  nlohmann::json expect;
  const std::string log = synthesize("paper-fault-slow", &expect);
  const config::MonitorConfig config = bundled_config();
  const ScenarioRun run = replay(log, config);
  std::map<int, nlohmann::json> last;
  std::istringstream lines(run.output);
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    const std::string topic = j["topic"].get<std::string>();
    const std::string prefix = config.topic_prefix + "/prediction/catenary-";
    if (topic.rfind(prefix, 0) != 0) continue;
    last[std::stoi(topic.substr(prefix.size()))] = nlohmann::json::parse(j["payload"].get<std::string>());
  }
  ASSERT_EQ(last.size(), 4u);
  for (const auto& [k, p] : last) {
    ASSERT_TRUE(p["ok"].get<bool>()) << p.dump();
    const auto& t = p["trip"];
    // The last prediction ran during the second trip: that trip in progress or the first one.
    EXPECT_TRUE(t["source"] == "observed" || t["source"] == "current") << p.dump();
    EXPECT_NEAR(t["cruise_speed_m_per_s"].get<double>(), 6.0, 0.05) << p.dump();  // the detector's median |c|
    model::CatenaryCase cc;
    cc.hoist = config.hoist.parameters;
    cc.trip = {t["distance_m"].get<double>(), t["cruise_speed_m_per_s"].get<double>(),
               t["acceleration_m_per_s2"].get<double>(), t["deceleration_m_per_s2"].get<double>(),
               t["direction"] == "down" ? model::TripDirection::kDescending : model::TripDirection::kAscending};
    cc.speed = model::SpeedProfile::trapezoidal(cc.trip);
    cc.payload_kg = t["payload_kg"].get<double>();
    // The grooves as the scenario states them (Table 2), not as estimated: an independent run.
    const nlohmann::json scenario = nlohmann::json::parse(read_scenario_text("paper-fault-slow"));
    const nlohmann::json& d = scenario["deflection"];
    auto harmonics = [](const nlohmann::json& list) {
      std::vector<model::Harmonic> out;
      for (const auto& h : list)
        out.push_back({h["order"].get<int>(), h["amp_mm"].get<double>() * 1e-3, h["phase_deg"].get<double>() * M_PI / 180});
      return model::GrooveExcitation(out);
    };
    cc.drum = harmonics(d["drum"]["harmonics"]);
    cc.sheave = harmonics(d["sheaves"][size_t(k - 1)]["harmonics"]);
    model::SimulationSettings st;
    st.mode_count = config.prediction.mode_count;
    st.time_step_s = config.prediction.time_step_s;
    st.record_series = false;
    const double lo = p["imbalance_band"][0].get<double>(), hi = p["imbalance_band"][1].get<double>();
    double newmark_max_mm = 0;
    for (int i = 0; i <= 8; ++i) {
      cc.imbalance = lo + (hi - lo) * i / 8;
      const model::SimulationResult s = model::simulate_trip(cc, st);
      ASSERT_TRUE(s.ok) << s.message;
      newmark_max_mm = std::max(newmark_max_mm, s.max_abs_displacement_m * 1e3);
    }
    // The independent figure: at most about 7 mm at 6 m/s.
    EXPECT_LE(newmark_max_mm, 7.5) << "catenary " << k;
    // Far from resonance the curve over the band is smooth and the estimated harmonics are
    // within a few per cent of the stated ones: the prediction within 15 % of Newmark's (the
    // fast trip alone is within 2 %, tests/model/fast_trip_test.cc).
    EXPECT_NEAR(p["max_amplitude_mm"].get<double>(), newmark_max_mm, 0.15 * newmark_max_mm + 0.05)
        << "catenary " << k << ": " << p.dump();
  }
}

TEST(Replay, SameLogGivesByteIdenticalOutput) {
  nlohmann::json expect;
  const std::string log = synthesize("sensor-faults", &expect);
  const config::MonitorConfig config = bundled_config();
  const ScenarioRun a = replay(log, config), b = replay(log, config);
  EXPECT_FALSE(a.output.empty());
  EXPECT_EQ(a.output, b.output);
}

TEST(Replay, BadLinesAreReportedWithTheirNumbersAndSkipped) {
  const config::MonitorConfig config = bundled_config();
  std::istringstream log(
      "{\"t\": 1765650000.1, \"topic\": \"catenary/yaoqiao/main/in/winder/speed\", \"payload\": \"{\\\"t\\\": 1765650000.0, \\\"v\\\": 0}\"}\n"
      "not json at all\n"
      "{\"t\": 1765650000.2, \"topic\": \"catenary/yaoqiao/main/in/winder/speed\", \"payload\": \"{\\\"t\\\": NaN}\"}\n");
  std::ostringstream out;
  const ReplaySummary s = replay_log(config, log, out);
  EXPECT_EQ(s.records, 2u);
  EXPECT_EQ(s.bad_lines, 1u);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NE(s.notes[0].find("line 2"), std::string::npos) << s.notes[0];
}

}  // namespace
}  // namespace catenary::service
