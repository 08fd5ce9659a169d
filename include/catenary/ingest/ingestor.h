// All channels of one hoist: topic routing, per-channel buffers, counters and health.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "catenary/ingest/channel_buffer.h"
#include "catenary/ingest/health.h"
#include "catenary/ingest/rejection.h"
#include "catenary/ingest/topic_map.h"

namespace catenary::ingest {

class Ingestor {
 public:
  Ingestor(TopicMap topics, BufferOptions options);

  // The route of a topic, nullptr when unknown; an unknown topic is counted (a message
  // refused as kUnknownTopic), not an error. Call once per message.
  const Route* route(std::string_view topic);

  // Converts a block in raw units (value = raw * scale + offset) and stores it in the
  // route's channel. Totals and the channel's counters are updated.
  PushOutcome push(const Route& route, const SampleBlock& raw, std::optional<double> reference_time_s);

  // Counts a refusal found before push (decoder) for the route's channel and the total.
  void count_rejection(const Route& route, Rejection reason);
  void count_unknown_fields(const Route& route);

  const TopicMap& topics() const { return topics_; }
  const ChannelBuffer& buffer(size_t slot) const { return buffers_[slot]; }
  const ChannelBuffer* buffer(ChannelId channel) const;
  // Totals: the sum over all channels plus the messages on unknown topics.
  IngestCounters counters() const;

  ChannelHealth health(size_t slot, const HealthOptions& options, double t_s) const;
  std::vector<ChannelHealth> health(const HealthOptions& options, double t_s) const;

 private:
  TopicMap topics_;
  std::vector<ChannelBuffer> buffers_;
  IngestCounters unrouted_;  // messages on unknown topics
  SampleBlock scratch_;  // reused for unit conversion
};

}  // namespace catenary::ingest
