#include "catenary/wire/topic_map.h"

#include <cmath>

#include "catenary/wire/topics.h"

namespace catenary::wire {

using ingest::ChannelId;
using ingest::ChannelKind;
using ingest::channel_name;

namespace {

std::string join(const std::string& prefix, const std::string& relative) {
  if (prefix.empty()) return relative;
  return prefix.back() == '/' ? prefix + relative : prefix + "/" + relative;
}

// The channels the configuration declares, in a fixed order (slot order).
std::vector<ChannelId> declared_channels(const TopicMapConfig& c) {
  std::vector<ChannelId> out;
  for (int k = 1; k <= c.rope_count; ++k) out.push_back({ChannelKind::kSheaveDeflection, k});
  if (c.drum) out.push_back({ChannelKind::kDrumDeflection, 0});
  for (int k = 1; k <= c.rope_count; ++k) out.push_back({ChannelKind::kEqualizerPressure, k});
  out.push_back({ChannelKind::kWinderSpeed, 0});
  if (c.winder_position) out.push_back({ChannelKind::kWinderPosition, 0});
  if (c.winder_payload) out.push_back({ChannelKind::kWinderPayload, 0});
  if (c.catenary_transverse)
    for (int k = 1; k <= c.rope_count; ++k) out.push_back({ChannelKind::kCatenaryTransverse, k});
  return out;
}

}  // namespace

std::optional<TopicMap> TopicMap::build(const TopicMapConfig& config, std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<TopicMap> {
    if (error) *error = what;
    return std::nullopt;
  };
  if (config.rope_count < 1 || config.rope_count > 64)
    return fail("rope_count: expected an integer in [1, 64], found " + std::to_string(config.rope_count));

  TopicMap map;
  for (const ChannelId& c : declared_channels(config)) {
    Route r;
    r.channel = c;
    r.topic = join(config.prefix, input_path(c));
    r.slot = map.routes_.size();
    map.routes_.push_back(std::move(r));
  }
  for (const ChannelOverride& o : config.overrides) {
    const std::string name = channel_name(o.channel);
    Route* route = nullptr;
    for (Route& r : map.routes_)
      if (r.channel == o.channel) route = &r;
    if (!route) return fail("override for " + name + ": no such channel on this hoist");
    if (!std::isfinite(o.scale) || o.scale == 0)
      return fail("override for " + name + ": scale must be a finite non-zero number");
    if (!std::isfinite(o.offset)) return fail("override for " + name + ": offset must be finite");
    if (!o.topic.empty()) route->topic = o.topic_absolute ? o.topic : join(config.prefix, o.topic);
    route->scale = o.scale;
    route->offset = o.offset;
  }
  for (const Route& r : map.routes_) {
    if (r.topic.empty()) return fail(channel_name(r.channel) + ": empty topic");
    const auto [it, inserted] = map.by_topic_.emplace(r.topic, r.slot);
    if (!inserted)
      return fail("topic " + r.topic + " is used by both " +
                  channel_name(map.routes_[it->second].channel) + " and " + channel_name(r.channel));
  }
  return map;
}

const Route* TopicMap::find(std::string_view topic) const {
  const auto it = by_topic_.find(topic);
  return it == by_topic_.end() ? nullptr : &routes_[it->second];
}

const Route* TopicMap::find(ChannelId channel) const {
  for (const Route& r : routes_)
    if (r.channel == channel) return &r;
  return nullptr;
}

std::vector<ingest::ChannelConversion> TopicMap::conversions() const {
  std::vector<ingest::ChannelConversion> out;
  out.reserve(routes_.size());
  for (const Route& r : routes_) out.push_back({r.channel, r.scale, r.offset});
  return out;
}

}  // namespace catenary::wire
