#include "catenary/service/daemon_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace catenary::service {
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
  EXPECT_EQ(c->topic_prefix, "catenary/yaoqiao/main");
  EXPECT_EQ(c->hoist.rope_count(), 4);
  ASSERT_EQ(c->estimation.tension.cylinders.size(), 4u);
  for (const auto& cyl : c->estimation.tension.cylinders) EXPECT_DOUBLE_EQ(cyl.effective_area_m2, 0.0201);
  EXPECT_EQ(c->broker.client_id, "catenaryd-yaoqiao-main");
  // Alarms of a 4-rope hoist: 3 collision pairs; amplitude, resonance, deflection,
  // imbalance, equalizer per rope; the drum; the model; 16 sensor channels.
  EXPECT_EQ(c->rules.size(), 3u + 4u * 5u + 1u + 1u + 16u);
  // The deflection limit comes from the hoist file (2 mm).
  for (const auto& r : c->rules) {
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
  for (const char* expected :
       {"/broker/port: expected an integer in [1, 65535], found 0",
        "/broker/tls: needs \"ca_file\" or \"ca_dir\"", "/broker/tls: \"cert_file\" and \"key_file\" go together",
        "/cylinders/effective_area_m2: expected a number > 0, found -1",
        "/alarms/collision/warnin: unknown key", "/alarms/resonance/meaningful_in/0: expected one of",
        "/channels/0/channel: no such channel on this hoist", "/bogus: unknown key"}) {
    EXPECT_NE(error.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << error;
  }
  EXPECT_NE(error.find(file), std::string::npos);
}

TEST(DaemonConfig, ABadHoistFileIsReportedWithItsOwnKeyPath) {
  const std::string hoist = write_temp("bad_hoist_for_daemon.json", R"({"site": "x"})");
  const std::string file = write_temp("daemon_bad_hoist.json", R"({"hoist_file": ")" + hoist + R"(", "broker": {"host": "h"}})");
  std::string error;
  EXPECT_FALSE(load_daemon_config(file, &error));
  EXPECT_NE(error.find("/hoist_file: the hoist file is not valid"), std::string::npos) << error;
  EXPECT_NE(error.find("/geometry: missing (required)"), std::string::npos) << error;
}

TEST(DaemonConfig, MissingOrBrokenFilesAreNamed) {
  std::string error;
  EXPECT_FALSE(load_daemon_config("/nonexistent/catenaryd.json", &error));
  EXPECT_NE(error.find("cannot open /nonexistent/catenaryd.json"), std::string::npos) << error;
  EXPECT_FALSE(load_daemon_config(write_temp("broken.json", "{\"hoist_file\": "), &error));
  EXPECT_NE(error.find("not valid JSON"), std::string::npos) << error;
}

}  // namespace
}  // namespace catenary::service
