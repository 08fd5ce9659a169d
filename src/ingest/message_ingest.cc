#include "catenary/ingest/message_ingest.h"

namespace catenary::ingest {

MessageOutcome ingest_message(Ingestor& ingestor, std::string_view topic, std::string_view payload,
                              std::optional<double> receive_time_s, const DecodeOptions& options) {
  MessageOutcome out;
  out.route = ingestor.route(topic);
  if (!out.route) {
    out.reason = Rejection::kUnknownTopic;
    out.detail = "no channel listens on " + std::string(topic);
    return out;
  }
  DecodedPayload decoded = decode_payload(payload, options);
  if (!decoded.ok()) {
    ingestor.count_rejection(*out.route, decoded.reason);
    out.reason = decoded.reason;
    out.detail = channel_name(out.route->channel) + ": " + decoded.detail;
    return out;
  }
  out.push = ingestor.push(*out.route, *decoded.block, receive_time_s);
  if (!out.push.accepted) {
    out.reason = out.push.reason;
    out.detail = channel_name(out.route->channel) + ": block refused (" + rejection_name(out.push.reason) + ")";
    return out;
  }
  if (decoded.unknown_fields > 0) ingestor.count_unknown_fields(*out.route);
  out.accepted = true;
  return out;
}

}  // namespace catenary::ingest
