// read_scenario on a parsed document of arbitrary bytes. A string "hoist_file" is pointed at
// the bundled hoist (the fuzzer must not read files it names itself); any other type is left
// for the reader to refuse. Nothing may throw or crash, problems and result must agree.
#include <cstddef>
#include <cstdint>
#include <string>

#include "catenary/json/reader.h"
#include "catenary/synth/scenario_reader.h"
#include "fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto doc = catenary::json::parse_text(text, nullptr);
  if (!doc) return 0;
  if (nlohmann::json& d = *doc; d.is_object() && d.contains("hoist_file") && d["hoist_file"].is_string())
    d["hoist_file"] = "../hoists/yaoqiao.json";
  catenary::json::Problems problems;
  const auto scenario =
      catenary::synth::read_scenario(*doc, std::string(CATENARY_SOURCE_DIR) + "/config/scenarios", problems);
  FUZZ_CHECK(scenario.has_value() == problems.empty());
  if (scenario) {
    FUZZ_CHECK(!scenario->trips.empty());
    FUZZ_CHECK(scenario->sheaves.size() == static_cast<size_t>(scenario->hoist.rope_count()));
  }
  return 0;
}
