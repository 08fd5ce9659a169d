// The input channels of one hoist (docs/interface.md "Inputs"), their names and units. Their
// topics are the wire format's (catenary/wire/topics.h).
#pragma once

#include <cstddef>
#include <string>

namespace catenary::ingest {

// What a channel measures. Values are kept in the contract's unit of the kind (unit_of):
// mm, MPa, m/s, m, kg; a site gateway using other units is converted by a Route's scale and
// offset before anything is stored.
enum class ChannelKind {
  kSheaveDeflection,    // head sheave k's groove, axial, mm
  kDrumDeflection,      // the drum's grooves, axial, mm (one for all ropes)
  kEqualizerPressure,   // equilibrator cylinder k's oil pressure, MPa
  kWinderSpeed,         // rope speed, m/s, + while the monitored side's conveyance descends
  kWinderPosition,      // conveyance depth below its top stop, m
  kWinderPayload,       // payload mass in the conveyance, kg
  kCatenaryTransverse,  // catenary k's measured midspan transverse displacement, mm
};
inline constexpr size_t kChannelKindCount = 7;

// One channel: a kind and, for the kinds numbered per rope, the site's number k in 1..n
// (0 for the kinds that exist once).
struct ChannelId {
  ChannelKind kind = ChannelKind::kWinderSpeed;
  int index = 0;
  friend bool operator==(const ChannelId&, const ChannelId&) = default;
};

// True for the kinds numbered 1..n (sheave, equalizer, catenary).
bool is_indexed(ChannelKind kind);

// True for the inputs a hoist may not have (position, payload, transverse): their absence is
// not a sensor fault.
bool is_optional_input(ChannelKind kind);

// The channel's name as used in `sensor` alarm subjects and logs: `sheave-4-deflection`,
// `drum-deflection`, `cylinder-2-pressure`, `winder-speed`, `winder-position`,
// `winder-payload`, `catenary-3-transverse`.
std::string channel_name(ChannelId channel);

// The unit values of this kind are stored in: "mm", "MPa", "m/s", "m", "kg".
const char* unit_of(ChannelKind kind);

// Position of a kind in per-kind tables.
inline size_t kind_slot(ChannelKind kind) { return static_cast<size_t>(kind); }

}  // namespace catenary::ingest
