#include "catenary/json/text.h"

#include <cmath>

namespace catenary::json {

using Json = nlohmann::json;

std::string dump_payload(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json number_or_null(const std::optional<double>& v) { return v ? number_or_null(*v) : Json(nullptr); }

Json string_or_null(const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); }

}  // namespace catenary::json
