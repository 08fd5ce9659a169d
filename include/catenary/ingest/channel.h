// The input channels of one hoist (interface.md "Inputs"), their names, units and topics.
#pragma once

#include <cstddef>
#include <string>

namespace catenary::ingest {

// What a channel measures. Values are kept in the contract's unit of the kind (unit_of):
// mm, MPa, m/s, m, kg; a site gateway using other units is converted by a Route's scale and
// offset before anything is stored.
enum class ChannelKind {
  kSheaveDeflection,    // in/sheave/<k>/deflection, mm
  kDrumDeflection,      // in/drum/deflection, mm (one for all ropes)
  kEqualizerPressure,   // in/equalizer/<k>/pressure, MPa
  kWinderSpeed,         // in/winder/speed, m/s, + while the monitored side descends
  kWinderPosition,      // in/winder/position, m below the top stop
  kWinderPayload,       // in/winder/payload, kg
  kCatenaryTransverse,  // in/catenary/<k>/transverse, mm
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

// The channel's name as used in `sensor` alarm subjects and logs: `sheave-4-deflection`,
// `drum-deflection`, `cylinder-2-pressure`, `winder-speed`, `winder-position`,
// `winder-payload`, `catenary-3-transverse`.
std::string channel_name(ChannelId channel);

// The unit values of this kind are stored in: "mm", "MPa", "m/s", "m", "kg".
const char* unit_of(ChannelKind kind);

// Default topic relative to the prefix, e.g. `in/sheave/4/deflection` (interface.md).
std::string default_topic(ChannelId channel);

// Position of a kind in per-kind tables.
inline size_t kind_slot(ChannelKind kind) { return static_cast<size_t>(kind); }

}  // namespace catenary::ingest
