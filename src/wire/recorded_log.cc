#include "catenary/wire/recorded_log.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <fmt/format.h>

#include "catenary/json/reader.h"
#include "catenary/wire/detail/decode_paths.h"
#include "catenary/wire/detail/json_writer.h"
#include "padded_json.h"
#include "text_scan.h"

namespace catenary::wire {


namespace {

using nlohmann::json;

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t word = 0;
    for (size_t k = 0; k < 3; ++k)
      word = (word << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k)
      out += k <= n ? kBase64[(word >> (18 - 6 * k)) & 0x3F] : '=';
  }
  return out;
}

std::optional<std::string> base64_decode(std::string_view text) {
  if (text.size() % 4 != 0) return std::nullopt;
  std::string out;
  for (size_t i = 0; i < text.size(); i += 4) {
    uint32_t word = 0;
    size_t pad = 0;
    for (size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      uint32_t value = 0;
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        ++pad;
      } else {
        if (pad > 0) return std::nullopt;
        const char* at = std::char_traits<char>::find(kBase64, 64, c);
        if (!at) return std::nullopt;
        value = static_cast<uint32_t>(at - kBase64);
      }
      word = (word << 6) | value;
    }
    for (size_t k = 0; k < 3 - pad; ++k) out += static_cast<char>((word >> (16 - 8 * k)) & 0xFF);
  }
  return out;
}

}  // namespace

std::optional<std::string> format_log_line(const LogRecord& r) {
  if (!std::isfinite(r.receive_time_s) || r.topic.empty()) return std::nullopt;
  // The topic and the payload escaped directly (detail::append_quoted): every record of a
  // log goes through here, and a replay's --out takes thousands a second.
  std::string line = "{\"t\": " + fmt::format("{:.6f}", r.receive_time_s) + ", \"topic\": ";
  detail::append_quoted(line, r.topic);
  if (detail::valid_utf8(r.payload)) {
    line += ", \"payload\": ";
    detail::append_quoted_utf8(line, r.payload);
  } else {
    line += ", \"payload_base64\": \"" + base64_encode(r.payload) + "\"";
  }
  if (r.retain) line += std::string(", \"retain\": ") + (*r.retain ? "true" : "false");
  line += "}";
  return line;
}

bool write_log_record(std::ostream& out, const LogRecord& record) {
  const auto line = format_log_line(record);
  if (!line) return false;
  out << *line << '\n';
  return static_cast<bool>(out);
}

namespace detail {

std::optional<LogRecord> decode_log_line_fast(std::string_view line) noexcept {
  namespace dom = simdjson::dom;
  try {
    dom::element root;
    if (PaddedParser::for_this_thread().parse(line, root)) return std::nullopt;
    dom::object object;
    if (root.get_object().get(object)) return std::nullopt;
    dom::element t, topic, text, b64, retain;
    bool has_t = false, has_topic = false, has_text = false, has_b64 = false, has_retain = false;
    for (dom::key_value_pair field : object) {
      const std::string_view key = field.key;
      bool* has = nullptr;
      dom::element* slot = nullptr;
      if (key == "t") has = &has_t, slot = &t;
      else if (key == "topic") has = &has_topic, slot = &topic;
      else if (key == "payload") has = &has_text, slot = &text;
      else if (key == "payload_base64") has = &has_b64, slot = &b64;
      else if (key == "retain") has = &has_retain, slot = &retain;
      if (!has) {  // ignored, but within the reference's depth limit (the line is depth 1)
        if (1 + padded_json_depth(field.value, 4) > 4) return std::nullopt;
        continue;
      }
      if (*has) return std::nullopt;  // a duplicate: the reference keeps the last one
      *has = true;
      *slot = field.value;
    }
    if (!has_t || !has_topic || has_text == has_b64) return std::nullopt;
    LogRecord record;
    if (!padded_json_number(t, record.receive_time_s)) return std::nullopt;
    if (!catenary::json::Range::any().contains(record.receive_time_s)) return std::nullopt;
    std::string_view s;
    if (topic.get_string().get(s) || s.empty()) return std::nullopt;
    record.topic.assign(s);
    if (has_retain) {
      bool r = false;
      if (retain.get_bool().get(r)) return std::nullopt;
      record.retain = r;
    }
    if (has_text) {
      if (text.get_string().get(s)) return std::nullopt;
      record.payload.assign(s);
    } else {
      if (b64.get_string().get(s)) return std::nullopt;
      auto bytes = base64_decode(s);
      if (!bytes) return std::nullopt;
      record.payload = std::move(*bytes);
    }
    return record;
  } catch (...) {
    return std::nullopt;
  }
}

LogLine decode_log_line_reference(std::string_view line, size_t line_number, bool newline) {
  LogLine out;
  out.line_number = line_number;
  const std::string where = "line " + std::to_string(line_number) + ": ";
  auto bad = [&](const std::string& why) {
    out.kind = newline ? LogLine::Kind::kBadLine : LogLine::Kind::kTornLastLine;
    out.error = where + (newline ? "" : "torn last line (no newline): ") + why;
    return out;
  };
  switch (prescan_json(line, 4)) {
    case ScanResult::kInvalidUtf8: return bad("not valid UTF-8");
    case ScanResult::kTooDeep: return bad("nested too deep for a log record");
    default: break;
  }
  const json j = json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded()) return bad("not valid JSON");
  catenary::json::Problems problems;
  catenary::json::ObjectReader reader(j, "", problems);
  const auto t = reader.number("t", catenary::json::Range::any());
  const auto topic = reader.string("topic");
  const bool has_text = reader.has("payload"), has_b64 = reader.has("payload_base64");
  const auto text = reader.string("payload", false);
  const auto b64 = reader.string("payload_base64", false);
  const auto retain = reader.boolean("retain", false);
  if (reader.valid() && has_text == has_b64)
    problems.add("/payload", has_text ? "both \"payload\" and \"payload_base64\"" : "missing (required)");
  if (topic && topic->empty()) problems.add("/topic", "empty");
  std::optional<std::string> payload = text;
  if (b64) {
    payload = base64_decode(*b64);
    if (!payload) problems.add("/payload_base64", "not valid base64");
  }
  if (!problems.empty()) {
    std::string why;
    for (const std::string& p : problems.list()) why += (why.empty() ? "" : "; ") + p;
    return bad(why);
  }
  out.kind = LogLine::Kind::kRecord;
  out.record.receive_time_s = *t;
  out.record.topic = *topic;
  out.record.payload = std::move(*payload);
  out.record.retain = retain;
  return out;
}

}  // namespace detail

