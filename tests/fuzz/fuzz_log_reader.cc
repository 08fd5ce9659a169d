// LogReader over arbitrary bytes (a recorded log), twice: with the default line cap and with
// a small one (the overlong-line path). Every record read must be writable again and read
// back the same (format_log_line, the recorder's writer); line numbers only go up; a torn
// last line is followed by the end. The reader's fast path (simdjson) and its reference path
// (nlohmann-json, byte by byte) read the same lines, errors included.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "catenary/wire/detail/decode_paths.h"
#include "catenary/wire/recorded_log.h"
#include "fuzz_check.h"

namespace {

using catenary::wire::LogLine;
using catenary::wire::LogReader;

void check_round_trip(const catenary::wire::LogRecord& r) {
  FUZZ_CHECK(std::isfinite(r.receive_time_s));
  FUZZ_CHECK(!r.topic.empty());
  const auto line = catenary::wire::format_log_line(r);
  FUZZ_CHECK(line.has_value());
  std::istringstream in(*line + "\n");
  LogReader again(in);
  const LogLine back = again.next();
  FUZZ_CHECK(back.kind == LogLine::Kind::kRecord);
  FUZZ_CHECK(back.record.topic == r.topic);
  FUZZ_CHECK(back.record.payload == r.payload);
  FUZZ_CHECK(back.record.retain == r.retain);
  // t is written with microseconds: equal to that resolution (and to a double's).
  const double tolerance = 5e-7 + 1e-15 * std::abs(r.receive_time_s);
  FUZZ_CHECK(std::abs(back.record.receive_time_s - r.receive_time_s) <= tolerance);
  FUZZ_CHECK(again.next().kind == LogLine::Kind::kEnd);
}

void read_all(const std::string& bytes, size_t max_line_bytes) {
  std::istringstream in(bytes), in_reference(bytes);
  LogReader reader(in, max_line_bytes), reference(in_reference, max_line_bytes);
  catenary::wire::detail::LogReaderAccess::use_reference(reference);
  size_t last_line = 0;
  bool torn = false;
  // Every call consumes at least one line: never more calls than bytes + 1.
  for (size_t calls = 0; calls <= bytes.size() + 1; ++calls) {
    const LogLine l = reader.next();
    const LogLine r = reference.next();
    FUZZ_CHECK(l.kind == r.kind && l.line_number == r.line_number && l.error == r.error);
    FUZZ_CHECK(l.record.topic == r.record.topic && l.record.payload == r.record.payload);
    FUZZ_CHECK(l.record.retain == r.record.retain);
    FUZZ_CHECK(l.record.receive_time_s == r.record.receive_time_s ||
               (std::isnan(l.record.receive_time_s) && std::isnan(r.record.receive_time_s)));
    FUZZ_CHECK(l.line_number >= last_line);
    last_line = l.line_number;
    if (l.kind == LogLine::Kind::kEnd) {
      FUZZ_CHECK(l.line_number == reader.lines_read());
      return;
    }
    FUZZ_CHECK(!torn);  // nothing after a torn last line but the end
    switch (l.kind) {
      case LogLine::Kind::kRecord: check_round_trip(l.record); break;
      case LogLine::Kind::kBadLine: FUZZ_CHECK(!l.error.empty()); break;
      case LogLine::Kind::kTornLastLine:
        FUZZ_CHECK(!l.error.empty());
        torn = true;
        break;
      case LogLine::Kind::kEnd: break;
    }
  }
  FUZZ_CHECK(!"LogReader::next() never reached the end");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  read_all(bytes, 1u << 20);
  read_all(bytes, 64);
  return 0;
}
