// Which channel listens on which MQTT topic, and how its raw numbers become values. The
// default topics are the contract's (topics.h: input_path); a site maps its own.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "catenary/ingest/channel.h"
#include "catenary/ingest/ingestor.h"

namespace catenary::wire {

// A site-specific mapping of one channel: another topic and/or a unit conversion
//   value (channel unit) = raw * scale + offset.
struct ChannelOverride {
  ingest::ChannelId channel;
  std::string topic;      // empty: the default topic
  bool topic_absolute = false;  // true: `topic` is the full topic, not relative to the prefix
  double scale = 1;
  double offset = 0;
  bool operator==(const ChannelOverride&) const = default;  // a reload compares them (service/window_inputs.h)
};

// The channels of one hoist. n = rope_count: one head sheave, one equalizer cylinder and one
// catenary per main rope, numbered 1..n as on site.
struct TopicMapConfig {
  std::string prefix;  // e.g. "catenary/yaoqiao/main"; a '/' joins it to relative topics
  int rope_count = 0;
  bool drum = true;
  bool winder_position = true;  // optional inputs: listened to unless switched off
  bool winder_payload = true;
  bool catenary_transverse = true;
  std::vector<ChannelOverride> overrides;
  bool operator==(const TopicMapConfig&) const = default;  // a reload compares them (service/window_inputs.h)
};

// One subscribed topic.
struct Route {
  ingest::ChannelId channel;
  std::string topic;  // full topic
  double scale = 1;
  double offset = 0;
  size_t slot = 0;    // dense channel number 0..count-1, stable for one map
};

class TopicMap {
 public:
  // The map of `config`; nullopt and a message naming the problem when an override names a
  // channel that does not exist, two channels share a topic, or a scale/offset is not finite
  // (or the scale is 0).
  static std::optional<TopicMap> build(const TopicMapConfig& config, std::string* error);

  // The route of a full topic, nullptr when no channel listens on it. One hash look-up,
  // no allocation.
  const Route* find(std::string_view topic) const;
  const Route* find(ingest::ChannelId channel) const;
  // The channels in slot order with their unit conversions: what the Ingestor stores.
  std::vector<ingest::ChannelConversion> conversions() const;

  const std::vector<Route>& routes() const { return routes_; }
  size_t size() const { return routes_.size(); }

 private:
  struct Hash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };
  std::vector<Route> routes_;
  std::unordered_map<std::string, size_t, Hash, std::equal_to<>> by_topic_;
};

}  // namespace catenary::wire
