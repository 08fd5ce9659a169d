#include "catenary/wire/recorded_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace catenary::wire {
namespace {

const char* kPayload = R"({"t0": 1765650000.000, "dt": 0.002, "v": [0.12, 0.15], "seq": 1234})";

TEST(RecordedLog, TheWriterProducesTheContractLineExactly) {
  LogRecord r{1765650000.102, "catenary/yaoqiao/main/in/sheave/4/deflection", kPayload, std::nullopt};
  EXPECT_EQ(*format_log_line(r),
            R"({"t": 1765650000.102000, "topic": "catenary/yaoqiao/main/in/sheave/4/deflection", )"
            R"("payload": "{\"t0\": 1765650000.000, \"dt\": 0.002, \"v\": [0.12, 0.15], \"seq\": 1234}"})");
  r.retain = true;
  EXPECT_TRUE(format_log_line(r)->ends_with(R"(1234}", "retain": true})")) << *format_log_line(r);
  r.receive_time_s = std::nan("");
  EXPECT_FALSE(format_log_line(r));
}

TEST(RecordedLog, TextIsEscapedAsTheJsonLibraryWritesIt) {
  // Every ASCII byte (the control characters, quote and backslash among them), multi-byte
  // UTF-8 (2, 3 and 4 bytes) and DEL, in the payload and the topic; and a topic that is not
  // UTF-8 (the library's replacement character). The line must be byte for byte the one
  // built with nlohmann-json's own string serialisation.
  std::string ascii;
  for (int c = 1; c < 128; ++c) ascii += char(c);
  ascii += '\0';
  ascii += "end";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"a/b", ascii},
      {"caf\xc3\xa9/\xe2\x82\xac", "\xf0\x9f\x98\x80 \"q\" \\ \x7f \t\n\r\b\f \x01\x1f"},
      {"bad\xff/topic", "{}"},
      {"t", ""},
  };
  for (const auto& [topic, payload] : cases) {
    const auto line = format_log_line({2.5, topic, payload, std::nullopt});
    ASSERT_TRUE(line);
    const auto lib = [](const std::string& s) {
      return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    };
    EXPECT_EQ(*line, "{\"t\": 2.500000, \"topic\": " + lib(topic) + ", \"payload\": " + lib(payload) + "}");
  }
}

TEST(RecordedLog, WriteReadWriteIsByteIdentical) {
  std::vector<LogRecord> records = {
      {1765650000.102, "catenary/yaoqiao/main/in/winder/speed", R"({"t": 1765650000.1, "v": 9.47})", std::nullopt},
      {1765650000.2, "t/ü", "line\nbreak \"quoted\" \\ tab\t\x01", false},
      {1765650000.3, "t/bin", std::string("\xff\x00\x80z", 4), true},  // not UTF-8: base64
      {1765650000.4, "t/empty", "", std::nullopt},
  };
  std::ostringstream first;
  for (const auto& r : records) ASSERT_TRUE(write_log_record(first, r));
  std::istringstream in(first.str());
  LogReader reader(in);
  std::ostringstream second;
  size_t n = 0;
  for (LogLine l = reader.next(); l.kind != LogLine::Kind::kEnd; l = reader.next()) {
    ASSERT_EQ(l.kind, LogLine::Kind::kRecord) << l.error;
    EXPECT_EQ(l.record.topic, records[n].topic);
    EXPECT_EQ(l.record.payload, records[n].payload);
    EXPECT_EQ(l.record.retain, records[n].retain);
    EXPECT_EQ(l.record.receive_time_s, records[n].receive_time_s);
    ASSERT_TRUE(write_log_record(second, l.record));
    ++n;
  }
  EXPECT_EQ(n, records.size());
  EXPECT_EQ(first.str(), second.str());
  EXPECT_NE(first.str().find(R"("payload_base64": "/wCAeg==")"), std::string::npos);
}

TEST(RecordedLog, BadLinesAreReportedWithTheirNumberAndReadingGoesOn) {
  std::istringstream in(
      "{\"t\": 1.5, \"topic\": \"a\", \"payload\": \"x\"}\n"
      "\n"
      "not json\n"
      "{\"t\": \"soon\", \"topic\": \"a\", \"payload\": \"x\"}\r\n"
      "{\"t\": 2.5, \"topic\": \"a\", \"payload\": \"y\", \"extra\": 1}\r\n");
  LogReader reader(in);
  LogLine l = reader.next();
  EXPECT_EQ(l.kind, LogLine::Kind::kRecord);
  EXPECT_EQ(l.line_number, 1u);
  l = reader.next();  // the blank line 2 is skipped
  EXPECT_EQ(l.kind, LogLine::Kind::kBadLine);
  EXPECT_EQ(l.line_number, 3u);
  EXPECT_EQ(l.error, "line 3: not valid JSON");
  l = reader.next();
  EXPECT_EQ(l.kind, LogLine::Kind::kBadLine);
  EXPECT_EQ(l.line_number, 4u);
  EXPECT_EQ(l.error, "line 4: /t: expected a number any number, found \"soon\"");
  l = reader.next();
  EXPECT_EQ(l.kind, LogLine::Kind::kRecord);
  EXPECT_EQ(l.line_number, 5u);
  EXPECT_EQ(l.record.payload, "y");
  EXPECT_EQ(reader.next().kind, LogLine::Kind::kEnd);
}

TEST(RecordedLog, ATornLastLineIsReportedNotFatal) {
  std::istringstream in(
      "{\"t\": 1.5, \"topic\": \"a\", \"payload\": \"x\"}\n"
      "{\"t\": 1.6, \"topic\": \"a\", \"payl");
  LogReader reader(in);
  EXPECT_EQ(reader.next().kind, LogLine::Kind::kRecord);
  const LogLine torn = reader.next();
  EXPECT_EQ(torn.kind, LogLine::Kind::kTornLastLine);
  EXPECT_EQ(torn.line_number, 2u);
  EXPECT_EQ(torn.error, "line 2: torn last line (no newline): not valid JSON");
  EXPECT_EQ(reader.next().kind, LogLine::Kind::kEnd);
}

TEST(RecordedLog, ACompleteLastLineWithoutNewlineIsARecord) {
  std::istringstream in("{\"t\": 1.5, \"topic\": \"a\", \"payload\": \"x\"}");
  LogReader reader(in);
  const LogLine l = reader.next();
  EXPECT_EQ(l.kind, LogLine::Kind::kRecord);
  EXPECT_EQ(reader.next().kind, LogLine::Kind::kEnd);
}

TEST(RecordedLog, MissingFieldsAndOverlongLinesAreBadLines) {
  std::istringstream in("{\"t\": 1.5, \"topic\": \"a\"}\n" + std::string(300, 'x') + "\n[1]\n");
  LogReader reader(in, 200);
  LogLine l = reader.next();
  EXPECT_EQ(l.kind, LogLine::Kind::kBadLine);
  EXPECT_EQ(l.error, "line 1: /payload: missing (required)");
  l = reader.next();
  EXPECT_EQ(l.error, "line 2: longer than 200 bytes");
  l = reader.next();
  EXPECT_EQ(l.line_number, 3u);
  EXPECT_EQ(l.kind, LogLine::Kind::kBadLine);
  EXPECT_EQ(reader.next().kind, LogLine::Kind::kEnd);
}

}  // namespace
}  // namespace catenary::wire
