#include "catenary/ingest/channel.h"

namespace catenary::ingest {

bool is_indexed(ChannelKind kind) {
  return kind == ChannelKind::kSheaveDeflection || kind == ChannelKind::kEqualizerPressure ||
         kind == ChannelKind::kCatenaryTransverse;
}

bool is_optional_input(ChannelKind kind) {
  return kind == ChannelKind::kWinderPosition || kind == ChannelKind::kWinderPayload ||
         kind == ChannelKind::kCatenaryTransverse;
}

std::string channel_name(ChannelId c) {
  const std::string k = std::to_string(c.index);
  switch (c.kind) {
    case ChannelKind::kSheaveDeflection: return "sheave-" + k + "-deflection";
    case ChannelKind::kDrumDeflection: return "drum-deflection";
    case ChannelKind::kEqualizerPressure: return "cylinder-" + k + "-pressure";
    case ChannelKind::kWinderSpeed: return "winder-speed";
    case ChannelKind::kWinderPosition: return "winder-position";
    case ChannelKind::kWinderPayload: return "winder-payload";
    case ChannelKind::kCatenaryTransverse: return "catenary-" + k + "-transverse";
  }
  return "unknown";
}

const char* unit_of(ChannelKind kind) {
  switch (kind) {
    case ChannelKind::kSheaveDeflection:
    case ChannelKind::kDrumDeflection:
    case ChannelKind::kCatenaryTransverse: return "mm";
    case ChannelKind::kEqualizerPressure: return "MPa";
    case ChannelKind::kWinderSpeed: return "m/s";
    case ChannelKind::kWinderPosition: return "m";
    case ChannelKind::kWinderPayload: return "kg";
  }
  return "";
}

}  // namespace catenary::ingest
