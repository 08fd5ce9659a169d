#include "catenary/config/hoist_file.h"

#include <gtest/gtest.h>

#include <fstream>

namespace catenary::config {
namespace {

const std::string kYaoqiao = std::string(CATENARY_SOURCE_DIR) + "/config/hoists/yaoqiao.json";

nlohmann::json yaoqiao() {
  std::ifstream in(kYaoqiao);
  return nlohmann::json::parse(in);
}

TEST(HoistFile, BundledPaperHoistMatchesTable3) {
  std::string error;
  const auto d = load_hoist_file(kYaoqiao, &error);
  ASSERT_TRUE(d) << error;
  const model::HoistParameters& p = d->parameters;
  EXPECT_EQ(p.hoisting_height_m, 670);
  EXPECT_EQ(p.wheel_radius_m, 2.25);
  EXPECT_EQ(p.catenary_length_m, 43.74);
  EXPECT_EQ(p.sheave_equivalent_mass_kg, 7250);
  EXPECT_EQ(p.payload_mass_kg, 19200);
  EXPECT_EQ(p.container_mass_kg, 24800);
  EXPECT_EQ(p.attached_mass_kg, 6960);
  EXPECT_EQ(p.main_rope_count, 4);
  EXPECT_EQ(p.tail_rope_count, 3);
  EXPECT_EQ(p.main_rope_density_kg_per_m, 7.86);
  EXPECT_EQ(p.tail_rope_density_kg_per_m, 10.45);
  EXPECT_DOUBLE_EQ(d->clear_spacing_m, 0.350);
  EXPECT_DOUBLE_EQ(d->groove_deflection_limit_m, 2e-3);
  EXPECT_EQ(d->standard_trip.distance_m, 670);
  EXPECT_EQ(d->standard_trip.cruise_speed_m_per_s, 9.47);
  EXPECT_EQ(d->standard_trip.acceleration_m_per_s2, 0.75);
  EXPECT_EQ(d->standard_trip.direction, model::TripDirection::kDescending);
  EXPECT_EQ(d->standard_load, model::Load::kEmpty);
  EXPECT_EQ(d->site, "yaoqiao");
}

TEST(HoistFile, EveryProblemIsNamedAndNothingIsReturned) {
  nlohmann::json doc = yaoqiao();
  doc["geometry"]["wheel_radius_m"] = -2.25;
  doc["ropes"]["main"]["count"] = "four";
  doc["standard_trip"]["direction"] = "sideways";
  doc["masses"]["payload"] = 1;
  doc["geometry"].erase("catenary_length_m");
  json::Problems problems;
  EXPECT_FALSE(read_hoist(doc, problems));
  const std::string text = problems.text();
  EXPECT_NE(text.find("/geometry/wheel_radius_m: expected a number > 0, found -2.25"), std::string::npos) << text;
  EXPECT_NE(text.find("/ropes/main/count: expected an integer in [1, 16], found \"four\""), std::string::npos) << text;
  EXPECT_NE(text.find("/standard_trip/direction: expected one of \"descending\", \"ascending\", found \"sideways\""),
            std::string::npos) << text;
  EXPECT_NE(text.find("/masses/payload: unknown key"), std::string::npos) << text;
  EXPECT_NE(text.find("/geometry/catenary_length_m: missing (required)"), std::string::npos) << text;
  EXPECT_EQ(problems.list().size(), 5u) << text;
}

TEST(HoistFile, TripLongerThanTheShaftIsRefused) {
  nlohmann::json doc = yaoqiao();
  doc["standard_trip"]["distance_m"] = 700;
  json::Problems problems;
  EXPECT_FALSE(read_hoist(doc, problems));
  EXPECT_NE(problems.text().find("/standard_trip/distance_m"), std::string::npos);
}

TEST(HoistFile, FileErrorsNameTheFile) {
  std::string error;
  EXPECT_FALSE(load_hoist_file("/nonexistent/hoist.json", &error));
  EXPECT_NE(error.find("/nonexistent/hoist.json"), std::string::npos);
  const std::string bad = std::string(CATENARY_BINARY_DIR) + "/bad_hoist.json";
  std::ofstream(bad) << "{\"geometry\": ";
  EXPECT_FALSE(load_hoist_file(bad, &error));
  EXPECT_NE(error.find("not valid JSON"), std::string::npos) << error;
}

}  // namespace
}  // namespace catenary::config
