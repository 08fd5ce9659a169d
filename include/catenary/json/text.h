// Writing JSON text that never throws: what every published payload and saved file uses.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace catenary::json {

// Compact text (no spaces: nlohmann's dump with indent -1), members sorted by key; invalid
// UTF-8 in strings is replaced by U+FFFD instead of throwing. The estimate payloads write
// this same text directly (wire/detail/json_writer.h).
std::string dump_payload(const nlohmann::json& j);

// A number, or null when NaN or infinite (which JSON cannot carry).
nlohmann::json number_or_null(double v);
nlohmann::json number_or_null(const std::optional<double>& v);

// A string, or null when empty.
nlohmann::json string_or_null(const std::string& s);

}  // namespace catenary::json
