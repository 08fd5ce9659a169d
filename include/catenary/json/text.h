// Writing JSON text that never throws: what every published payload and saved file uses.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace catenary::json {

// Compact text (", " and ": " separators as nlohmann writes them with indent -1); invalid
// UTF-8 in strings is replaced by U+FFFD instead of throwing.
std::string dump_payload(const nlohmann::json& j);

// A number, or null when NaN or infinite (which JSON cannot carry).
nlohmann::json number_or_null(double v);
nlohmann::json number_or_null(const std::optional<double>& v);

// A string, or null when empty.
nlohmann::json string_or_null(const std::string& s);

}  // namespace catenary::json
