#include "catenary/wire/message_ingest.h"

namespace catenary::wire {

using ingest::Rejection;
using ingest::Ingestor;
using ingest::channel_name;
using ingest::rejection_name;

MessageOutcome ingest_message(const TopicMap& topics, Ingestor& ingestor, std::string_view topic,
                              std::string_view payload,
                              std::optional<double> receive_time_s, const DecodeOptions& options) {
  MessageOutcome out;
  out.route = topics.find(topic);
  if (!out.route) {
    ingestor.count_unrouted();
    out.reason = Rejection::kUnknownTopic;
    out.detail = "no channel listens on " + std::string(topic);
    return out;
  }
  DecodedPayload decoded = decode_payload(payload, options);
  if (!decoded.ok()) {
    ingestor.count_rejection(out.route->slot, decoded.reason);
    out.reason = decoded.reason;
    out.detail = channel_name(out.route->channel) + ": " + decoded.detail;
    return out;
  }
  out.push = ingestor.push(out.route->slot, *decoded.block, receive_time_s);
  if (!out.push.accepted) {
    out.reason = out.push.reason;
    out.detail = channel_name(out.route->channel) + ": block refused (" + rejection_name(out.push.reason) + ")";
    return out;
  }
  if (decoded.unknown_fields > 0) ingestor.count_unknown_fields(out.route->slot);
  out.accepted = true;
  return out;
}

}  // namespace catenary::wire
