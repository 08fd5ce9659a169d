// simdjson's DOM parser with a reusable padded copy of its input (simdjson reads up to
// SIMDJSON_PADDING bytes past the end): one per thread, so that the fast paths of the
// payload decoder and the log reader allocate nothing once warm. Private to the wire format.
#pragma once

#include <simdjson.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string_view>

namespace catenary::wire::detail {

class PaddedParser {
 public:
  // Parses a copy of `text`; the element (and its strings) live until the next parse.
  simdjson::error_code parse(std::string_view text, simdjson::dom::element& root) {
    const size_t need = text.size() + simdjson::SIMDJSON_PADDING;
    if (need > capacity_) {
      capacity_ = std::max(need, capacity_ * 2);
      buffer_ = std::make_unique<char[]>(capacity_);
    }
    if (!text.empty()) std::memcpy(buffer_.get(), text.data(), text.size());
    std::memset(buffer_.get() + text.size(), 0, simdjson::SIMDJSON_PADDING);
    return parser_.parse(buffer_.get(), text.size(), false).get(root);
  }

  static PaddedParser& for_this_thread() {
    thread_local PaddedParser p;
    return p;
  }

 private:
  simdjson::dom::parser parser_;
  std::unique_ptr<char[]> buffer_;
  size_t capacity_ = 0;
};

// A JSON number as nlohmann's get<double>() gives it: integers converted, doubles as
// parsed (both libraries round correctly). False for anything else.
inline bool padded_json_number(simdjson::dom::element e, double& out) {
  switch (e.type()) {
    case simdjson::dom::element_type::DOUBLE: return !e.get_double().get(out);
    case simdjson::dom::element_type::INT64: {
      int64_t i = 0;
      if (e.get_int64().get(i)) return false;
      out = static_cast<double>(i);
      return true;
    }
    case simdjson::dom::element_type::UINT64: {
      uint64_t u = 0;
      if (e.get_uint64().get(u)) return false;
      out = static_cast<double>(u);
      return true;
    }
    default: return false;
  }
}

// Nesting depth of a value: 0 for a scalar, 1 + the deepest member for an array or object
// (what prescan_json counts, for a document that parsed). Stops counting past `limit`.
inline int padded_json_depth(simdjson::dom::element e, int limit) {
  if (limit < 0) return 1;
  int deepest = 0;
  simdjson::dom::array a;
  if (!e.get_array().get(a)) {
    for (simdjson::dom::element x : a) deepest = std::max(deepest, padded_json_depth(x, limit - 1));
    return 1 + deepest;
  }
  simdjson::dom::object o;
  if (!e.get_object().get(o)) {
    for (simdjson::dom::key_value_pair f : o) deepest = std::max(deepest, padded_json_depth(f.value, limit - 1));
    return 1 + deepest;
  }
  return 0;
}

}  // namespace catenary::wire::detail
