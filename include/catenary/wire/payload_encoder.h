// The sensor payload encoder (interface.md "Sample payload"), the inverse of decode_payload:
// what a gateway sends. Fixed formatting so that the same block always gives the same bytes.
#pragma once

#include <optional>
#include <string>

#include "catenary/ingest/sample_block.h"

namespace catenary::wire {

// Encodes one block, keys in the order t0, dt, v, seq:
//   {"t0": 1765650000.000000, "dt": 0.002, "v": [0.120000, null, -0.020000], "seq": 12}
// t0 with "%.6f" (microseconds), dt with "%.9g", every value with "%.6f"; a missing or
// non-finite value is written as null; seq only when set. A block of one sample with dt 0
// is written in the single-sample form {"t": 1765650000.000000, "v": 0.120000} (plus seq).
// nullopt when t0 or dt is not finite, dt < 0, dt is 0 with more than one sample, or the
// block holds no sample: such a block cannot be decoded.
std::optional<std::string> encode_payload(const ingest::SampleBlock& block);

// A value as the encoder writes it: "%.6f", or "null" when missing or not finite.
std::string format_sample_value(std::optional<double> value);

}  // namespace catenary::wire
