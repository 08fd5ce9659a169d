#include "catenary/wire/payload_decoder.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <nlohmann/json.hpp>
#include <fmt/format.h>

#include "catenary/json/reader.h"
#include "catenary/wire/detail/decode_paths.h"
#include "padded_json.h"
#include "text_scan.h"

namespace catenary::wire {

using ingest::Rejection;
using ingest::SampleBlock;

namespace {

using nlohmann::json;

struct Refusal {
  Rejection reason;
  std::string detail;
};

// "NaN", "-Infinity", "inf", ...: how non-finite numbers leak out of other JSON writers.
bool names_non_finite(const std::string& s) {
  std::string t;
  for (char c : s) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  return t == "nan" || t == "inf" || t == "infinity";
}

std::string num(double v) { return fmt::format("{:.17g}", v); }

// A value that must be a JSON number: nullopt and `refusal` set otherwise. A string is
// never read as a number; one spelling a non-finite number is kNonFinite.
std::optional<double> number_at(const json& v, const std::string& where, const char* expected,
                                Refusal& refusal) {
  if (v.is_number()) {
    const double d = v.get<double>();
    if (std::isfinite(d)) return d;
    refusal = {Rejection::kNonFinite, where + ": not a finite number"};
    return std::nullopt;
  }
  if (v.is_string() && names_non_finite(v.get<std::string>())) {
    refusal = {Rejection::kNonFinite, where + ": expected " + expected + ", found " +
                                          catenary::json::describe_found(v) +
                                          " (non-finite numbers are refused)"};
    return std::nullopt;
  }
  refusal = {Rejection::kWrongType,
             where + ": expected " + expected + ", found " + catenary::json::describe_found(v)};
  return std::nullopt;
}

// A time: a finite number in [min_time_s, max_time_s].
std::optional<double> time_at(const json& v, const std::string& key, const DecodeOptions& o,
                              Refusal& refusal) {
  const auto t = number_at(v, key, "epoch seconds (a number)", refusal);
  if (!t) return std::nullopt;
  if (*t < o.min_time_s || *t > o.max_time_s) {
    refusal = {Rejection::kBadTime, key + ": " + num(*t) + " s is outside [" + num(o.min_time_s) +
                                        ", " + num(o.max_time_s) + "] (2000..2100 by default)"};
    return std::nullopt;
  }
  return t;
}

// One sample: a number or null (missing).
bool sample_at(const json& v, const std::string& where, std::optional<double>& out, Refusal& refusal) {
  if (v.is_null()) {
    out.reset();
    return true;
  }
  const auto d = number_at(v, where, "a number or null", refusal);
  if (!d) return false;
  out = *d;
  return true;
}

const json* member(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::optional<SampleBlock> decode_object(const json& j, const DecodeOptions& o, Refusal& refusal,
                                         size_t& unknown_fields) {
  static constexpr const char* kKnown[] = {"t0", "t", "dt", "v", "seq"};
  for (const auto& item : j.items()) {
    bool known = false;
    for (const char* k : kKnown) known = known || item.key() == k;
    if (!known) ++unknown_fields;
  }
  const json* t0 = member(j, "t0");
  const json* t = member(j, "t");
  const json* dt = member(j, "dt");
  const json* v = member(j, "v");
  const json* seq = member(j, "seq");
  if (t0 && t) {
    refusal = {Rejection::kConflictingFields, "both \"t0\" (a block) and \"t\" (one sample)"};
    return std::nullopt;
  }
  if (!t0 && !t) {
    refusal = {Rejection::kMissingField, "t0: missing (or \"t\" for one sample)"};
    return std::nullopt;
  }
  if (!v) {
    refusal = {Rejection::kMissingField, "v: missing"};
    return std::nullopt;
  }

  SampleBlock block;
  const std::string time_key = t0 ? "t0" : "t";
  const auto start = time_at(t0 ? *t0 : *t, time_key, o, refusal);
  if (!start) return std::nullopt;
  block.t0_s = *start;

  if (t0) {
    if (!v->is_array()) {
      refusal = {Rejection::kWrongType, "v: expected an array of numbers or null, found " +
                                            catenary::json::describe_found(*v)};
      return std::nullopt;
    }
    if (v->empty()) {
      refusal = {Rejection::kNoSamples, "v: no samples"};
      return std::nullopt;
    }
    if (v->size() > o.max_samples) {
      refusal = {Rejection::kTooManySamples, "v: " + std::to_string(v->size()) + " samples, at most " +
                                                 std::to_string(o.max_samples) + " per message"};
      return std::nullopt;
    }
  } else if (!v->is_null() && !v->is_number()) {
    if (v->is_array()) {
      refusal = {Rejection::kWrongType, "v: expected a number or null with \"t\" (use \"t0\" for a block)"};
      return std::nullopt;
    }
  }
  const size_t n = t0 ? v->size() : 1;

  if (dt) {
    const auto d = number_at(*dt, "dt", "a number of seconds > 0", refusal);
    if (!d) return std::nullopt;
    if (!(*d > 0) || *d > o.max_dt_s) {
      refusal = {Rejection::kBadDt, "dt: " + num(*d) + " s, expected > 0 and <= " + num(o.max_dt_s)};
      return std::nullopt;
    }
    block.dt_s = *d;
  } else if (n > 1) {
    refusal = {Rejection::kMissingField, "dt: missing (required when v holds more than one sample)"};
    return std::nullopt;
  }
  const double t_end = block.t0_s + static_cast<double>(n - 1) * block.dt_s;
  if (t_end > o.max_time_s) {
    refusal = {Rejection::kBadTime, "the last sample's time " + num(t_end) + " s is after " + num(o.max_time_s)};
    return std::nullopt;
  }

  if (seq) {
    if (!seq->is_number()) {
      refusal = {Rejection::kWrongType,
                 "seq: expected an integer >= 0, found " + catenary::json::describe_found(*seq)};
      return std::nullopt;
    }
    if (!seq->is_number_unsigned()) {  // negative, or written with a fraction or exponent
      refusal = {Rejection::kBadSeq, "seq: expected an integer >= 0, found " + catenary::json::describe_found(*seq)};
      return std::nullopt;
    }
    block.seq = seq->get<uint64_t>();
  }

  block.values.resize(n);
  if (t0) {
    for (size_t i = 0; i < n; ++i)
      if (!sample_at((*v)[i], "v[" + std::to_string(i) + "]", block.values[i], refusal)) return std::nullopt;
  } else if (!sample_at(*v, "v", block.values[0], refusal)) {
    return std::nullopt;
  }
  return block;
}

// The reason and position of a syntax error (only on the refusal path).
Refusal syntax_error(std::string_view text) {
  try {
    const json parsed = json::parse(text.begin(), text.end());
    if (parsed.is_discarded()) return {Rejection::kNotJson, "syntax error"};
  } catch (const json::exception& e) {
    std::string what = e.what();
    const auto at = what.find("] ");
    if (at != std::string::npos) what = what.substr(at + 2);
    // 406: a number literal beyond the range of a double (1e999).
    if (e.id == 406) return {Rejection::kNonFinite, what};
    return {Rejection::kNotJson, what};
  }
  return {Rejection::kNotJson, "syntax error"};
}

// The fast path's reading of a payload that the reference would accept, or false (declined).
// Every check mirrors one of decode_object's, as the condition under which it accepts.
bool decode_fast(std::string_view payload, const DecodeOptions& o, DecodedPayload& out) {
  namespace dom = simdjson::dom;
  if (payload.size() > o.max_payload_bytes || o.max_depth < 2) return false;
  dom::element root;
  if (detail::PaddedParser::for_this_thread().parse(payload, root)) return false;
  dom::object object;
  if (root.get_object().get(object)) return false;
  dom::element t0, t, dt, v, seq;
  bool has_t0 = false, has_t = false, has_dt = false, has_v = false, has_seq = false;
  // Unknown keys, to find duplicates (nlohmann keeps the last of them, and counts one).
  std::string_view unknown_keys[8];
  size_t unknown = 0;
  for (dom::key_value_pair field : object) {
    const std::string_view key = field.key;
    auto take = [&](bool& has, dom::element& slot) {
      if (has) return false;  // a duplicate: the reference keeps the last one
      has = true;
      slot = field.value;
      return true;
    };
    bool fine = true;
    if (key == "t0") fine = take(has_t0, t0);
    else if (key == "t") fine = take(has_t, t);
    else if (key == "dt") fine = take(has_dt, dt);
    else if (key == "v") fine = take(has_v, v);
    else if (key == "seq") fine = take(has_seq, seq);
    else {
      if (unknown == std::size(unknown_keys)) return false;
      for (size_t i = 0; i < unknown; ++i)
        if (unknown_keys[i] == key) return false;
      unknown_keys[unknown++] = key;
      if (1 + detail::padded_json_depth(field.value, o.max_depth) > o.max_depth) return false;
    }
    if (!fine) return false;
  }
  if (has_t0 == has_t || !has_v) return false;

  SampleBlock block;
  double start = 0;
  if (!detail::padded_json_number(has_t0 ? t0 : t, start)) return false;
  if (start < o.min_time_s || start > o.max_time_s) return false;
  block.t0_s = start;

  dom::array samples;
  size_t n = 1;
  if (has_t0) {
    if (v.get_array().get(samples)) return false;
    n = samples.size();
    if (n == 0 || n > o.max_samples) return false;
    if (n == 0xFFFFFF) return false;  // simdjson's count saturates there: count them instead
  } else if (v.type() != dom::element_type::NULL_VALUE) {
    double ignored = 0;
    if (!detail::padded_json_number(v, ignored)) return false;
  }

  if (has_dt) {
    double d = 0;
    if (!detail::padded_json_number(dt, d)) return false;
    if (!(d > 0) || d > o.max_dt_s) return false;
    block.dt_s = d;
  } else if (n > 1) {
    return false;
  }
  const double t_end = block.t0_s + static_cast<double>(n - 1) * block.dt_s;
  if (t_end > o.max_time_s) return false;

  if (has_seq) {
    if (seq.type() == dom::element_type::UINT64) {
      uint64_t u = 0;
      if (seq.get_uint64().get(u)) return false;
      block.seq = u;
    } else if (seq.type() == dom::element_type::INT64) {
      int64_t i = 0;
      if (seq.get_int64().get(i)) return false;
      // simdjson reads "-0" as the integer 0, which the reference refuses: 0 is declined.
      if (i <= 0) return false;
      block.seq = static_cast<uint64_t>(i);
    } else {
      return false;  // a fraction, an exponent, or not a number
    }
  }

  block.values.resize(n);
  if (has_t0) {
    size_t i = 0;
    for (dom::element x : samples) {
      if (i == n) return false;
      if (x.type() != dom::element_type::NULL_VALUE) {
        double d = 0;
        if (!detail::padded_json_number(x, d)) return false;
        block.values[i] = d;
      }
      ++i;
    }
    if (i != n) return false;
  } else if (v.type() != dom::element_type::NULL_VALUE) {
    double d = 0;
    if (!detail::padded_json_number(v, d)) return false;
    block.values[0] = d;
  }
  out.unknown_fields = unknown;
  out.block = std::move(block);
  return true;
}

}  // namespace

namespace detail {

std::optional<DecodedPayload> decode_payload_fast(std::string_view payload, const DecodeOptions& options) noexcept {
  try {
    DecodedPayload out;
    if (decode_fast(payload, options, out)) return out;
  } catch (...) {
  }
  return std::nullopt;
}

DecodedPayload decode_payload_reference(std::string_view payload, const DecodeOptions& options) noexcept {
  DecodedPayload out;
  try {
    auto refuse = [&](Rejection reason, std::string detail) {
      out.reason = reason;
      out.detail = std::move(detail);
      return out;
    };
    if (payload.size() > options.max_payload_bytes)
      return refuse(Rejection::kPayloadTooLarge, std::to_string(payload.size()) + " bytes, at most " +
                                                     std::to_string(options.max_payload_bytes));
    switch (detail::prescan_json(payload, options.max_depth)) {
      case detail::ScanResult::kEmpty: return refuse(Rejection::kEmpty, "empty payload");
      case detail::ScanResult::kInvalidUtf8: return refuse(Rejection::kInvalidUtf8, "not valid UTF-8");
      case detail::ScanResult::kTooDeep:
        return refuse(Rejection::kTooDeep, "nested deeper than " + std::to_string(options.max_depth));
      case detail::ScanResult::kOk: break;
    }
    const json j = json::parse(payload.begin(), payload.end(), nullptr, false);
    if (j.is_discarded()) {
      Refusal r = syntax_error(payload);
      return refuse(r.reason, std::move(r.detail));
    }
    if (!j.is_object())
      return refuse(Rejection::kNotObject, "expected an object, found " + catenary::json::describe_found(j));
    Refusal refusal{Rejection::kInternalError, {}};
    size_t unknown = 0;
    auto block = decode_object(j, options, refusal, unknown);
    out.unknown_fields = unknown;
    if (!block) return refuse(refusal.reason, std::move(refusal.detail));
    out.block = std::move(block);
    return out;
  } catch (const std::exception& e) {
    DecodedPayload failed;
    failed.reason = Rejection::kInternalError;
    try {
      failed.detail = e.what();
    } catch (...) {
    }
    return failed;
  } catch (...) {
    DecodedPayload failed;
    failed.reason = Rejection::kInternalError;
    return failed;
  }
}

}  // namespace detail

DecodedPayload decode_payload(std::string_view payload, const DecodeOptions& options) noexcept {
  if (auto fast = detail::decode_payload_fast(payload, options)) return std::move(*fast);
  return detail::decode_payload_reference(payload, options);
}

}  // namespace catenary::wire