LogReader::LogReader(std::istream& in, size_t max_line_bytes) : in_(in), max_line_bytes_(max_line_bytes) {}

// What the stream buffer holds (at least one byte, at most 64 KiB) without waiting for more:
// a pipe's lines come as they are written.
bool LogReader::fill() {
  std::streambuf* buf = in_.rdbuf();
  if (!buf || std::char_traits<char>::eq_int_type(buf->sgetc(), std::char_traits<char>::eof())) return false;
  constexpr size_t kChunk = 64 * 1024;
  if (chunk_.size() < kChunk) chunk_.resize(kChunk);
  const std::streamsize held = buf->in_avail();
  const auto want = static_cast<std::streamsize>(held > 0 ? std::min<size_t>(static_cast<size_t>(held), kChunk) : 1);
  const std::streamsize got = buf->sgetn(chunk_.data(), want);
  chunk_pos_ = 0;
  chunk_end_ = got > 0 ? static_cast<size_t>(got) : 0;
  return chunk_end_ > 0;
}

void LogReader::read_line_reference(bool& overlong, bool& newline) {
  std::streambuf* buf = in_.rdbuf();
  for (auto c = buf->sbumpc(); !std::char_traits<char>::eq_int_type(c, std::char_traits<char>::eof());
       c = buf->sbumpc()) {
    if (c == '\n') {
      newline = true;
      break;
    }
    if (line_.size() < max_line_bytes_) line_ += std::char_traits<char>::to_char_type(c);
    else overlong = true;
  }
}

LogLine LogReader::next() {
  std::streambuf* buf = in_.rdbuf();
  while (true) {
    LogLine out;
    const bool at_end = reference_ ? !buf || std::char_traits<char>::eq_int_type(buf->sgetc(), std::char_traits<char>::eof())
                                   : chunk_pos_ == chunk_end_ && !fill();
    if (at_end) {
      out.kind = LogLine::Kind::kEnd;
      out.line_number = line_number_;
      return out;
    }
    // One line, bounded: bytes beyond max_line_bytes are read and dropped.
    line_.clear();
    bool overlong = false, newline = false;
    if (reference_) {
      read_line_reference(overlong, newline);
    } else {
      while (chunk_pos_ < chunk_end_ || fill()) {
        const char* begin = chunk_.data() + chunk_pos_;
        const size_t held = chunk_end_ - chunk_pos_;
        const auto* nl = static_cast<const char*>(std::memchr(begin, '\n', held));
        const size_t take = nl ? static_cast<size_t>(nl - begin) : held;
        const size_t room = max_line_bytes_ - line_.size();
        if (take > room) overlong = true;
        line_.append(begin, std::min(take, room));
        chunk_pos_ += take;
        if (nl) {
          ++chunk_pos_;
          newline = true;
          break;
        }
      }
    }
    ++line_number_;
    out.line_number = line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (line_.find_first_not_of(" \t") == std::string::npos && !overlong) continue;

    if (overlong) {
      out.kind = LogLine::Kind::kBadLine;
      out.error = "line " + std::to_string(line_number_) + ": longer than " + std::to_string(max_line_bytes_) + " bytes";
      return out;
    }
    if (!reference_) {
      if (auto record = detail::decode_log_line_fast(line_)) {
        out.kind = LogLine::Kind::kRecord;
        out.record = std::move(*record);
        return out;
      }
    }
    return detail::decode_log_line_reference(line_, line_number_, newline);
  }
}

}  // namespace catenary::wire
