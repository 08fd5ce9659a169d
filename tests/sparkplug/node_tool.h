// The independent Sparkplug codec of the tests: tests/sparkplug/spb.js (the npm package
// sparkplug-payload, installed by tools/setup-node-tools) run by node as a child process.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace catenary::sparkplug::testing {

// "" when node and the package are there, else what is missing.
std::string node_tool_missing();

// True when the CI variable is "true": then a missing tool fails a test instead of skipping it.
bool in_ci();

// The payload bytes decoded by spb.js, as its JSON (see spb.js), or nullopt and the failure
// in `error`.
std::optional<nlohmann::json> node_decode(const std::string& bytes, std::string* error);
// Many payloads decoded by one run of spb.js (decode-many), in order.
std::optional<std::vector<nlohmann::json>> node_decode_many(const std::vector<std::string>& payloads,
                                                            std::string* error);
// A payload encoded by spb.js from its JSON description.
std::optional<std::string> node_encode(const nlohmann::json& description, std::string* error);

}  // namespace catenary::sparkplug::testing

// Skips (fails under CI=true) the test when node or sparkplug-payload is missing.
#define REQUIRE_NODE_TOOL()                                                              \
  do {                                                                                   \
    const std::string missing_ = ::catenary::sparkplug::testing::node_tool_missing();    \
    if (!missing_.empty()) {                                                             \
      if (::catenary::sparkplug::testing::in_ci()) FAIL() << missing_ << " (CI=true)";   \
      GTEST_SKIP() << missing_;                                                          \
    }                                                                                    \
  } while (0)
