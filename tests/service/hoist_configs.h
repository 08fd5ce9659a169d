// Monitor configurations for the service tests: the bundled one (the paper's hoist) and one
// of an invented second hoist with other numbers everywhere (six ropes, a 61 m span, 2.8 m
// wheels, 12 m/s), written to a temporary directory.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "catenary/config/daemon_config.h"

namespace catenary::testing {

// ctest runs the tests in parallel processes that all write the same two files: each writes
// a private file and renames it into place (rename(2) is atomic), so that no reader ever
// sees a file another process has just truncated.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = path.string() + "." + std::to_string(::getpid()) + ".tmp";
  { std::ofstream(temporary) << text; }
  std::filesystem::rename(temporary, path);
}

inline config::MonitorConfig paper_monitor_config() {
  std::string error;
  auto c = config::load_daemon_config(std::string(CATENARY_SOURCE_DIR) + "/config/catenaryd.json", &error);
  EXPECT_TRUE(c) << error;
  return c ? c->monitor : config::MonitorConfig{};
}

// Six ropes, L = 61 m, R = 2.8 m, cruise 12 m/s; masses scaled so that the rope tension is
// about 200 kN.
inline config::MonitorConfig second_hoist_monitor_config() {
  const std::filesystem::path dir = std::filesystem::path(CATENARY_BINARY_DIR) / "second-hoist-config";
  std::filesystem::create_directories(dir);
  write_file_atomically(dir / "hoist.json", R"({
    "name": "an invented six-rope hoist", "site": "testmine", "hoist": "aux",
    "geometry": {"hoisting_height_m": 900, "wheel_radius_m": 2.8, "catenary_length_m": 61, "clear_spacing_mm": 300},
    "masses": {"sheave_equivalent_kg": 11000, "payload_kg": 30000, "container_kg": 38000, "attached_parts_kg": 9000},
    "ropes": {"main": {"count": 6, "density_kg_per_m": 6.2}, "tail": {"count": 4, "density_kg_per_m": 9.3},
              "hanging_length_at_top_m": 0},
    "limits": {"groove_deflection_mm": 1.5},
    "standard_trip": {"distance_m": 900, "cruise_speed_m_per_s": 12, "acceleration_m_per_s2": 0.8,
                      "deceleration_m_per_s2": 0.8, "direction": "descending", "load": "empty"},
    "gravity_m_per_s2": 9.81})");
  write_file_atomically(dir / "catenaryd.json", R"({
    "hoist_file": "hoist.json",
    "broker": {"host": "127.0.0.1"},
    "cylinders": {"effective_area_m2": 0.025},
    "state_dir": "state"})");
  std::string error;
  auto c = config::load_daemon_config((dir / "catenaryd.json").string(), &error);
  EXPECT_TRUE(c) << error;
  return c ? c->monitor : config::MonitorConfig{};
}

}  // namespace catenary::testing
