// Test support: a catenaryd configuration for the paper's hoist (config/hoists/yaoqiao.json)
// against a test broker, with a short keepalive and quick reconnects. No sensor data comes in
// these tests, so the sensor alarms fire one second after start. Header only (nlohmann-json):
// the daemon and fault tests use it; the support library does not depend on JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace catenary::test {

inline nlohmann::json paper_daemon_config(int port, const std::string& prefix,
                                          const std::string& state_dir,
                                          const std::string& client_id) {
  return {{"hoist_file", std::string(CATENARY_SOURCE_DIR) + "/config/hoists/yaoqiao.json"},
          {"topic_prefix", prefix},
          {"broker",
           {{"host", "127.0.0.1"}, {"port", port}, {"client_id", client_id},
            {"keepalive_s", 5}, {"session_expiry_s", 600}, {"reconnect_min_s", 0.1},
            {"reconnect_max_s", 0.5}}},
          {"cylinders", {{"effective_area_m2", 0.0201}}},
          {"estimation", {{"publish_interval_s", 0.2}, {"startup_grace_s", 1}}},
          {"state_dir", state_dir},
          {"log_level", "debug"}};
}

}  // namespace catenary::test
