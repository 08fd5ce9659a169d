// All channels of one hoist: per-channel buffers, unit conversion, counters and health. It
// knows channels by slot, not topics: the wire format routes a topic to its slot.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/ingest/channel_buffer.h"
#include "catenary/ingest/health.h"
#include "catenary/ingest/rejection.h"
#include "catenary/ingest/channel.h"

namespace catenary::ingest {

// A channel and how its raw numbers become values in the channel's unit:
//   value = raw * scale + offset.
struct ChannelConversion {
  ChannelId channel;
  double scale = 1;
  double offset = 0;
};

class Ingestor {
 public:
  // One buffer per channel; slot i is channels[i].
  Ingestor(std::vector<ChannelConversion> channels, BufferOptions options);

  // Converts a block in raw units and stores it in the slot's channel. Totals and the
  // channel's counters are updated.
  PushOutcome push(size_t slot, const SampleBlock& raw, std::optional<double> reference_time_s);

  // Counts a refusal found before push (decoder) for the slot's channel and the total.
  void count_rejection(size_t slot, Rejection reason);
  void count_unknown_fields(size_t slot);
  // Counts a message on a topic no channel listens on (refused as kUnknownTopic).
  void count_unrouted();

  size_t size() const { return channels_.size(); }
  const ChannelConversion& channel(size_t slot) const { return channels_[slot]; }
  const ChannelBuffer& buffer(size_t slot) const { return buffers_[slot]; }
  const ChannelBuffer* buffer(ChannelId channel) const;
  // Totals: the sum over all channels plus the messages on unknown topics.
  IngestCounters counters() const;

  // The slot's source said it is gone (a Sparkplug gateway's death certificate): from t_s on
  // the channel is stale at once, whatever its usual interval, until a sample later than
  // t_s arrives. `reason` goes into the health problem's message.
  void mark_source_gone(size_t slot, double t_s, std::string reason);

  // evaluate_health of the slot's buffer, plus the source's death (mark_source_gone).
  ChannelHealth health(size_t slot, const HealthOptions& options, double t_s) const;
  std::vector<ChannelHealth> health(const HealthOptions& options, double t_s) const;

 private:
  std::vector<ChannelConversion> channels_;
  std::vector<ChannelBuffer> buffers_;
  IngestCounters unrouted_;  // messages on unknown topics
  struct SourceGone {
    double t_s = 0;
    std::string reason;
  };
  std::vector<std::optional<SourceGone>> gone_;  // per slot
  SampleBlock scratch_;  // reused for unit conversion
};

}  // namespace catenary::ingest
