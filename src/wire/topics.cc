#include "catenary/wire/topics.h"

namespace catenary::wire {

std::string input_path(ingest::ChannelId c) {
  using ingest::ChannelKind;
  const std::string k = std::to_string(c.index);
  switch (c.kind) {
    case ChannelKind::kSheaveDeflection: return "in/sheave/" + k + "/deflection";
    case ChannelKind::kDrumDeflection: return "in/drum/deflection";
    case ChannelKind::kEqualizerPressure: return "in/equalizer/" + k + "/pressure";
    case ChannelKind::kWinderSpeed: return "in/winder/speed";
    case ChannelKind::kWinderPosition: return "in/winder/position";
    case ChannelKind::kWinderPayload: return "in/winder/payload";
    case ChannelKind::kCatenaryTransverse: return "in/catenary/" + k + "/transverse";
  }
  return {};
}

std::string alarm_state_path(const alarm::AlarmId& id) { return "alarm/" + id.text(); }

std::string groove_estimate_path(int sheave) {
  return sheave == 0 ? std::string("estimate/groove/drum") : "estimate/groove/sheave-" + std::to_string(sheave);
}

std::string modal_estimate_path(int catenary) { return "estimate/modal/catenary-" + std::to_string(catenary); }

std::string transverse_estimate_path(int catenary) {
  return "estimate/transverse/catenary-" + std::to_string(catenary);
}

std::string prediction_path(int catenary) { return "prediction/catenary-" + std::to_string(catenary); }

std::string collision_prediction_path(int k) {
  return "prediction/collision/catenary-" + std::to_string(k) + "-" + std::to_string(k + 1);
}

std::string Topics::full(std::string_view path) const {
  if (prefix_.empty()) return std::string(path);
  std::string out = prefix_;
  if (out.back() != '/') out += '/';
  out += path;
  return out;
}

std::optional<std::string_view> Topics::path_of(std::string_view topic) const {
  if (prefix_.empty()) return topic;
  const std::size_t n = prefix_.back() == '/' ? prefix_.size() : prefix_.size() + 1;
  if (topic.size() < n || topic.compare(0, prefix_.size(), prefix_) != 0) return std::nullopt;
  if (prefix_.back() != '/' && topic[prefix_.size()] != '/') return std::nullopt;
  return topic.substr(n);
}

std::optional<std::string_view> Topics::command_name(std::string_view topic) const {
  const auto path = path_of(topic);
  if (!path || path->compare(0, kCommandPath.size(), kCommandPath) != 0) return std::nullopt;
  return path->substr(kCommandPath.size());
}

std::string Topics::command_filter() const { return full(std::string(kCommandPath) + "#"); }

}  // namespace catenary::wire
