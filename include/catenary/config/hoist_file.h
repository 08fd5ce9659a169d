// The hoist description file (config/hoists/*.json): the model's parameters, the safety
// geometry and the standard trip of one hoist. Documented in docs/hoist-file.md.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "catenary/json/reader.h"
#include "catenary/model/hoist.h"

namespace catenary::config {

struct HoistDescription {
  std::string name;                   // free text
  std::string site, hoist;            // identifiers used in topic names
  model::HoistParameters parameters;  // SI
  double clear_spacing_m = 0;         // between adjacent catenaries at rest
  double groove_deflection_limit_m = 0;
  model::TripProfile standard_trip;
  model::Load standard_load = model::Load::kEmpty;
  int rope_count() const { return parameters.main_rope_count; }
  bool operator==(const HoistDescription&) const = default;  // a reload compares them (service/window_inputs.h)
};

// Reads a hoist description from parsed JSON; nullopt when anything is wrong, with every
// problem in `problems` (a half-valid description is never returned).
std::optional<HoistDescription> read_hoist(const nlohmann::json& doc, json::Problems& problems);

// Loads and validates a hoist file. On failure `error` holds one line per problem, each
// naming the file and the key path.
std::optional<HoistDescription> load_hoist_file(const std::string& file, std::string* error);

}  // namespace catenary::config
