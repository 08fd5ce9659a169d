#include "catenary/sparkplug/payload.h"

#include <cstring>
#include <limits>
#include <type_traits>

#include "payload.pb.h"

namespace catenary::sparkplug {

namespace {

using PbPayload = wire::Payload;
using PbMetric = wire::Payload::Metric;
using PbProperty = wire::Payload::PropertyValue;

constexpr const char* kNames[] = {
    "Unknown", "Int8", "Int16", "Int32", "Int64", "UInt8", "UInt16", "UInt32", "UInt64",
    "Float", "Double", "Boolean", "String", "DateTime", "Text", "UUID", "DataSet", "Bytes",
    "File", "Template", "PropertySet", "PropertySetList", "Int8Array", "Int16Array",
    "Int32Array", "Int64Array", "UInt8Array", "UInt16Array", "UInt32Array", "UInt64Array",
    "FloatArray", "DoubleArray", "BooleanArray", "StringArray", "DateTimeArray"};

void set_error(std::string* error, std::string text) {
  if (error) *error = std::move(text);
}

// Element size in bytes of the fixed-size array types; 0 for the others.
size_t element_size(DataType t) {
  switch (t) {
    case DataType::kInt8Array: case DataType::kUInt8Array: return 1;
    case DataType::kInt16Array: case DataType::kUInt16Array: return 2;
    case DataType::kInt32Array: case DataType::kUInt32Array: case DataType::kFloatArray: return 4;
    case DataType::kInt64Array: case DataType::kUInt64Array: case DataType::kDoubleArray:
    case DataType::kDateTimeArray: return 8;
    default: return 0;
  }
}

bool signed_array(DataType t) {
  return t == DataType::kInt8Array || t == DataType::kInt16Array || t == DataType::kInt32Array ||
         t == DataType::kInt64Array;
}

// Little-endian bytes of the low `n` bytes of `bits`, and back (independent of the host's
// byte order).
void put_le(Bytes& out, std::uint64_t bits, size_t n) {
  for (size_t i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}
std::uint64_t get_le(const std::uint8_t* p, size_t n) {
  std::uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= std::uint64_t(p[i]) << (8 * i);
  return v;
}
// Sign extension of the low `n` bytes.
std::int64_t sign_extend(std::uint64_t bits, size_t n) {
  if (n >= 8) return static_cast<std::int64_t>(bits);
  const std::uint64_t sign = std::uint64_t(1) << (8 * n - 1);
  const std::uint64_t mask = (std::uint64_t(1) << (8 * n)) - 1;
  bits &= mask;
  return static_cast<std::int64_t>((bits ^ sign) - sign);
}

template <class To, class From>
To bit_cast_value(From from) {
  static_assert(sizeof(To) == sizeof(From));
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

// Range of the integer scalar types.
bool int_fits(DataType t, std::int64_t v) {
  switch (t) {
    case DataType::kInt8: return v >= -128 && v <= 127;
    case DataType::kInt16: return v >= -32768 && v <= 32767;
    case DataType::kInt32: return v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max();
    default: return true;
  }
}
bool uint_fits(DataType t, std::uint64_t v) {
  switch (t) {
    case DataType::kUInt8: return v <= 0xff;
    case DataType::kUInt16: return v <= 0xffff;
    case DataType::kUInt32: return v <= 0xffffffffu;
    default: return true;
  }
}

const char* alternative_name(const Value& v) {
  constexpr const char* names[] = {"null", "bool", "int64", "uint64", "float", "double", "string",
                                   "bytes", "int64 array", "uint64 array", "float array",
                                   "double array", "bool array", "string array", "opaque"};
  return names[v.index()];
}

std::string wrong_value(DataType t, const Value& v) {
  return std::string("a ") + datatype_name(t) + " cannot hold a " + alternative_name(v) + " value";
}

// ---- encoding ----

// Writes the value of a metric or property (both have the same oneof fields for the scalar
// types). Returns "" or what is wrong.
template <class Pb>
std::string set_scalar(Pb& pb, DataType t, const Value& v) {
  switch (t) {
    case DataType::kInt8: case DataType::kInt16: case DataType::kInt32: {
      const auto* x = std::get_if<std::int64_t>(&v);
      if (!x) return wrong_value(t, v);
      if (!int_fits(t, *x)) return std::to_string(*x) + " is outside the range of " + datatype_name(t);
      // uint32 on the wire: the two's complement bits of the 32-bit value.
      pb.set_int_value(static_cast<std::uint32_t>(static_cast<std::int32_t>(*x)));
      return "";
    }
    case DataType::kUInt8: case DataType::kUInt16: case DataType::kUInt32: {
      const auto* x = std::get_if<std::uint64_t>(&v);
      if (!x) return wrong_value(t, v);
      if (!uint_fits(t, *x)) return std::to_string(*x) + " is outside the range of " + datatype_name(t);
      pb.set_int_value(static_cast<std::uint32_t>(*x));
      return "";
    }
    case DataType::kInt64: {
      const auto* x = std::get_if<std::int64_t>(&v);
      if (!x) return wrong_value(t, v);
      pb.set_long_value(static_cast<std::uint64_t>(*x));
      return "";
    }
    case DataType::kUInt64: case DataType::kDateTime: {
      const auto* x = std::get_if<std::uint64_t>(&v);
      if (!x) return wrong_value(t, v);
      pb.set_long_value(*x);
      return "";
    }
    case DataType::kFloat: {
      const auto* x = std::get_if<float>(&v);
      if (!x) return wrong_value(t, v);
      pb.set_float_value(*x);
      return "";
    }
    case DataType::kDouble: {
      const auto* x = std::get_if<double>(&v);
      if (!x) return wrong_value(t, v);
      pb.set_double_value(*x);
      return "";
    }
    case DataType::kBoolean: {
      const auto* x = std::get_if<bool>(&v);
      if (!x) return wrong_value(t, v);
      pb.set_boolean_value(*x);
      return "";
    }
    case DataType::kString: case DataType::kText: case DataType::kUUID: {
      const auto* x = std::get_if<std::string>(&v);
      if (!x) return wrong_value(t, v);
      pb.set_string_value(*x);
      return "";
    }
    default: return std::string("catenaryd does not write ") + datatype_name(t) + " values here";
  }
}

std::string set_metric_value(PbMetric& pb, DataType t, const Value& v) {
  if (t == DataType::kBytes || t == DataType::kFile) {
    const auto* x = std::get_if<Bytes>(&v);
    if (!x) return wrong_value(t, v);
    pb.set_bytes_value(std::string(x->begin(), x->end()));
    return "";
  }
  if (is_array(t)) {
    std::string error;
    const Bytes b = pack_array(v, t, &error);
    if (!error.empty()) return error;
    pb.set_bytes_value(std::string(b.begin(), b.end()));
    return "";
  }
  return set_scalar(pb, t, v);
}

// ---- decoding ----

// The wire value of a metric or property as it is, without a data type.
template <class Pb>
Value wire_value(const Pb& pb) {
  switch (pb.value_case()) {
    case Pb::kIntValue: return std::uint64_t(pb.int_value());
    case Pb::kLongValue: return std::uint64_t(pb.long_value());
    case Pb::kFloatValue: return pb.float_value();
    case Pb::kDoubleValue: return pb.double_value();
    case Pb::kBooleanValue: return pb.boolean_value();
    case Pb::kStringValue: return pb.string_value();
    default: break;
  }
  return std::monostate{};
}

Value metric_wire_value(const PbMetric& pb) {
  switch (pb.value_case()) {
    case PbMetric::kBytesValue: return Bytes(pb.bytes_value().begin(), pb.bytes_value().end());
    case PbMetric::kDatasetValue: case PbMetric::kTemplateValue: return Opaque{};
    default: return wire_value(pb);
  }
}

std::string property_value(const PbProperty& pb, Property& out, const std::string& where) {
  const std::uint32_t type = pb.type();
  if (!pb.has_type()) return where + ": no type";
  const auto t = static_cast<DataType>(type);
  const bool basic = type >= 1 && type <= 15 && t != DataType::kDataSet;
  const bool nested = t == DataType::kPropertySet || t == DataType::kPropertySetList;
  if (!basic && !nested) return where + ": type " + std::to_string(type) + " is no property type";
  out.type = t;
  if (pb.is_null()) {
    out.value = std::monostate{};
    return "";
  }
  if (nested) {
    out.value = Opaque{};
    return "";
  }
  std::string error;
  auto v = resolve(wire_value(pb), t, &error);
  if (!v) return where + ": " + error;
  out.value = std::move(*v);
  return "";
}

}  // namespace

const char* datatype_name(DataType type) {
  const auto i = static_cast<std::uint32_t>(type);
  return i <= kLargestDataType ? kNames[i] : "Unknown";
}

bool is_array(DataType type) {
  const auto i = static_cast<std::uint32_t>(type);
  return i >= 22 && i <= kLargestDataType;
}

const Property* Metric::property(std::string_view key) const {
  for (const Property& p : properties)
    if (p.key == key) return &p;
  return nullptr;
}

Bytes pack_array(const Value& array, DataType t, std::string* error) {
  Bytes out;
  const size_t n = element_size(t);
  auto fail = [&](std::string why) {
    set_error(error, std::move(why));
    return Bytes{};
  };
  if (n && signed_array(t)) {
    const auto* v = std::get_if<std::vector<std::int64_t>>(&array);
    if (!v) return fail(wrong_value(t, array));
    const DataType scalar = t == DataType::kInt8Array ? DataType::kInt8
                            : t == DataType::kInt16Array ? DataType::kInt16
                            : t == DataType::kInt32Array ? DataType::kInt32 : DataType::kInt64;
    for (std::int64_t x : *v) {
      if (!int_fits(scalar, x)) return fail(std::to_string(x) + " is outside the range of " + datatype_name(t));
      put_le(out, static_cast<std::uint64_t>(x), n);
    }
    return out;
  }
  if (t == DataType::kFloatArray) {
    const auto* v = std::get_if<std::vector<float>>(&array);
    if (!v) return fail(wrong_value(t, array));
    for (float x : *v) put_le(out, bit_cast_value<std::uint32_t>(x), 4);
    return out;
  }
  if (t == DataType::kDoubleArray) {
    const auto* v = std::get_if<std::vector<double>>(&array);
    if (!v) return fail(wrong_value(t, array));
    for (double x : *v) put_le(out, bit_cast_value<std::uint64_t>(x), 8);
    return out;
  }
  if (n) {  // unsigned and DateTime
    const auto* v = std::get_if<std::vector<std::uint64_t>>(&array);
    if (!v) return fail(wrong_value(t, array));
    for (std::uint64_t x : *v) {
      if (n < 8 && x >> (8 * n)) return fail(std::to_string(x) + " is outside the range of " + datatype_name(t));
      put_le(out, x, n);
    }
    return out;
  }
  if (t == DataType::kBooleanArray) {
    const auto* v = std::get_if<std::vector<bool>>(&array);
    if (!v) return fail(wrong_value(t, array));
    put_le(out, v->size(), 4);
    for (size_t i = 0; i < v->size(); i += 8) {
      std::uint8_t byte = 0;
      for (size_t b = 0; b < 8 && i + b < v->size(); ++b)
        if ((*v)[i + b]) byte = static_cast<std::uint8_t>(byte | (0x80u >> b));
      out.push_back(byte);
    }
    return out;
  }
  if (t == DataType::kStringArray) {
    const auto* v = std::get_if<std::vector<std::string>>(&array);
    if (!v) return fail(wrong_value(t, array));
    for (const std::string& s : *v) {
      if (s.find('\0') != std::string::npos) return fail("a StringArray element cannot contain NUL");
      out.insert(out.end(), s.begin(), s.end());
      out.push_back(0);
    }
    return out;
  }
  return fail(std::string(datatype_name(t)) + " is not an array type");
}

std::optional<Value> unpack_array(const Bytes& bytes, DataType t, std::string* error) {
  const size_t n = element_size(t);
  if (n) {
    if (bytes.size() % n != 0) {
      set_error(error, std::string(datatype_name(t)) + " of " + std::to_string(bytes.size()) +
                           " bytes: not a multiple of " + std::to_string(n));
      return std::nullopt;
    }
    const size_t count = bytes.size() / n;
    const std::uint8_t* p = bytes.data();
    if (signed_array(t)) {
      std::vector<std::int64_t> v(count);
      for (size_t i = 0; i < count; ++i) v[i] = sign_extend(get_le(p + i * n, n), n);
      return Value(std::move(v));
    }
    if (t == DataType::kFloatArray) {
      std::vector<float> v(count);
      for (size_t i = 0; i < count; ++i)
        v[i] = bit_cast_value<float>(static_cast<std::uint32_t>(get_le(p + i * 4, 4)));
      return Value(std::move(v));
    }
    if (t == DataType::kDoubleArray) {
      std::vector<double> v(count);
      for (size_t i = 0; i < count; ++i) v[i] = bit_cast_value<double>(get_le(p + i * 8, 8));
      return Value(std::move(v));
    }
    std::vector<std::uint64_t> v(count);
    for (size_t i = 0; i < count; ++i) v[i] = get_le(p + i * n, n);
    return Value(std::move(v));
  }
  if (t == DataType::kBooleanArray) {
    if (bytes.size() < 4) {
      set_error(error, "BooleanArray of " + std::to_string(bytes.size()) + " bytes: no 4-byte count");
      return std::nullopt;
    }
    const std::uint64_t count = get_le(bytes.data(), 4);
    if ((count + 7) / 8 != bytes.size() - 4) {
      set_error(error, "BooleanArray says " + std::to_string(count) + " values but has " +
                           std::to_string(bytes.size() - 4) + " bytes of bits");
      return std::nullopt;
    }
    std::vector<bool> v(count);
    for (size_t i = 0; i < count; ++i) v[i] = (bytes[4 + i / 8] & (0x80u >> (i % 8))) != 0;
    return Value(std::move(v));
  }
  if (t == DataType::kStringArray) {
    if (!bytes.empty() && bytes.back() != 0) {
      set_error(error, "StringArray does not end in NUL");
      return std::nullopt;
    }
    std::vector<std::string> v;
    std::string current;
    for (std::uint8_t b : bytes) {
      if (b == 0) v.push_back(std::move(current)), current.clear();
      else current.push_back(static_cast<char>(b));
    }
    return Value(std::move(v));
  }
  set_error(error, std::string(datatype_name(t)) + " is not an array type");
  return std::nullopt;
}

std::optional<Value> resolve(const Value& v, DataType t, std::string* error) {
  if (std::holds_alternative<std::monostate>(v)) return v;
  auto fail = [&]() -> std::optional<Value> {
    set_error(error, wrong_value(t, v));
    return std::nullopt;
  };
  const auto* u = std::get_if<std::uint64_t>(&v);  // an int_value or long_value as sent
  switch (t) {
    case DataType::kInt8: case DataType::kInt16: case DataType::kInt32: {
      if (const auto* i = std::get_if<std::int64_t>(&v)) return int_fits(t, *i) ? std::optional<Value>(v) : fail();
      if (!u) return fail();
      // Two's complement in 32 bits (int_value); a long_value sent for these is the 64-bit one.
      const std::int64_t x = *u <= 0xffffffffu ? sign_extend(*u, 4) : static_cast<std::int64_t>(*u);
      if (!int_fits(t, x)) {
        set_error(error, std::to_string(x) + " is outside the range of " + std::string(datatype_name(t)));
        return std::nullopt;
      }
      return Value(x);
    }
    case DataType::kInt64:
      if (std::holds_alternative<std::int64_t>(v)) return v;
      if (!u) return fail();
      return Value(static_cast<std::int64_t>(*u));
    case DataType::kUInt8: case DataType::kUInt16: case DataType::kUInt32:
    case DataType::kUInt64: case DataType::kDateTime:
      if (!u) return fail();
      if (!uint_fits(t, *u)) {
        set_error(error, std::to_string(*u) + " is outside the range of " + std::string(datatype_name(t)));
        return std::nullopt;
      }
      return v;
    case DataType::kFloat:
      return std::holds_alternative<float>(v) ? std::optional<Value>(v) : fail();
    case DataType::kDouble:
      if (std::holds_alternative<double>(v)) return v;
      if (const auto* f = std::get_if<float>(&v)) return Value(double(*f));  // widened
      return fail();
    case DataType::kBoolean:
      return std::holds_alternative<bool>(v) ? std::optional<Value>(v) : fail();
    case DataType::kString: case DataType::kText: case DataType::kUUID:
      return std::holds_alternative<std::string>(v) ? std::optional<Value>(v) : fail();
    case DataType::kBytes: case DataType::kFile:
      return std::holds_alternative<Bytes>(v) ? std::optional<Value>(v) : fail();
    case DataType::kDataSet: case DataType::kTemplate:
      return Value(Opaque{});
    default:
      break;
  }
  if (is_array(t)) {
    if (const auto* b = std::get_if<Bytes>(&v)) return unpack_array(*b, t, error);
    // Already unpacked: the alternative must be the array's.
    std::string why;
    pack_array(v, t, &why);
    if (why.empty()) return v;
    return fail();
  }
  set_error(error, std::string("data type ") + std::to_string(static_cast<std::uint32_t>(t)) +
                       " is not a metric data type");
  return std::nullopt;
}

std::optional<std::vector<double>> numbers(const Value& value) {
  return std::visit(
      [](const auto& x) -> std::optional<std::vector<double>> {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) return std::vector<double>{x ? 1.0 : 0.0};
        else if constexpr (std::is_same_v<T, std::int64_t> || std::is_same_v<T, std::uint64_t> ||
                           std::is_same_v<T, float> || std::is_same_v<T, double>)
          return std::vector<double>{static_cast<double>(x)};
        else if constexpr (std::is_same_v<T, std::vector<std::int64_t>> ||
                           std::is_same_v<T, std::vector<std::uint64_t>> ||
                           std::is_same_v<T, std::vector<float>> || std::is_same_v<T, std::vector<double>>) {
          std::vector<double> out;
          out.reserve(x.size());
          for (auto e : x) out.push_back(static_cast<double>(e));
          return out;
        } else if constexpr (std::is_same_v<T, std::vector<bool>>) {
          std::vector<double> out;
          for (bool e : x) out.push_back(e ? 1.0 : 0.0);
          return out;
        } else {
          return std::nullopt;
        }
      },
      value);
}

std::string encode_payload(const Payload& payload, std::string* error) {
  PbPayload pb;
  if (payload.timestamp_ms) pb.set_timestamp(*payload.timestamp_ms);
  if (payload.seq) pb.set_seq(*payload.seq);
  if (payload.uuid) pb.set_uuid(*payload.uuid);
  for (size_t i = 0; i < payload.metrics.size(); ++i) {
    const Metric& m = payload.metrics[i];
    PbMetric& out = *pb.add_metrics();
    auto where = [&] {
      return "metric " + std::to_string(i) + (m.name ? " (\"" + *m.name + "\")" : "");
    };
    if (m.name) out.set_name(*m.name);
    if (m.alias) out.set_alias(*m.alias);
    if (m.timestamp_ms) out.set_timestamp(*m.timestamp_ms);
    if (m.send_datatype) out.set_datatype(static_cast<std::uint32_t>(m.datatype));
    if (m.is_historical) out.set_is_historical(true);
    if (m.is_transient) out.set_is_transient(true);
    if (m.is_null()) {
      out.set_is_null(true);
    } else if (std::string why = set_metric_value(out, m.datatype, m.value); !why.empty()) {
      set_error(error, where() + ": " + why);
      return {};
    }
    if (!m.properties.empty()) {
      auto& set = *out.mutable_properties();
      for (const Property& p : m.properties) {
        set.add_keys(p.key);
        PbProperty& v = *set.add_values();
        v.set_type(static_cast<std::uint32_t>(p.type));
        if (std::holds_alternative<std::monostate>(p.value)) {
          v.set_is_null(true);
        } else if (std::string why = set_scalar(v, p.type, p.value); !why.empty()) {
          set_error(error, where() + ", property \"" + p.key + "\": " + why);
          return {};
        }
      }
    }
  }
  std::string bytes;
  if (!pb.SerializeToString(&bytes)) {
    set_error(error, "the payload could not be serialised");
    return {};
  }
  if (error) error->clear();
  return bytes;
}

std::optional<Payload> decode_payload(std::string_view bytes, std::string* error) {
  PbPayload pb;
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()) ||
      !pb.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    set_error(error, "not a Sparkplug B payload (the " + std::to_string(bytes.size()) +
                         " bytes are no valid protobuf message)");
    return std::nullopt;
  }
  Payload out;
  if (pb.has_timestamp()) out.timestamp_ms = pb.timestamp();
  if (pb.has_seq()) out.seq = pb.seq();
  if (pb.has_uuid()) out.uuid = pb.uuid();
  out.metrics.reserve(static_cast<size_t>(pb.metrics_size()));
  for (int i = 0; i < pb.metrics_size(); ++i) {
    const PbMetric& in = pb.metrics(i);
    Metric m;
    if (in.has_name()) m.name = in.name();
    if (in.has_alias()) m.alias = in.alias();
    if (in.has_timestamp()) m.timestamp_ms = in.timestamp();
    m.is_historical = in.is_historical();
    m.is_transient = in.is_transient();
    const std::string where = "metric " + std::to_string(i) + (m.name ? " (\"" + *m.name + "\")" : "");
    if (in.has_datatype()) {
      const std::uint32_t type = in.datatype();
      if (type > kLargestDataType) {
        set_error(error, where + ": unknown datatype " + std::to_string(type) + " (known: 0..34)");
        return std::nullopt;
      }
      m.datatype = static_cast<DataType>(type);
    }
    m.send_datatype = in.has_datatype();
    if (!in.is_null()) {
      const Value wire = metric_wire_value(in);
      if (m.datatype == DataType::kUnknown) {
        m.value = wire;
      } else {
        std::string why;
        auto v = resolve(wire, m.datatype, &why);
        if (!v) {
          set_error(error, where + ": " + why);
          return std::nullopt;
        }
        m.value = std::move(*v);
      }
    }
    if (in.has_properties()) {
      const auto& set = in.properties();
      if (set.keys_size() != set.values_size()) {
        set_error(error, where + ": PropertySet with " + std::to_string(set.keys_size()) + " keys but " +
                             std::to_string(set.values_size()) + " values");
        return std::nullopt;
      }
      for (int k = 0; k < set.keys_size(); ++k) {
        Property p;
        p.key = set.keys(k);
        if (std::string why = property_value(set.values(k), p, where + ", property \"" + p.key + "\"");
            !why.empty()) {
          set_error(error, why);
          return std::nullopt;
        }
        m.properties.push_back(std::move(p));
      }
    }
    out.metrics.push_back(std::move(m));
  }
  if (error) error->clear();
  return out;
}

}  // namespace catenary::sparkplug
