#include <gtest/gtest.h>

#include <filesystem>

#include "synth_test_support.h"

namespace catenary::synth {
namespace {

bool names(const json::Problems& p, const std::string& path) {
  for (const auto& line : p.list())
    if (line.rfind(path + ":", 0) == 0) return true;
  return false;
}

TEST(ScenarioReader, DefaultsAreThoseDocumented) {
  const Scenario s = test::read({{"hoist_file", test::hoist_file()}});
  EXPECT_EQ(s.topic_prefix, "catenary/yaoqiao/main");
  EXPECT_DOUBLE_EQ(s.start_epoch_s, 1765650000.0);
  EXPECT_EQ(s.trips.size(), 2u);
  EXPECT_DOUBLE_EQ(s.deflection.stream.rate_hz, 500);
  EXPECT_DOUBLE_EQ(s.deflection.stream.block_s, 0.1);
  EXPECT_DOUBLE_EQ(s.equalizer.stream.rate_hz, 50);
  EXPECT_DOUBLE_EQ(s.equalizer.stream.block_s, 0.2);
  EXPECT_DOUBLE_EQ(s.equalizer.area_m2, 0.0201);
  EXPECT_DOUBLE_EQ(s.speed.rate_hz, 20);
  EXPECT_FALSE(s.transverse.stream.enabled);
  EXPECT_EQ(s.equalizer.imbalance, std::vector<double>(4, 1.0));
}

TEST(ScenarioReader, EveryProblemIsNamedByItsKeyPath) {
  nlohmann::json doc = test::small_scenario();
  doc["bogus"] = 1;
  doc["equalizer"]["area_m2"] = -1;
  doc["equalizer"]["imbalance"] = {1.0, "x"};
  doc["deflection"]["sheaves"][3]["harmonics"][1]["amp_mm"] = "big";
  doc["trips"][1]["load"] = "heavy";
  doc["faults"] = {{{"type", "melt"}, {"channel", "sheave-9-deflection"}},
                   {{"type", "end_stop"}, {"channel", "drum-deflection"}, {"start_s", 5}, {"end_s", 2}}};
  doc["deflection"]["block_s"] = 0.1234;
  json::Problems p;
  EXPECT_FALSE(read_scenario(doc, "", p));
  for (const char* path : {"/bogus", "/equalizer/area_m2", "/equalizer/imbalance", "/equalizer/imbalance/1",
                           "/deflection/sheaves/3/harmonics/1/amp_mm", "/trips/1/load", "/faults/0/type",
                           "/faults/0/channel", "/faults/1/channel", "/faults/1/end_s", "/deflection/block_s"})
    EXPECT_TRUE(names(p, path)) << path << "\n" << p.text();
}

TEST(ScenarioReader, AMissingHoistFileIsNamed) {
  json::Problems p;
  EXPECT_FALSE(read_scenario({{"hoist_file", "/nonexistent/hoist.json"}}, "", p));
  EXPECT_TRUE(names(p, "/hoist_file")) << p.text();
}

TEST(ScenarioReader, EveryBundledScenarioIsAcceptedAndGenerates) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(CATENARY_SOURCE_DIR) + "/config/scenarios")) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    std::string error;
    auto s = load_scenario_file(entry.path().string(), &error);
    ASSERT_TRUE(s) << error;
    EXPECT_FALSE(s->statement.empty()) << entry.path();
    const auto expect = nlohmann::json::parse(s->expect_json);
    EXPECT_TRUE(expect.contains("raise") && expect.contains("not_raise_types")) << entry.path();
    const GenerateResult r = generate(*s);
    ASSERT_TRUE(r.ok) << entry.path() << ": " << r.message;
    EXPECT_GE(r.plan.trips.size(), 2u);
    // Two or three trips each, but the drift across a dozen trips and more.
    if (entry.path().stem() == "slow-drift") EXPECT_GE(r.plan.trips.size(), 12u);
    else EXPECT_LE(r.plan.trips.size(), 3u);
    EXPECT_FALSE(r.records.empty());
  }
  EXPECT_EQ(count, 8);  // six on the paper's hoist (one at reduced speed), its slow drift, one on the six-rope example hoist
}

TEST(ScenarioReader, TripsThatLeaveTheShaftAreRefusedByThePlan) {
  nlohmann::json doc = test::small_scenario();
  doc["trips"] = {{{"direction", "ascending"}}};
  const Scenario s = test::read(doc);
  const GenerateResult r = generate(s);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("/trips/0"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace catenary::synth
