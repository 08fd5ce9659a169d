// Shared by the synth tests: a small scenario on the paper's hoist (short trips, so that a
// whole log takes a fraction of a second) and helpers over generated records.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "catenary/wire/payload_decoder.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"

namespace catenary::synth::test {

inline std::string hoist_file() { return std::string(CATENARY_SOURCE_DIR) + "/config/hoists/yaoqiao.json"; }

// Two 60 m trips at 3 m/s (about 24 s each) with short rests; Table 2's sheave deflections.
inline nlohmann::json small_scenario() {
  auto wheel = [](double a1, double a2, double p2) {
    return nlohmann::json{{"harmonics", {{{"order", 1}, {"amp_mm", a1}, {"phase_deg", 0}},
                                         {{"order", 2}, {"amp_mm", a2}, {"phase_deg", p2}}}}};
  };
  return {
      {"name", "small"},
      {"hoist_file", hoist_file()},
      {"seed", 7},
      {"timing", {{"rest_before_first_s", 3}, {"rest_between_s", 4}, {"rest_after_last_s", 2}}},
      {"trips", {{{"distance_m", 60}, {"cruise_speed_m_per_s", 3}}, {{"distance_m", 60}, {"cruise_speed_m_per_s", 3}}}},
      {"deflection", {{"spike_rate_per_min", 0},
                      {"sheaves", {wheel(1.296, 0.92, 30), wheel(2.381, 2.51, 60), wheel(4.1, 3.5, 90),
                                   wheel(4.781, 4.53, 120)}},
                      {"drum", wheel(0.417, 0.18, 45)}}},
      {"equalizer", {{"imbalance", {1.31, 0.89, 0.91, 0.90}}, {"fluctuation", 0.03}}},
  };
}

inline Scenario read(const nlohmann::json& doc) {
  json::Problems problems;
  auto s = read_scenario(doc, "", problems);
  EXPECT_TRUE(s) << problems.text();
  return s.value_or(Scenario{});
}

inline std::vector<const SynthRecord*> on_topic(const GenerateResult& r, const std::string& suffix) {
  std::vector<const SynthRecord*> out;
  for (const auto& rec : r.records)
    if (rec.topic.size() >= suffix.size() && rec.topic.compare(rec.topic.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(&rec);
  return out;
}

inline ingest::SampleBlock decode_ok(const std::string& payload) {
  auto d = wire::decode_payload(payload);
  EXPECT_TRUE(d.ok()) << payload << ": " << d.detail;
  return d.block.value_or(ingest::SampleBlock{});
}

}  // namespace catenary::synth::test
