// Recorded MQTT logs (interface.md "Recorded logs"): JSON Lines, one message per line,
//   {"t": 1765650000.102000, "topic": "catenary/...", "payload": "{\"t0\": ...}"}
// plus an optional "retain": true|false. A payload that is not valid UTF-8 cannot be a JSON
// string; it is written as "payload_base64" instead (this project's extension) so that a
// replay sees the same bytes as the live run.
#pragma once

#include <cstddef>
#include <istream>
#include <optional>
#include <ostream>
#include <string>

namespace catenary::wire {

namespace detail {
struct LogReaderAccess;
}

struct LogRecord {
  double receive_time_s = 0;  // epoch seconds, the receiver's clock
  std::string topic;
  std::string payload;        // raw bytes
  std::optional<bool> retain;
};

// One line, without the newline. Byte-identical for identical records: keys in the order
// t, topic, payload, retain; ": " and ", " separators as in the contract; t written with
// "%.6f" (microseconds, the resolution of a log); strings escaped by nlohmann's dump (UTF-8
// kept, `"` `\` and control characters escaped). nullopt when t is not finite or the
// topic is empty.
std::optional<std::string> format_log_line(const LogRecord& record);

// Writes format_log_line + '\n'; false (nothing written) when the record cannot be written.
bool write_log_record(std::ostream& out, const LogRecord& record);

struct LogLine {
  enum class Kind {
    kRecord,        // `record` holds the message
    kBadLine,       // a line that is not a log record; `error` says why, reading goes on
    kTornLastLine,  // the last line has no newline and does not parse (a recorder stopped
                    // mid-write): reported, not fatal, and the end follows
    kEnd,
  };
  Kind kind = Kind::kEnd;
  size_t line_number = 0;  // 1-based
  LogRecord record;
  std::string error;       // "line 7: /t: expected a number, found \"x\""
};

// Reads records one by one. Blank lines are skipped; a trailing '\r' is dropped; keys
// outside the format are ignored. Lines longer than max_line_bytes are bad lines (read to
// their end, never held). The stream is read ahead in chunks of what its buffer holds, so
// that nothing else should read it while a reader does. Each line is decoded by simdjson
// and, when that declines (anything unusual, every bad line), by the reference decoder
// (detail/decode_paths.h).
class LogReader {
 public:
  explicit LogReader(std::istream& in, size_t max_line_bytes = 1u << 20);
  LogLine next();
  size_t lines_read() const { return line_number_; }

 private:
  friend struct detail::LogReaderAccess;
  bool fill();                 // reads the next chunk; false at the end
  void read_line_reference(bool& overlong, bool& newline);  // byte by byte
  std::istream& in_;
  size_t max_line_bytes_;
  size_t line_number_ = 0;
  std::string line_;
  std::string chunk_;          // read ahead: chunk_[chunk_pos_, chunk_end_) not yet consumed
  size_t chunk_pos_ = 0, chunk_end_ = 0;
  bool reference_ = false;     // detail::LogReaderAccess::use_reference
};

}  // namespace catenary::wire
