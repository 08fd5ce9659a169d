// One MQTT message into the ingestor: route by topic, decode, count, store.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "catenary/ingest/ingestor.h"
#include "catenary/wire/payload_decoder.h"
#include "catenary/wire/topic_map.h"

namespace catenary::wire {

struct MessageOutcome {
  bool accepted = false;
  ingest::Rejection reason = ingest::Rejection::kInternalError;  // when refused
  std::string detail;           // when refused: text for a (rate-limited) log line
  const Route* route = nullptr;  // the channel, when the topic is known
  ingest::PushOutcome push;             // when decoded and pushed
};

// The daemon's path for one message: an unknown topic is counted and not decoded; a
// payload the decoder refuses is counted against the channel; a decoded block is pushed
// with receive_time_s as the reference time (live: the clock; replay: the log's `t`).
MessageOutcome ingest_message(const TopicMap& topics, ingest::Ingestor& ingestor, std::string_view topic,
                              std::string_view payload, std::optional<double> receive_time_s,
                              const DecodeOptions& options = {});

}  // namespace catenary::wire
