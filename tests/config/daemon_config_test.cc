#include "catenary/config/daemon_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace catenary::config {
namespace {

const std::string kSource = CATENARY_SOURCE_DIR;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(CATENARY_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(DaemonConfig, BundledConfigurationDescribesThePapersHoist) {
  std::string error;
  const auto c = load_daemon_config(kSource + "/config/catenaryd.json", &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->monitor.topic_prefix, "catenary/yaoqiao/main");
  EXPECT_EQ(c->monitor.hoist.rope_count(), 4);
  ASSERT_EQ(c->monitor.estimation.tension.cylinders.size(), 4u);
  for (const auto& cyl : c->monitor.estimation.tension.cylinders) EXPECT_DOUBLE_EQ(cyl.effective_area_m2, 0.0201);
  EXPECT_EQ(c->broker.client_id, "catenaryd-yaoqiao-main");
  // Alarms of a 4-rope hoist: 3 collision pairs; amplitude, resonance, deflection,
  // imbalance, equalizer per rope; the drum; the model; daemon/commands, daemon/storage and
  // daemon/predictor; 16 sensor channels.
  EXPECT_EQ(c->monitor.rules.size(), 3u + 4u * 5u + 1u + 1u + 3u + 16u);
  // The deflection limit comes from the hoist file (2 mm).
  for (const auto& r : c->monitor.rules) {
    if (r.id.text() == "deflection/sheave-4") {
      ASSERT_TRUE(r.alarm);
      EXPECT_DOUBLE_EQ(*r.alarm, 2.0);
    }
  }
  EXPECT_TRUE(std::filesystem::path(c->hoist_file).is_absolute() || c->hoist_file.find("hoists/yaoqiao.json") != std::string::npos);
}

TEST(DaemonConfig, EveryProblemIsNamedByItsKeyPath) {
  const std::string file = write_temp("bad_catenaryd.json", R"({
    "hoist_file": ")" + kSource + R"(/config/hoists/yaoqiao.json",
    "broker": {"host": "127.0.0.1", "port": 0, "tls": {"cert_file": "c.pem"}},
    "cylinders": {"effective_area_m2": -1},
    "alarms": {"collision": {"warnin": 60}, "resonance": {"meaningful_in": ["cruising"]}},
    "channels": [{"channel": "sheave-9-deflection"}],
    "bogus": 1
  })");
  std::string error;
  EXPECT_FALSE(load_daemon_config(file, &error));
  // The TLS section's rules are the MQTT adapter's, checked with the client's options
  // (tests/daemon: CheckConfigNamesTheBrokersProblems).
  for (const char* expected :
       {"/broker/port: expected an integer in [1, 65535], found 0",
        "/cylinders/effective_area_m2: expected a number > 0, found -1",
        "/alarms/collision/warnin: unknown key", "/alarms/resonance/meaningful_in/0: expected one of",
        "/channels/0/channel: no such channel on this hoist", "/bogus: unknown key"}) {
    EXPECT_NE(error.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << error;
  }
  EXPECT_NE(error.find(file), std::string::npos);
}

// The sparkplug section: defaults from the hoist file (site "yaoqiao", hoist "main"), the
// native output by default, every problem by key path (channel sources included).
TEST(DaemonConfig, TheSparkplugSectionDefaultsToTheHoistAndNamesItsProblems) {
  std::string error;
  const auto c = load_daemon_config(kSource + "/config/catenaryd.json", &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->sparkplug.output, sparkplug::OutputMode::kNative);
  EXPECT_TRUE(c->sparkplug.publishes_native());
  EXPECT_FALSE(c->sparkplug.publishes_sparkplug());
  EXPECT_EQ(c->sparkplug.group_id, "yaoqiao");
  EXPECT_EQ(c->sparkplug.edge_node_id, "catenaryd-main");
  EXPECT_EQ(c->sparkplug.device_id, "main");
  EXPECT_TRUE(c->sparkplug.primary_host_id.empty());

  const std::string good = write_temp("sparkplug_good.json", R"({
    "hoist_file": ")" + kSource + R"(/config/hoists/yaoqiao.json",
    "broker": {"host": "127.0.0.1"}, "cylinders": {"effective_area_m2": 0.0201},
    "sparkplug": {"output": "sparkplug", "group_id": "mine", "primary_host_id": "scada"},
    "channels": [{"channel": "sheave-2-deflection", "scale": 0.01,
                  "sparkplug": {"group_id": "mine", "edge_node_id": "gw", "metric": "S2/Deflection"}}]
  })");
  const auto g = load_daemon_config(good, &error);
  ASSERT_TRUE(g) << error;
  EXPECT_FALSE(g->sparkplug.publishes_native());
  EXPECT_EQ(g->sparkplug.group_id, "mine");
  EXPECT_EQ(g->sparkplug.primary_host_id, "scada");
  ASSERT_EQ(g->sparkplug.channels.size(), 1u);
  EXPECT_EQ(g->sparkplug.channels[0].source.metric, "S2/Deflection");
  EXPECT_DOUBLE_EQ(g->sparkplug.channels[0].scale, 0.01);

  const std::string bad = write_temp("sparkplug_bad.json", R"({
    "hoist_file": ")" + kSource + R"(/config/hoists/yaoqiao.json",
    "broker": {"host": "127.0.0.1"}, "cylinders": {"effective_area_m2": 0.0201},
    "sparkplug": {"output": "mqtt", "group_id": "a/b", "edge_node": "x"},
    "channels": [{"channel": "sheave-2-deflection", "sparkplug": {"group_id": "g", "edge_node_id": "gw"}}]
  })");
  EXPECT_FALSE(load_daemon_config(bad, &error));
  for (const char* expected : {"/sparkplug/output: expected one of", "/sparkplug/group_id: the group id \"a/b\"",
                               "/sparkplug/edge_node: unknown key", "/channels/0/sparkplug/metric: missing"}) {
    EXPECT_NE(error.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << error;
  }
}

TEST(DaemonConfig, ABadHoistFileIsReportedWithItsOwnKeyPath) {
  const std::string hoist = write_temp("bad_hoist_for_daemon.json", R"({"site": "x"})");
  const std::string file = write_temp("daemon_bad_hoist.json", R"({"hoist_file": ")" + hoist + R"(", "broker": {"host": "h"}})");
  std::string error;
  EXPECT_FALSE(load_daemon_config(file, &error));
  EXPECT_NE(error.find("/hoist_file: the hoist file is not valid"), std::string::npos) << error;
  EXPECT_NE(error.find("/geometry: missing (required)"), std::string::npos) << error;
}

TEST(DaemonConfig, SectionsCheckThemselvesAndTheReaderNamesTheKey) {
  const std::string file = write_temp("bad_sections.json", R"({
    "hoist_file": ")" + kSource + R"(/config/hoists/yaoqiao.json",
    "broker": {"host": "127.0.0.1"},
    "cylinders": {"effective_area_m2": 0.0201, "per_cylinder": [{}, {"offset_n": 1}, {"effective_area_m2": 0}, {}]},
    "estimation": {"harmonic_window_s": 1, "end_stop_window_s": 4000, "startup_grace_s": -5},
    "prediction": {"time_step_s": 1, "damping_ratio": 1}
  })");
  std::string error;
  EXPECT_FALSE(load_daemon_config(file, &error));
  for (const char* expected :
       {"/estimation/harmonic_window_s: expected a number in [2, 600], found 1",
        "/estimation/end_stop_window_s: expected a number in [5, 3600], found 4000",
        "/estimation/startup_grace_s: expected a number in [0, 3600], found -5",
        "/cylinders/per_cylinder/2/effective_area_m2: expected a number > 0, found 0",
        "/prediction/time_step_s: expected a number in [0.0001, 0.01], found 1",
        "/prediction/damping_ratio: expected a number >= 0 and < 1"}) {
    EXPECT_NE(error.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << error;
  }
  // Each problem once.
  EXPECT_EQ(error.find("harmonic_window_s"), error.rfind("harmonic_window_s")) << error;
}

TEST(DaemonConfig, ABadHoistFileIsTheOnlyProblemReported) {
  const std::string file = write_temp("daemon_bad_hoist_only.json", R"({"hoist_file": "nosuch.json",
    "broker": {"host": "h"}, "alarms": {}, "cylinders": {"effective_area_m2": 0.0201}})");
  std::string error;
  EXPECT_FALSE(load_daemon_config(file, &error));
  EXPECT_NE(error.find("/hoist_file"), std::string::npos) << error;
  // The keys after it are fine: they are not called unknown.
  EXPECT_EQ(error.find("unknown key"), std::string::npos) << error;
  // A missing file is named with where it was looked for: the configuration file's directory.
  const std::string dir = std::filesystem::absolute(std::filesystem::path(file).parent_path()).lexically_normal().string();
  EXPECT_NE(error.find("no hoist file \"nosuch.json\""), std::string::npos) << error;
  EXPECT_NE(error.find("looked for " + (std::filesystem::path(dir) / "nosuch.json").string()), std::string::npos) << error;
  EXPECT_NE(error.find("directory of the configuration file, " + dir), std::string::npos) << error;
}

