// Scenario files (docs/scenarios.md) -> synth::Scenario, every problem named by its key path.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "catenary/json/reader.h"
#include "catenary/synth/scenario.h"

namespace catenary::synth {

// Reads a scenario from parsed JSON. `base_dir` resolves a relative `hoist_file`. nullopt
// when anything is wrong, with every problem in `problems`.
std::optional<Scenario> read_scenario(const nlohmann::json& doc, const std::string& base_dir,
                                      json::Problems& problems);

// Loads and validates a scenario file; on failure `error` holds one line per problem, each
// naming the file and the key path.
std::optional<Scenario> load_scenario_file(const std::string& file, std::string* error);

}  // namespace catenary::synth
