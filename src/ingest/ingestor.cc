#include "catenary/ingest/ingestor.h"

namespace catenary::ingest {

Ingestor::Ingestor(TopicMap topics, BufferOptions options)
    : topics_(std::move(topics)), buffers_(topics_.size(), ChannelBuffer(options)) {}

const Route* Ingestor::route(std::string_view topic) {
  const Route* r = topics_.find(topic);
  if (!r) {
    ++unrouted_.messages;
    ++unrouted_[Rejection::kUnknownTopic];
  }
  return r;
}

PushOutcome Ingestor::push(const Route& route, const SampleBlock& raw,
                           std::optional<double> reference_time_s) {
  ChannelBuffer& buffer = buffers_[route.slot];
  if (route.scale == 1 && route.offset == 0) return buffer.push(raw, reference_time_s);
  scratch_.t0_s = raw.t0_s;
  scratch_.dt_s = raw.dt_s;
  scratch_.seq = raw.seq;
  scratch_.values.resize(raw.values.size());
  for (size_t i = 0; i < raw.values.size(); ++i) {
    // A missing sample stays missing; an overflow of the conversion is refused as non-finite.
    scratch_.values[i] = raw.values[i] ? std::optional<double>(*raw.values[i] * route.scale + route.offset)
                                       : std::nullopt;
  }
  return buffer.push(scratch_, reference_time_s);
}

void Ingestor::count_rejection(const Route& route, Rejection reason) {
  buffers_[route.slot].count_rejection(reason);
}

void Ingestor::count_unknown_fields(const Route& route) { buffers_[route.slot].count_unknown_fields(); }

const ChannelBuffer* Ingestor::buffer(ChannelId channel) const {
  const Route* r = topics_.find(channel);
  return r ? &buffers_[r->slot] : nullptr;
}

IngestCounters Ingestor::counters() const {
  IngestCounters total = unrouted_;
  for (const ChannelBuffer& b : buffers_) total += b.counters();
  return total;
}

ChannelHealth Ingestor::health(size_t slot, const HealthOptions& options, double t_s) const {
  const ChannelId channel = topics_.routes()[slot].channel;
  return evaluate_health(buffers_[slot], channel, options.of(channel.kind), t_s);
}

std::vector<ChannelHealth> Ingestor::health(const HealthOptions& options, double t_s) const {
  std::vector<ChannelHealth> out;
  out.reserve(buffers_.size());
  for (size_t slot = 0; slot < buffers_.size(); ++slot) out.push_back(health(slot, options, t_s));
  return out;
}

}  // namespace catenary::ingest
