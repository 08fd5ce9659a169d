// Alarm identities of the external contract (docs/alarms.md): a type and a subject, whose
// retained state the wire format publishes on alarm/<type>/<subject> (wire/topics.h).
#pragma once

#include <compare>
#include <optional>
#include <string>

namespace catenary::alarm {

enum class AlarmType {
  kCollision,   // subject catenary-<k>-<k+1>: adjacent catenaries' amplitudes vs clear spacing
  kAmplitude,   // subject catenary-<k>: maximum midspan amplitude over a limit
  kResonance,   // subject catenary-<k>: a natural frequency near a present excitation harmonic
  kDeflection,  // subject sheave-<k> or drum: groove axial deflection amplitude
  kImbalance,   // subject rope-<k>: tension departs from the mean
  kEqualizer,   // subject cylinder-<k>: piston at an end stop, no longer equalising
  kSensor,      // subject <channel>, e.g. sheave-4-deflection: stale, gapped, stuck, out of range
  kModel,       // subject prediction: predictions stale or failed
  kForecast,    // subject rope-<k>: the history's forecast sees the rope's b reach resonance soon
  kDaemon,      // subject <part>, e.g. commands: the service itself cannot do part of its job
};

// "collision", "amplitude", ... as in topics.
const char* type_name(AlarmType type);
std::optional<AlarmType> parse_type(const std::string& name);

struct AlarmId {
  AlarmType type = AlarmType::kModel;
  std::string subject;

  // "<type>/<subject>", for messages and logs.
  std::string text() const;

  auto operator<=>(const AlarmId&) const = default;
  bool operator==(const AlarmId&) const = default;
};

// Identities with the contract's subjects; k is the site's 1-based number.
AlarmId collision_id(int k);        // catenary-<k>-<k+1>
AlarmId amplitude_id(int k);        // catenary-<k>
AlarmId resonance_id(int k);        // catenary-<k>
AlarmId sheave_deflection_id(int k);  // deflection/sheave-<k>
AlarmId drum_deflection_id();       // deflection/drum
AlarmId imbalance_id(int k);        // rope-<k>
AlarmId equalizer_id(int k);        // cylinder-<k>
AlarmId sensor_id(const std::string& channel);  // e.g. sheave-4-deflection
AlarmId model_id();                 // model/prediction
AlarmId forecast_id(int k);         // forecast/rope-<k>
AlarmId daemon_id(const std::string& part);  // daemon/<part>, e.g. daemon/commands

// Checks that a subject has the contract's form for its type (e.g. collision subjects are
// catenary-<k>-<k+1> with k >= 1; sensor channels are lower-case letters, digits and '-').
// Returns an empty string when valid, else what is wrong.
std::string check_subject(const AlarmId& id);

// Parses "<type>/<subject>" (as in a command topic); nullopt and a reason when malformed.
std::optional<AlarmId> parse_id(const std::string& text, std::string* error);

}  // namespace catenary::alarm
