// The bundled scenarios end to end without a broker: catenary-synth's generator makes the
// log, replay_log runs it through the whole pipeline, and the alarms raised must be exactly
// those each scenario's `expect` states.
#include <gtest/gtest.h>

#include "catenary/config/daemon_config.h"

#include <algorithm>
#include <set>
#include <sstream>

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
