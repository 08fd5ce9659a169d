#include "catenary/alarm/alarm_id.h"

#include <array>
#include <cctype>
#include <utility>

namespace catenary::alarm {

namespace {
constexpr std::array<std::pair<AlarmType, const char*>, 10> kTypes{{
    {AlarmType::kCollision, "collision"},
    {AlarmType::kAmplitude, "amplitude"},
    {AlarmType::kResonance, "resonance"},
    {AlarmType::kDeflection, "deflection"},
    {AlarmType::kImbalance, "imbalance"},
    {AlarmType::kEqualizer, "equalizer"},
    {AlarmType::kSensor, "sensor"},
    {AlarmType::kModel, "model"},
    {AlarmType::kForecast, "forecast"},
    {AlarmType::kDaemon, "daemon"},
}};

// A site number: 1..999 without leading zeros, as in the subject "catenary-3".
std::optional<int> parse_number(const std::string& s) {
  if (s.empty() || s.size() > 3 || s[0] == '0') return std::nullopt;
  int n = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + (c - '0');
  }
  return n;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::string numbered(const std::string& subject, const std::string& prefix, const char* form) {
  if (starts_with(subject, prefix) && parse_number(subject.substr(prefix.size()))) return {};
  return std::string("expected a subject of the form ") + form + ", found \"" + subject + "\"";
}
}  // namespace

const char* type_name(AlarmType type) {
  for (const auto& [t, name] : kTypes)
    if (t == type) return name;
  return "unknown";
}

std::optional<AlarmType> parse_type(const std::string& name) {
  for (const auto& [t, n] : kTypes)
    if (name == n) return t;
  return std::nullopt;
}

std::string AlarmId::text() const { return std::string(type_name(type)) + "/" + subject; }

AlarmId collision_id(int k) {
  return {AlarmType::kCollision, "catenary-" + std::to_string(k) + "-" + std::to_string(k + 1)};
}
AlarmId amplitude_id(int k) { return {AlarmType::kAmplitude, "catenary-" + std::to_string(k)}; }
AlarmId resonance_id(int k) { return {AlarmType::kResonance, "catenary-" + std::to_string(k)}; }
AlarmId sheave_deflection_id(int k) { return {AlarmType::kDeflection, "sheave-" + std::to_string(k)}; }
AlarmId drum_deflection_id() { return {AlarmType::kDeflection, "drum"}; }
AlarmId imbalance_id(int k) { return {AlarmType::kImbalance, "rope-" + std::to_string(k)}; }
AlarmId equalizer_id(int k) { return {AlarmType::kEqualizer, "cylinder-" + std::to_string(k)}; }
AlarmId sensor_id(const std::string& channel) { return {AlarmType::kSensor, channel}; }
AlarmId model_id() { return {AlarmType::kModel, "prediction"}; }
AlarmId forecast_id(int k) { return {AlarmType::kForecast, "rope-" + std::to_string(k)}; }
AlarmId daemon_id(const std::string& part) { return {AlarmType::kDaemon, part}; }

std::string check_subject(const AlarmId& id) {
  const std::string& s = id.subject;
  switch (id.type) {
    case AlarmType::kCollision: {
      const std::string form = "catenary-<k>-<k+1>";
      const std::string bad = "expected a subject of the form " + form + ", found \"" + s + "\"";
      if (!starts_with(s, "catenary-")) return bad;
      const std::string rest = s.substr(9);
      const auto dash = rest.find('-');
      if (dash == std::string::npos) return bad;
      const auto a = parse_number(rest.substr(0, dash)), b = parse_number(rest.substr(dash + 1));
      if (!a || !b || *b != *a + 1) return bad;
      return {};
    }
    case AlarmType::kAmplitude:
    case AlarmType::kResonance: return numbered(s, "catenary-", "catenary-<k>");
    case AlarmType::kDeflection:
      if (s == "drum") return {};
      return numbered(s, "sheave-", "sheave-<k> or drum");
    case AlarmType::kImbalance:
    case AlarmType::kForecast: return numbered(s, "rope-", "rope-<k>");
    case AlarmType::kEqualizer: return numbered(s, "cylinder-", "cylinder-<k>");
    case AlarmType::kSensor:
    case AlarmType::kDaemon: {
      // A channel name becomes one topic level: no '/', '+', '#' or spaces.
      bool ok = !s.empty() && s.size() <= 64 && s.front() != '-' && s.back() != '-';
      for (char c : s)
        ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-');
      if (ok) return {};
      return "expected a channel name of lower-case letters, digits and '-' (e.g. "
             "sheave-4-deflection), found \"" + s + "\"";
    }
    case AlarmType::kModel:
      if (s == "prediction") return {};
      return "expected the subject prediction, found \"" + s + "\"";
  }
  return "unknown alarm type";
}

std::optional<AlarmId> parse_id(const std::string& text, std::string* error) {
  const auto slash = text.find('/');
  auto fail = [&](const std::string& why) -> std::optional<AlarmId> {
    if (error) *error = "alarm \"" + text + "\": " + why;
    return std::nullopt;
  };
  if (slash == std::string::npos) return fail("expected <type>/<subject>");
  const auto type = parse_type(text.substr(0, slash));
  if (!type) {
    std::string list;
    for (const auto& [t, n] : kTypes) list += (list.empty() ? "" : ", ") + std::string(n);
    return fail("unknown type (expected one of " + list + ")");
  }
  AlarmId id{*type, text.substr(slash + 1)};
  if (std::string why = check_subject(id); !why.empty()) return fail(why);
  return id;
}

}  // namespace catenary::alarm
