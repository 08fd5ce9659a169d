// MQTT topic names and filters, checked and matched by the rules the broker applies
// (MQTT 5 section 4.7), so that a tool can refuse a bad --topic before it connects.
#pragma once

#include <string_view>

namespace catenary::mqtt {

// A subscription filter: not empty, valid UTF-8 of at most 65535 bytes, '+' and '#' each
// filling a whole level, '#' only as the last level ("a/+/c", "a/#", "#").
bool is_valid_topic_filter(std::string_view filter);

// A topic to publish to: not empty, valid UTF-8 of at most 65535 bytes, no '+' or '#'.
bool is_valid_topic_name(std::string_view topic);

// True when `topic` (a topic name) matches `filter`; false when either is invalid. As on the
// broker, a filter starting with a wildcard does not match a topic starting with '$'.
bool topic_matches(std::string_view filter, std::string_view topic);

}  // namespace catenary::mqtt
