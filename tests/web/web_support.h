// Test support for catenary-web: its configuration (the bundled catenaryd.json pointed at a
// test broker, plus a `web` section), a users file, and the binary as a child process on a
// loopback port the test picks. Header only.
#pragma once

#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "catenary/web/auth.h"
#include "child_process.h"
#include "mosquitto_broker.h"
#include "text_file.h"

namespace catenary::test {

inline bool under_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// Under CI=true a missing tool fails the test; elsewhere it skips it.
#define CATENARY_REQUIRE_TOOL(available, what)                                   \
  do {                                                                            \
    if (!(available)) {                                                           \
      if (::catenary::test::under_ci()) FAIL() << "missing under CI: " << (what); \
      GTEST_SKIP() << "missing: " << (what);                                      \
    }                                                                             \
  } while (0)

// config/catenaryd.json for the paper's hoist against the broker on `port`.
inline nlohmann::json web_test_config(int broker_port, const std::string& state_dir, const std::string& tag,
                                      const nlohmann::json& web) {
  const std::string source = CATENARY_SOURCE_DIR;
  nlohmann::json c = nlohmann::json::parse(read_text(source + "/config/catenaryd.json"));
  c["hoist_file"] = source + "/config/hoists/yaoqiao.json";
  c["broker"]["port"] = broker_port;
  c["broker"]["client_id"] = "catenaryd-" + tag;
  c["broker"]["reconnect_min_s"] = 0.1;
  c["broker"]["reconnect_max_s"] = 0.5;
  c["state_dir"] = state_dir;
  c["web"] = web;
  c["web"]["static_dir"] = source + "/web";
  c["web"]["broker"] = {{"client_id", "catenary-web-" + tag}};
  return c;
}

// A users file with one line per (name, password).
inline std::string write_users(const std::string& file, const std::vector<std::pair<std::string, std::string>>& users) {
  std::string text = "# test operators\n";
  for (const auto& [name, password] : users) {
    std::string error;
    text += name + ":" + web::hash_password(password, &error).value_or("") + "\n";
  }
  write_text(file, text);
  return file;
}

// catenary-web --config FILE, with its web port ready.
class WebProcess {
 public:
  WebProcess(const std::string& config_file, int port, const std::string& log)
      : port_(port), child_({CATENARY_WEB_BINARY, "--config", config_file}, log) {
    ready_ = child_.started() && wait_for_port(port, std::chrono::seconds(20));
  }
  bool ready() const { return ready_; }
  int port() const { return port_; }
  ChildProcess& child() { return child_; }

 private:
  int port_;
  ChildProcess child_;
  bool ready_ = false;
};

}  // namespace catenary::test
