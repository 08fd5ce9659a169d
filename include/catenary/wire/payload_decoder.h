// The sensor payload codec (interface.md "Sample payload"): the only place that knows what
// a payload looks like. Payload bytes in, a SampleBlock or a reason out; never throws.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "catenary/ingest/rejection.h"
#include "catenary/ingest/sample_block.h"

namespace catenary::wire {

struct DecodeOptions {
  // Checked before parsing. The largest legitimate block, 1 s at 1 kHz, is about 10 KB.
  size_t max_payload_bytes = 64 * 1024;
  // Bracket nesting checked by a pre-scan before parsing (the parser recurses; a valid
  // payload needs 2). 100000 nested brackets cost one linear scan, no stack.
  int max_depth = 8;
  size_t max_samples = 20000;
  double max_dt_s = 60;            // dt in (0, max_dt_s]
  double min_time_s = 946684800;   // 2000-01-01T00:00:00Z: earlier times are a broken clock
  double max_time_s = 4102444800;  // 2100-01-01T00:00:00Z: later ones too (or ms for s)
  bool operator==(const DecodeOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

struct DecodedPayload {
  std::optional<ingest::SampleBlock> block;                // set when accepted
  ingest::Rejection reason = ingest::Rejection::kInternalError;    // when refused
  std::string detail;                              // when refused: "v[2]: expected ..."
  size_t unknown_fields = 0;                       // keys outside the contract, ignored
  bool ok() const { return block.has_value(); }
};

// Decodes one payload. Accepted, exactly:
//   {"t0": <epoch s>, "dt": <s>, "v": [<number|null>, ...], "seq": <integer >= 0>}
//     with "dt" optional only when "v" holds one sample, "seq" always optional;
//   {"t": <epoch s>, "v": <number|null>}  (one sample; "dt" and "seq" allowed too).
// Keys outside the contract are ignored and counted in unknown_fields (the contract may
// be extended; a newer gateway must not be cut off). Refused, with the reason: a payload
// over the size cap (before parsing), empty, invalid UTF-8, nested deeper than the cap
// (pre-scan), a syntax error (which includes bare NaN/Infinity), not an object, a missing
// or mistyped field, both "t" and "t0", numbers as strings (a "NaN"/"Infinity" string is
// kNonFinite, any other string kWrongType), a number overflowing a double (1e999:
// kNonFinite), no samples, more than max_samples, dt <= 0 or > max_dt_s, times outside
// [min_time_s, max_time_s] (first and last sample), seq negative or fractional.
DecodedPayload decode_payload(std::string_view payload, const DecodeOptions& options = {}) noexcept;

}  // namespace catenary::wire
