#include "catenary/json/reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace catenary::json {

void Problems::add(const std::string& path, const std::string& what) {
  list_.push_back((path.empty() ? std::string("(top level)") : path) + ": " + what);
}

std::string Problems::text(const std::string& source) const {
  std::string out;
  for (const std::string& p : list_) {
    if (!source.empty()) out += source + ": ";
    out += p + "\n";
  }
  return out;
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_exclusive ? !(v > min) : !(v >= min)) return false;
  if (max_exclusive ? !(v < max) : !(v <= max)) return false;
  return true;
}

namespace {
std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

std::string Range::describe() const {
  const bool has_min = min > -1e308, has_max = max < 1e308;
  if (has_min && has_max && !min_exclusive && !max_exclusive)
    return "in [" + number_text(min) + ", " + number_text(max) + "]";
  std::string out;
  if (has_min) out += (min_exclusive ? "> " : ">= ") + number_text(min);
  if (has_max) out += std::string(has_min ? " and " : "") + (max_exclusive ? "< " : "<= ") + number_text(max);
  return out.empty() ? "any number" : out;
}

std::string describe_found(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::null: return "null";
    default: break;
  }
  std::string text = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

ObjectReader::ObjectReader(const nlohmann::json& value, std::string path, Problems& problems)
    : path_(std::move(path)), problems_(problems) {
  if (value.is_object()) object_ = &value;
  else problems_.add(path_, "expected an object, found " + describe_found(value));
}

bool ObjectReader::has(const std::string& key) const {
  return object_ && object_->find(key) != object_->end();
}

const nlohmann::json* ObjectReader::find(const std::string& key, bool required) {
  known_.push_back(key);
  if (!object_) return nullptr;
  const auto it = object_->find(key);
  if (it == object_->end()) {
    if (required) problems_.add(key_path(key), "missing (required)");
    return nullptr;
  }
  return &*it;
}

std::optional<double> ObjectReader::number(const std::string& key, Range range, bool required) {
  const nlohmann::json* v = find(key, required);
  if (!v) return std::nullopt;
  if (!v->is_number()) {
    problems_.add(key_path(key), "expected a number " + range.describe() + ", found " + describe_found(*v));
    return std::nullopt;
  }
  const double d = v->get<double>();
  if (!range.contains(d)) {
    problems_.add(key_path(key), "expected a number " + range.describe() + ", found " + describe_found(*v));
    return std::nullopt;
  }
  return d;
}

double ObjectReader::number_or(const std::string& key, double fallback, Range range) {
  if (!has(key)) {
    known_.push_back(key);
    return fallback;
  }
  return number(key, range).value_or(fallback);
}

std::optional<int> ObjectReader::integer(const std::string& key, int min, int max, bool required) {
  const nlohmann::json* v = find(key, required);
  if (!v) return std::nullopt;
  const std::string allowed = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!v->is_number_integer() && !(v->is_number_float() && std::floor(v->get<double>()) == v->get<double>())) {
    problems_.add(key_path(key), "expected " + allowed + ", found " + describe_found(*v));
    return std::nullopt;
  }
  const double d = v->get<double>();
  if (d < min || d > max) {
    problems_.add(key_path(key), "expected " + allowed + ", found " + describe_found(*v));
    return std::nullopt;
  }
  return static_cast<int>(d);
}

std::optional<bool> ObjectReader::boolean(const std::string& key, bool required) {
  const nlohmann::json* v = find(key, required);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) {
    problems_.add(key_path(key), "expected true or false, found " + describe_found(*v));
    return std::nullopt;
  }
  return v->get<bool>();
}

std::optional<std::string> ObjectReader::string(const std::string& key, bool required) {
  const nlohmann::json* v = find(key, required);
  if (!v) return std::nullopt;
  if (!v->is_string()) {
    problems_.add(key_path(key), "expected a string, found " + describe_found(*v));
    return std::nullopt;
  }
  return v->get<std::string>();
}

std::optional<std::string> ObjectReader::choice(const std::string& key,
                                                const std::vector<std::string>& allowed,
                                                bool required) {
  const nlohmann::json* v = find(key, required);
  if (!v) return std::nullopt;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  if (!v->is_string() || std::find(allowed.begin(), allowed.end(), v->get<std::string>()) == allowed.end()) {
    problems_.add(key_path(key), "expected one of " + list + ", found " + describe_found(*v));
    return std::nullopt;
  }
  return v->get<std::string>();
}

ObjectReader ObjectReader::object(const std::string& key, bool required) {
  const nlohmann::json* v = find(key, required);
  static const nlohmann::json kEmptyObject = nlohmann::json::object();
  if (!v) {
    ObjectReader absent(kEmptyObject, key_path(key), problems_);
    if (required || !object_) absent.object_ = nullptr;  // already reported, or parent invalid
    return absent;
  }
  return ObjectReader(*v, key_path(key), problems_);
}

const nlohmann::json* ObjectReader::array(const std::string& key, bool required) {
  const nlohmann::json* v = find(key, required);
  if (!v) return nullptr;
  if (!v->is_array()) {
    problems_.add(key_path(key), "expected an array, found " + describe_found(*v));
    return nullptr;
  }
  return v;
}

const nlohmann::json* ObjectReader::value(const std::string& key) { return find(key, false); }

void ObjectReader::finish() {
  if (!object_) return;
  for (const auto& item : object_->items()) {
    if (std::find(known_.begin(), known_.end(), item.key()) != known_.end()) continue;
    std::string allowed;
    for (const auto& k : known_) {
      if (allowed.find("\"" + k + "\"") == std::string::npos)
        allowed += (allowed.empty() ? "\"" : ", \"") + k + "\"";
    }
    problems_.add(key_path(item.key()), "unknown key (allowed here: " + allowed + ")");
  }
}

std::optional<nlohmann::json> parse_text(const std::string& text, std::string* error) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    if (error) {
      std::string what = e.what();
      // "[json.exception.parse_error.101] parse error at line 3, column 5: ..." -> from "line"
      const auto at = what.find("line ");
      *error = at == std::string::npos ? what : what.substr(at);
    }
    return std::nullopt;
  } catch (const nlohmann::json::exception& e) {
    // out_of_range.406: a number literal beyond a double (1e400) is thrown as out_of_range,
    // not parse_error, and carries no position: "number overflow parsing '1e400'".
    if (error) {
      std::string what = e.what();
      const auto at = what.find("] ");
      *error = at == std::string::npos ? what : what.substr(at + 2);
    }
    return std::nullopt;
  }
}

std::optional<nlohmann::json> parse_file(const std::string& file, Problems& problems,
                                         size_t max_bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    problems.add("", "cannot open " + file);
    return std::nullopt;
  }
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      problems.add("", file + " is larger than " + std::to_string(max_bytes) + " bytes");
      return std::nullopt;
    }
  }
  std::string error;
  auto doc = parse_text(text, &error);
  if (!doc) problems.add("", "not valid JSON: " + error);
  return doc;
}

}  // namespace catenary::json
