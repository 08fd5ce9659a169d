// What the pipeline publishes: one message with its kind. QoS, retain and durability follow
// from the kind alone (docs/interface.md, "Outputs"), so an output (the MQTT daemon, replay,
// Sparkplug B, the history, the web page) chooses by kind, never by looking at the topic.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace catenary::wire {

enum class Kind : std::uint8_t {
  kStatus,      // status: the daemon's own online/offline state
  kAlarmState,  // alarm/<type>/<subject>: the retained state of one alarm; "" clears it
  kAlarmEvent,  // event/alarm: one alarm transition, numbered (event_id), durable
  kReply,       // event/command: the answer to one command
  kEstimate,    // estimate/...: the live estimates, superseded by the next
  kPrediction,  // prediction/...: the latest model prediction
  kTrip,        // event/trip: one trip of the winder, when it has ended
  kHistory,     // history/trips: the trip history's document, superseded by the next trip's
};

inline constexpr int kKindCount = 8;

// How a kind is delivered. QoS 0 for what the next message supersedes (nothing piles up in
// memory while the broker is away); QoS 1 for the rest. Durable: written to the outbox on
// disk before it is published, and published again until the broker acknowledges it.
struct Delivery {
  int qos = 0;
  bool retain = false;
  bool durable = false;
};

constexpr Delivery delivery(Kind kind) {
  switch (kind) {
    case Kind::kStatus: return {1, true, false};
    case Kind::kAlarmState: return {1, true, false};
    case Kind::kAlarmEvent: return {1, false, true};
    case Kind::kReply: return {1, false, false};
    case Kind::kEstimate: return {0, false, false};
    case Kind::kPrediction: return {1, true, false};
    case Kind::kTrip: return {1, false, false};
    case Kind::kHistory: return {1, true, false};  // retained: a reader starting late has it
  }
  return {};
}

// "status", "alarm-state", "alarm-event", "reply", "estimate", "prediction", "trip", "history".
constexpr const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::kStatus: return "status";
    case Kind::kAlarmState: return "alarm-state";
    case Kind::kAlarmEvent: return "alarm-event";
    case Kind::kReply: return "reply";
    case Kind::kEstimate: return "estimate";
    case Kind::kPrediction: return "prediction";
    case Kind::kTrip: return "trip";
    case Kind::kHistory: return "history";
  }
  return "unknown";
}

struct OutMessage {
  Kind kind = Kind::kEstimate;
  std::string path;                        // topic below the prefix, e.g. "estimate/tension"
  std::string payload;                     // JSON text as documented in docs/interface.md
  std::optional<std::uint64_t> event_id;   // kAlarmEvent: the transition's id

  int qos() const { return delivery(kind).qos; }
  bool retain() const { return delivery(kind).retain; }
  bool durable() const { return delivery(kind).durable; }
};

}  // namespace catenary::wire