TEST(DaemonConfig, MissingOrBrokenFilesAreNamed) {
  std::string error;
  EXPECT_FALSE(load_daemon_config("/nonexistent/catenaryd.json", &error));
  EXPECT_NE(error.find("cannot open /nonexistent/catenaryd.json"), std::string::npos) << error;
  EXPECT_FALSE(load_daemon_config(write_temp("broken.json", "{\"hoist_file\": "), &error));
  EXPECT_NE(error.find("not valid JSON"), std::string::npos) << error;
}

TEST(DaemonConfig, TheHistorySectionGivesItsFileAndOneForecastWarningPerRope) {
  // The six-rope hoist: a rule per rope whatever the rope count.
  const std::string file = write_temp("history_six.json", R"({
    "hoist_file": ")" + kSource + R"(/config/hoists/six-rope.json",
    "broker": {"host": "127.0.0.1"},
    "cylinders": {"effective_area_m2": 0.0201},
    "state_dir": "state-six",
    "history": {"enabled": true, "retention_days": 90, "forecast_warn_trips": 7}
  })");
  std::string error;
  const auto c = load_daemon_config(file, &error);
  ASSERT_TRUE(c) << error;
  EXPECT_TRUE(c->history.enabled);
  EXPECT_EQ(c->history.path, (std::filesystem::path(c->state_dir) / "history.sqlite").string());
  ASSERT_TRUE(c->history.retention_days);
  EXPECT_DOUBLE_EQ(*c->history.retention_days, 90);
  EXPECT_FALSE(c->history.retention_mib);
  int forecast = 0;
  for (const auto& r : c->monitor.rules) {
    if (r.id.type != alarm::AlarmType::kForecast) continue;
    ++forecast;
    EXPECT_EQ(r.direction, alarm::LimitDirection::kLow) << r.id.text();
    ASSERT_TRUE(r.warning);
    EXPECT_DOUBLE_EQ(*r.warning, 7);
    EXPECT_FALSE(r.alarm || r.critical) << "a warning only";
    EXPECT_EQ(r.unit, "trips");
  }
  EXPECT_EQ(forecast, 6);
  // Off (the default): no forecast rules; add_forecast_rules turns it on once.
  auto off = load_daemon_config(kSource + "/config/catenaryd.json", &error);
  ASSERT_TRUE(off) << error;
  EXPECT_FALSE(off->history.enabled);
  const size_t before = off->monitor.rules.size();
  add_forecast_rules(*off);
  add_forecast_rules(*off);
  EXPECT_TRUE(off->history.enabled);
  EXPECT_EQ(off->monitor.rules.size(), before + 4);
}

TEST(DaemonConfig, BadHistoryKeysAreNamedByTheirPath) {
  const std::string file = write_temp("history_bad.json", R"({
    "hoist_file": ")" + kSource + R"(/config/hoists/yaoqiao.json",
    "broker": {"host": "127.0.0.1"},
    "cylinders": {"effective_area_m2": 0.0201},
    "history": {"enabled": "yes", "retention_mib": 0, "forecast_warn_trips": -1, "forecast_min_trips": 20,
                "baseline_trips": 5000, "keep": 1}
  })");
  std::string error;
  EXPECT_FALSE(load_daemon_config(file, &error));
  for (const char* expected : {"/history/enabled: expected", "/history/retention_mib: expected a number > 0",
                               "/history/forecast_warn_trips: expected a number > 0",
                               "/history/forecast_min_trips: expected an integer in [3, forecast_window_trips]",
                               "/history/baseline_trips: expected an integer in [0, 1000]", "/history/keep: unknown key"})
    EXPECT_NE(error.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << error;
}

}  // namespace
}  // namespace catenary::config
