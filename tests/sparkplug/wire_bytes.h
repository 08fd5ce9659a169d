// Protobuf bytes written by hand in the tests (independent of libprotobuf), to build
// payloads the encoder would never write: unknown data types, wrong value fields, torn bytes.
#pragma once

#include <cstdint>
#include <string>

namespace catenary::sparkplug::testing {

inline std::string varint(std::uint64_t v) {
  std::string out;
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
  return out;
}
// Field `field` with wire type varint (0) or length-delimited (2).
inline std::string field_varint(int field, std::uint64_t v) { return varint(std::uint64_t(field) << 3) + varint(v); }
inline std::string field_bytes(int field, const std::string& bytes) {
  return varint((std::uint64_t(field) << 3) | 2) + varint(bytes.size()) + bytes;
}
// Payload.metrics (field 2) holding the metric's fields.
inline std::string metric_field(const std::string& metric) { return field_bytes(2, metric); }

}  // namespace catenary::sparkplug::testing
