#include "catenary/ingest/ingestor.h"

namespace catenary::ingest {

Ingestor::Ingestor(std::vector<ChannelConversion> channels, BufferOptions options)
    : channels_(std::move(channels)), buffers_(channels_.size(), ChannelBuffer(options)), gone_(channels_.size()) {}

void Ingestor::count_unrouted() {
  ++unrouted_.messages;
  ++unrouted_[Rejection::kUnknownTopic];
}

PushOutcome Ingestor::push(size_t slot, const SampleBlock& raw, std::optional<double> reference_time_s) {
  ChannelBuffer& buffer = buffers_[slot];
  const ChannelConversion& route = channels_[slot];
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

void Ingestor::count_rejection(size_t slot, Rejection reason) { buffers_[slot].count_rejection(reason); }

void Ingestor::count_unknown_fields(size_t slot) { buffers_[slot].count_unknown_fields(); }

const ChannelBuffer* Ingestor::buffer(ChannelId channel) const {
  for (size_t slot = 0; slot < channels_.size(); ++slot)
    if (channels_[slot].channel == channel) return &buffers_[slot];
  return nullptr;
}

IngestCounters Ingestor::counters() const {
  IngestCounters total = unrouted_;
  for (const ChannelBuffer& b : buffers_) total += b.counters();
  return total;
}

void Ingestor::mark_source_gone(size_t slot, double t_s, std::string reason) {
  gone_[slot] = SourceGone{t_s, std::move(reason)};
}

ChannelHealth Ingestor::health(size_t slot, const HealthOptions& options, double t_s) const {
  const ChannelId channel = channels_[slot].channel;
  ChannelHealth h = evaluate_health(buffers_[slot], channel, options.of(channel.kind), t_s);
  const auto& gone = gone_[slot];
  const auto latest = buffers_[slot].latest_time_s();
  if (gone && t_s >= gone->t_s && !(latest && *latest > gone->t_s) && !h.has(HealthProblemKind::kStale) &&
      !h.has(HealthProblemKind::kNeverReceived)) {
    // Stale at once: the age since the death, against a limit of 0 s.
    h.problems.push_back({HealthProblemKind::kStale, h.name + ": " + gone->reason, t_s - gone->t_s, 0, "s"});
    h.valid = false;
  }
  return h;
}

std::vector<ChannelHealth> Ingestor::health(const HealthOptions& options, double t_s) const {
  std::vector<ChannelHealth> out;
  out.reserve(buffers_.size());
  for (size_t slot = 0; slot < buffers_.size(); ++slot) out.push_back(health(slot, options, t_s));
  return out;
}

}  // namespace catenary::ingest
