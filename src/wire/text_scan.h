// Cheap checks of JSON text before it reaches the (recursive) parser. Private to
// the wire format.
#pragma once

#include <string_view>

namespace catenary::wire::detail {

enum class ScanResult { kOk, kEmpty, kInvalidUtf8, kTooDeep };

// One linear pass: UTF-8 well-formedness (RFC 3629: no overlongs, no surrogates, nothing
// above U+10FFFF), nesting depth of [ and { outside strings against max_depth, and
// whether there is anything but white space. The first problem found is returned.
ScanResult prescan_json(std::string_view text, int max_depth);

// True when `text` is well-formed UTF-8.
bool valid_utf8(std::string_view text);

}  // namespace catenary::wire::detail
