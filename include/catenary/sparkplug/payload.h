// Sparkplug B payloads as plain structs, and their protobuf encoding (docs/sparkplug.md,
// "Payloads"). The protobuf classes stay inside src/sparkplug: nothing here needs them.
// Pure: no I/O, no clock (every timestamp is given).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace catenary::sparkplug {

// The specification's data type numbers (Sparkplug 3.0 "Data Types"), as on the wire.
enum class DataType : std::uint32_t {
  kUnknown = 0,
  kInt8 = 1, kInt16 = 2, kInt32 = 3, kInt64 = 4,
  kUInt8 = 5, kUInt16 = 6, kUInt32 = 7, kUInt64 = 8,
  kFloat = 9, kDouble = 10, kBoolean = 11, kString = 12, kDateTime = 13, kText = 14,
  kUUID = 15, kDataSet = 16, kBytes = 17, kFile = 18, kTemplate = 19,
  kPropertySet = 20, kPropertySetList = 21,
  kInt8Array = 22, kInt16Array = 23, kInt32Array = 24, kInt64Array = 25,
  kUInt8Array = 26, kUInt16Array = 27, kUInt32Array = 28, kUInt64Array = 29,
  kFloatArray = 30, kDoubleArray = 31, kBooleanArray = 32, kStringArray = 33,
  kDateTimeArray = 34,
};
inline constexpr std::uint32_t kLargestDataType = 34;

// "Int8", ..., "DoubleArray" (the specification's names); "Unknown" for anything else.
const char* datatype_name(DataType type);
bool is_array(DataType type);

using Bytes = std::vector<std::uint8_t>;

// A metric or property value. std::monostate is null (is_null on the wire). Which
// alternative a data type uses:
//   Int8..Int64 -> int64_t; UInt8..UInt64, DateTime -> uint64_t; Float -> float;
//   Double -> double; Boolean -> bool; String, Text, UUID -> string; Bytes, File -> Bytes;
//   Int*Array -> vector<int64_t>; UInt*Array, DateTimeArray -> vector<uint64_t>;
//   FloatArray -> vector<float>; DoubleArray -> vector<double>; BooleanArray ->
//   vector<bool>; StringArray -> vector<string>.
// A metric decoded without a data type (a DATA message, which need not carry one) holds
// its wire value: uint32/uint64 fields as uint64_t, bytes as Bytes; resolve() applies the
// type its birth declared. DataSet and Template values are not read (Opaque).
struct Opaque {
  friend bool operator==(const Opaque&, const Opaque&) = default;
};
using Value = std::variant<std::monostate, bool, std::int64_t, std::uint64_t, float, double,
                           std::string, Bytes, std::vector<std::int64_t>,
                           std::vector<std::uint64_t>, std::vector<float>, std::vector<double>,
                           std::vector<bool>, std::vector<std::string>, Opaque>;

// One property of a metric (PropertySet key and value), e.g. {"engUnit", String, "mm"}.
// Nested property sets are not used by catenaryd and are skipped on decoding.
struct Property {
  std::string key;
  DataType type = DataType::kString;
  Value value;
  friend bool operator==(const Property&, const Property&) = default;
};

struct Metric {
  std::optional<std::string> name;
  std::optional<std::uint64_t> alias;
  std::optional<std::uint64_t> timestamp_ms;  // UTC ms since the epoch
  // Encoding needs it (it chooses the wire field); `send_datatype` false leaves it off the
  // wire, as DATA messages should. Decoded: kUnknown when the message carried none.
  DataType datatype = DataType::kUnknown;
  bool send_datatype = true;
  bool is_historical = false;
  bool is_transient = false;
  Value value;                                 // monostate: null
  std::vector<Property> properties;

  bool is_null() const { return std::holds_alternative<std::monostate>(value); }
  // The property `key`, nullptr when absent.
  const Property* property(std::string_view key) const;
};

struct Payload {
  std::optional<std::uint64_t> timestamp_ms;
  std::optional<std::uint64_t> seq;
  std::vector<Metric> metrics;
  std::optional<std::string> uuid;
};

// The protobuf bytes of `payload`. Every metric's value must fit its data type (see Value);
// a value of another alternative, or a data type catenaryd does not write (DataSet,
// Template, PropertySet), is a programming error reported in `error` (empty result).
std::string encode_payload(const Payload& payload, std::string* error = nullptr);

// The payload in `bytes`, or nullopt with a message naming what is wrong: not a protobuf
// message, a metric's data type outside 0..34 (or a property type that is no property
// type), a value field that does not fit the data type (e.g. DoubleArray bytes that are
// not a multiple of 8), a PropertySet whose keys and values differ in number.
std::optional<Payload> decode_payload(std::string_view bytes, std::string* error);

// Reinterprets a value decoded without a data type (see Value) as `type`; the value
// itself when it already has the alternative of `type`. nullopt and a reason when it cannot
// be one (a string where a Double is declared, array bytes of the wrong length).
std::optional<Value> resolve(const Value& wire_value, DataType type, std::string* error);

// The value as numbers: one for a numeric scalar or Boolean (0/1), all elements of a
// numeric array; nullopt for null, strings, bytes and opaque values.
std::optional<std::vector<double>> numbers(const Value& value);

// Array encodings of the specification ("Array Types"): little-endian packed elements;
// BooleanArray is a 4-byte little-endian count then the bits, most significant bit first
// in each byte; StringArray is NUL-terminated UTF-8 strings.
Bytes pack_array(const Value& array, DataType type, std::string* error);
std::optional<Value> unpack_array(const Bytes& bytes, DataType type, std::string* error);

}  // namespace catenary::sparkplug
