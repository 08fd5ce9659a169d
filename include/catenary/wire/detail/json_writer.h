// JSON text written directly, byte for byte as json::dump_payload writes the same value built
// as an nlohmann::json (compact, numbers by the library's own shortest round-trip digits,
// strings escaped as it escapes them). For the payloads published every second: building the
// library's tree first (a std::map node and a key string per member, freed after the dump)
// cost more than writing the text. Exposed for the tests; not an interface.
//
// The library writes an object's members sorted by key (std::map, ascending bytes); the
// writer writes them in the order given, so callers give them sorted. The payloads' tests
// check each one against the library's dump of its own parse (tests/wire).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace catenary::wire::detail {

// The JSON string literal of valid UTF-8 text, appended to out: " and \ escaped,
// U+0000..U+001F as \b \t \n \f \r or \u00xx, everything else as is (what nlohmann-json's
// dump writes with ensure_ascii off).
void append_quoted_utf8(std::string& out, std::string_view text);
// Any text: the library's own escaping for what is not valid UTF-8 (U+FFFD for bad bytes).
void append_quoted(std::string& out, std::string_view text);

class JsonWriter {
 public:
  JsonWriter& object();  // {  ... end()
  JsonWriter& array();   // [  ... end()
  JsonWriter& end();     // closes the innermost object or array
  JsonWriter& key(std::string_view name);  // an object's member; its value follows
  JsonWriter& number(double v);            // null when NaN or infinite
  JsonWriter& number(const std::optional<double>& v);  // null when absent
  JsonWriter& integer(std::int64_t v);
  JsonWriter& count(std::uint64_t v);
  JsonWriter& boolean(bool v);
  JsonWriter& null();
  JsonWriter& string(std::string_view text);
  std::string take() { return std::move(out_); }

 private:
  void value_start();  // the comma before a value that is not its container's first
  void open(char opening, char closing);
  std::string out_;
  std::string closing_;  // the open containers' closing brackets, innermost last
  std::string first_;    // per open container: 1 until its first member or element
  bool after_key_ = false;
};

}  // namespace catenary::wire::detail
