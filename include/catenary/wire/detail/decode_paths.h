// The two ways the wire format decodes JSON, exposed for the tests, the fuzz targets and the
// benchmarks: the fast path (simdjson) that decode_payload and LogReader try first, and the
// reference path (nlohmann-json) that they fall back to. The fast path accepts only inputs it
// decodes exactly as the reference does (same block or record, same unknown_fields) and
// declines everything else - every refusal, duplicate keys, a "seq" it cannot tell from a
// refused one, too deep, ... - so that refusals and their messages are the reference's.
// Not an interface: use decode_payload and LogReader.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

#include "catenary/wire/payload_decoder.h"
#include "catenary/wire/recorded_log.h"

namespace catenary::wire::detail {

// The reference decoder (nlohmann-json DOM): prescan, parse, decode_object.
DecodedPayload decode_payload_reference(std::string_view payload, const DecodeOptions& options = {}) noexcept;

// The fast decoder: the accepted payload, or nullopt when it declines (the caller then
// runs the reference). Never refuses by itself.
std::optional<DecodedPayload> decode_payload_fast(std::string_view payload,
                                                  const DecodeOptions& options = {}) noexcept;

// One log line (no newline, a trailing '\r' dropped, not blank, not overlong): the record,
// or nullopt when the fast path declines.
std::optional<LogRecord> decode_log_line_fast(std::string_view line) noexcept;

// The reference decoding of the same line: a kRecord, or a kBadLine / kTornLastLine (when
// `newline` is false) with the error that LogReader reports.
LogLine decode_log_line_reference(std::string_view line, size_t line_number, bool newline);

// Switches a reader that has not read yet to the reference path: the line read byte by
// byte from the stream buffer and decoded by decode_log_line_reference only.
struct LogReaderAccess {
  static void use_reference(LogReader& reader) { reader.reference_ = true; }
};

}  // namespace catenary::wire::detail
