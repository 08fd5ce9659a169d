// Reading documented JSON (configuration, hoist and scenario files) with every problem
// named by its key path, what was found and what is allowed; unknown keys are problems too.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace catenary::json {

// Problems found in one document, each "PATH: what is wrong" with PATH a JSON pointer.
class Problems {
 public:
  void add(const std::string& path, const std::string& what);
  bool empty() const { return list_.empty(); }
  const std::vector<std::string>& list() const { return list_; }
  // One problem per line, each prefixed by `source` (a file name) when given.
  std::string text(const std::string& source = {}) const;

 private:
  std::vector<std::string> list_;
};

// The allowed range of a number.
struct Range {
  double min = -1e308, max = 1e308;
  bool min_exclusive = false, max_exclusive = false;
  static Range positive() { return {0, 1e308, true, false}; }
  static Range non_negative() { return {0, 1e308, false, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  static Range any() { return {}; }
  bool contains(double v) const;
  std::string describe() const;  // "> 0", ">= 0", "in [0.1, 2]", "any number"
};

// A short rendering of a JSON value for messages: `"abc"`, `12`, `an object`, `an array`.
std::string describe_found(const nlohmann::json& value);

// Reads the keys of one JSON object. Each accessor records the key as known; finish()
// reports every key that no accessor asked for. A value that is missing (when required),
// of the wrong type or out of range is recorded in Problems and yields nullopt.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& value, std::string path, Problems& problems);

  bool valid() const { return object_ != nullptr; }
  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const { return path_ + "/" + key; }
  bool has(const std::string& key) const;

  std::optional<double> number(const std::string& key, Range range, bool required = true);
  double number_or(const std::string& key, double fallback, Range range);
  std::optional<int> integer(const std::string& key, int min, int max, bool required = true);
  std::optional<bool> boolean(const std::string& key, bool required = true);
  std::optional<std::string> string(const std::string& key, bool required = true);
  // A string that must be one of `allowed`.
  std::optional<std::string> choice(const std::string& key, const std::vector<std::string>& allowed,
                                    bool required = true);
  // A nested object's reader (invalid when missing or not an object; reported unless optional
  // and absent).
  ObjectReader object(const std::string& key, bool required = true);
  // An array value, or nullptr (reported when required or not an array).
  const nlohmann::json* array(const std::string& key, bool required = true);
  // Any value, or nullptr when absent. Marks the key as known.
  const nlohmann::json* value(const std::string& key);

  void finish();
  Problems& problems() { return problems_; }

 private:
  const nlohmann::json* find(const std::string& key, bool required);
  const nlohmann::json* object_ = nullptr;
  std::string path_;
  Problems& problems_;
  std::vector<std::string> known_;
};

// Parses a JSON file of at most max_bytes. Problems name the file and, for syntax errors,
// the line and column.
std::optional<nlohmann::json> parse_file(const std::string& file, Problems& problems,
                                         size_t max_bytes = 16u << 20);

// Parses JSON text without exceptions: nullopt and a message on a syntax error.
std::optional<nlohmann::json> parse_text(const std::string& text, std::string* error);

}  // namespace catenary::json
