#include "catenary/wire/detail/json_writer.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "text_scan.h"

namespace catenary::wire::detail {

void append_quoted_utf8(std::string& out, std::string_view s) {
  out.reserve(out.size() + s.size() + s.size() / 8 + 2);
  out += '"';
  size_t copied = 0;  // s[copied, i) is still to be appended as is
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c != '"' && c != '\\') continue;
    out.append(s.substr(copied, i - copied));
    copied = i + 1;
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default: {
        char code[7];
        std::snprintf(code, sizeof code, "\\u%04x", unsigned(c));
        out += code;
      }
    }
  }
  out.append(s.substr(copied));
  out += '"';
}

void append_quoted(std::string& out, std::string_view s) {
  if (valid_utf8(s)) return append_quoted_utf8(out, s);
  out += nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void JsonWriter::value_start() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (first_.empty()) return;
  if (first_.back() == 0) out_ += ',';
  first_.back() = 0;
}

void JsonWriter::open(char opening, char closing) {
  value_start();
  out_ += opening;
  closing_ += closing;
  first_ += char(1);
}

JsonWriter& JsonWriter::object() {
  open('{', '}');
  return *this;
}

JsonWriter& JsonWriter::array() {
  open('[', ']');
  return *this;
}

JsonWriter& JsonWriter::end() {
  if (closing_.empty()) return *this;
  out_ += closing_.back();
  closing_.pop_back();
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::key(std::string_view name) {
  value_start();
  append_quoted(out_, name);
  out_ += ':';
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::number(double v) {
  if (!std::isfinite(v)) return null();
  value_start();
  // The library's own formatting of a double (what its dump writes): the shortest digits
  // that read back to v, in its fixed or exponent form, ".0" on whole numbers.
  char buffer[64];
  char* end = nlohmann::detail::to_chars(buffer, buffer + sizeof buffer, v);
  out_.append(buffer, end);
  return *this;
}

JsonWriter& JsonWriter::number(const std::optional<double>& v) { return v ? number(*v) : null(); }

namespace {

// An integer as the library writes it: plain decimal digits.
template <typename Integer>
void append_integer(std::string& out, Integer v) {
  char buffer[24];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, r.ptr);
}

}  // namespace

JsonWriter& JsonWriter::integer(std::int64_t v) {
  value_start();
  append_integer(out_, v);
  return *this;
}

JsonWriter& JsonWriter::count(std::uint64_t v) {
  value_start();
  append_integer(out_, v);
  return *this;
}

JsonWriter& JsonWriter::boolean(bool v) {
  value_start();
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::null() {
  value_start();
  out_ += "null";
  return *this;
}

JsonWriter& JsonWriter::string(std::string_view text) {
  value_start();
  append_quoted(out_, text);
  return *this;
}

}  // namespace catenary::wire::detail
