// The JSON configuration readers on arbitrary bytes: parse, then
//  - read_hoist on the document (the hoist file reader),
//  - read_daemon_config on it, with a string "hoist_file" pointed at the bundled hoist
//    (config/hoists/yaoqiao.json: the fuzzer must not read files it names itself; any other
//    type is left for the reader to refuse).
// Nothing may throw or crash; an accepted configuration must be usable as the daemon uses it
// (its topic map builds, every alarm rule is consistent).
#include <cstddef>
#include <cstdint>
#include <string>

#include "catenary/config/hoist_file.h"
#include "catenary/wire/topic_map.h"
#include "catenary/json/reader.h"
#include "catenary/config/daemon_config.h"
#include "fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto doc = catenary::json::parse_text(text, nullptr);
  if (!doc) return 0;

  {
    catenary::json::Problems problems;
    const auto hoist = catenary::config::read_hoist(*doc, problems);
    FUZZ_CHECK(hoist.has_value() == problems.empty());
    if (hoist) FUZZ_CHECK(hoist->rope_count() >= 1);
  }

  if (nlohmann::json& d = *doc; d.is_object() && d.contains("hoist_file") && d["hoist_file"].is_string())
    d["hoist_file"] = "hoists/yaoqiao.json";
  catenary::json::Problems problems;
  const auto config =
      catenary::config::read_daemon_config(*doc, std::string(CATENARY_SOURCE_DIR) + "/config", problems);
  FUZZ_CHECK(config.has_value() == problems.empty());
  if (config) {
    std::string why;
    const catenary::config::MonitorConfig& m = config->monitor;
    FUZZ_CHECK(catenary::wire::TopicMap::build(m.topics, &why).has_value());
    FUZZ_CHECK(!m.rules.empty());
    for (const auto& rule : m.rules) FUZZ_CHECK(rule.check().empty());
    FUZZ_CHECK(m.prediction.min_interval_s <= m.prediction.interval_s);
    FUZZ_CHECK(m.prediction.problems().empty() && m.estimation.problems().empty());
    FUZZ_CHECK(m.estimation.tension.cylinders.size() == static_cast<size_t>(m.hoist.rope_count()));
  }
  return 0;
}
