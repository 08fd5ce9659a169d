// The fast JSON path (simdjson) against the reference (nlohmann-json): identical results for
// every input of the fuzz corpora, the bad payloads and a few thousand generated payloads and
// log lines, and the fast path really taken for the shapes the sensors and the recorder write.
#include "catenary/wire/detail/decode_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "catenary/wire/payload_decoder.h"
#include "catenary/wire/recorded_log.h"

namespace catenary::wire {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = CATENARY_SOURCE_DIR;

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(read_bytes(e.path()));
  return out;
}

// Doubles compared bit for bit: -0 is not 0.
bool same(double a, double b) { return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b); }

std::string describe(const DecodedPayload& d) {
  if (!d.ok()) return fmt::format("refused {} \"{}\" unknown {}", int(d.reason), d.detail, d.unknown_fields);
  std::string s = fmt::format("t0 {:a} dt {:a} seq {} unknown {} v [", d.block->t0_s, d.block->dt_s,
                              d.block->seq ? std::to_string(*d.block->seq) : "-", d.unknown_fields);
  for (const auto& v : d.block->values) s += v ? fmt::format("{:a} ", *v) : "null ";
  return s + "]";
}

bool identical(const DecodedPayload& a, const DecodedPayload& b) {
  if (a.ok() != b.ok() || a.reason != b.reason || a.detail != b.detail || a.unknown_fields != b.unknown_fields)
    return false;
  if (!a.ok()) return true;
  const auto &x = *a.block, &y = *b.block;
  if (!same(x.t0_s, y.t0_s) || !same(x.dt_s, y.dt_s) || x.seq != y.seq || x.values.size() != y.values.size())
    return false;
  for (size_t i = 0; i < x.values.size(); ++i) {
    if (x.values[i].has_value() != y.values[i].has_value()) return false;
    if (x.values[i] && !same(*x.values[i], *y.values[i])) return false;
  }
  return true;
}

struct Tally {
  size_t inputs = 0, fast = 0;
};

// decode_payload (fast first), the fast path alone when it accepts, and the reference agree.
void expect_same_payload(std::string_view payload, Tally& tally, const DecodeOptions& o = {}) {
  const DecodedPayload reference = detail::decode_payload_reference(payload, o);
  const DecodedPayload chosen = decode_payload(payload, o);
  ++tally.inputs;
  EXPECT_TRUE(identical(chosen, reference))
      << "payload: " << payload << "\n  chosen:    " << describe(chosen) << "\n  reference: " << describe(reference);
  if (const auto fast = detail::decode_payload_fast(payload, o)) {
    ++tally.fast;
    EXPECT_TRUE(reference.ok()) << payload;
    EXPECT_TRUE(identical(*fast, reference))
        << "payload: " << payload << "\n  fast:      " << describe(*fast) << "\n  reference: " << describe(reference);
  }
}

void for_each_line(const std::string& text, const std::function<void(std::string_view)>& f) {
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    f(std::string_view(text).substr(start, end - start));
    start = end + 1;
  }
}

TEST(DecodePaths, CorporaDecodeAlikeOnBothPaths) {
  Tally tally;
  for (const char* dir : {"tests/fuzz/corpus/fuzz_payload_decoder", "tests/data/bad_payloads",
                          "tests/fuzz/corpus/fuzz_log_reader"}) {
    for (const std::string& bytes : files_under(kSource / dir)) {
      expect_same_payload(bytes, tally);
      for_each_line(bytes, [&](std::string_view line) { expect_same_payload(line, tally); });
      DecodeOptions tight;
      tight.max_depth = 2;
      tight.max_samples = 3;
      expect_same_payload(bytes, tally, tight);
    }
  }
  EXPECT_GT(tally.inputs, 100u);
  EXPECT_GT(tally.fast, 5u);  // the corpora's good payloads
}

// Random payloads, mostly of the contract's shape, with the variations that tell decoders
// apart: number spellings, null, -0, tiny and huge exponents, 17 digits, white space,
// unknown fields, duplicate keys, escaped keys, wrong types and seq spellings.
class PayloadGenerator {
 public:
  explicit PayloadGenerator(uint32_t seed) : rng_(seed) {}

  std::string payload() {
    std::vector<std::string> fields;
    const bool block = chance(0.8);
    fields.push_back(key(block ? "t0" : "t") + sep() + time());
    if (block || chance(0.3)) fields.push_back(key("dt") + sep() + dt());
    if (block) {
      std::string v = "[" + ws();
      const int n = chance(0.05) ? 0 : int(pick(1, chance(0.1) ? 300 : 12));
      for (int i = 0; i < n; ++i) v += (i ? "," + ws() : "") + sample() + ws();
      fields.push_back(key("v") + sep() + v + "]");
    } else {
      fields.push_back(key("v") + sep() + sample());
    }
    if (chance(0.7)) fields.push_back(key("seq") + sep() + seq());
    if (chance(0.15)) fields.push_back(key(unknown_key()) + sep() + unknown_value());
    if (chance(0.05)) fields.push_back(key(unknown_key()) + sep() + unknown_value());
    if (chance(0.04)) fields.push_back(fields[size_t(pick(0, int(fields.size()) - 1))]);  // a duplicate
    if (chance(0.03)) fields.push_back(key(chance(0.5) ? "t" : "t0") + sep() + time());
    if (chance(0.02)) fields.erase(fields.begin() + pick(0, int(fields.size()) - 1));
    std::shuffle(fields.begin(), fields.end(), rng_);
    std::string out = ws() + "{" + ws();
    for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," + ws() : "") + fields[i] + ws();
    out += "}" + ws();
    if (chance(0.01)) out += "x";
    if (chance(0.01)) out += '\0';
    if (chance(0.01)) out.insert(out.size() / 2, 1, '\0');
    if (chance(0.01)) out.resize(out.size() / 2);
    return out;
  }

  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

 private:
  std::string ws() {
    if (!chance(0.2)) return chance(0.5) ? "" : " ";
    static const char* kWs[] = {"\t", "\n", "\r\n", "  ", " \t "};
    return kWs[pick(0, 4)];
  }
  std::string sep() { return ws() + ":" + ws(); }
  std::string key(const std::string& k) {
    if (chance(0.02) && !k.empty()) return "\"" + k.substr(0, k.size() - 1) + fmt::format("\\u{:04x}", int(k.back())) + "\"";
    if (chance(0.01)) return "\"" + k + "\\n\"";
    return "\"" + k + "\"";
  }
  std::string unknown_key() {
    static const char* kKeys[] = {"unit", "q", "gateway", "é", "seq2", "\\\"", "", "T0"};
    return kKeys[pick(0, 7)];
  }
  std::string unknown_value() {
    static const char* kValues[] = {"\"m\"", "1", "null", "true", "[1, [2]]", "{\"a\": {\"b\": 1}}",
                                    "[[[[[[[[1]]]]]]]]", "\"\\ud83d\\ude00\"", "\"\\u0000\"", "-0", "1e999"};
    return kValues[pick(0, 10)];
  }
  std::string number(double v) {
    switch (pick(0, 5)) {
      case 0: return fmt::format("{}", v);
      case 1: return fmt::format("{:.17g}", v);
      case 2: return fmt::format("{:.3e}", v);
      case 3: return fmt::format("{:.6E}", v);
      case 4: return fmt::format("{:.12f}", v);
      default: return fmt::format("{:.5g}", v);
    }
  }
  std::string time() {
    if (chance(0.02)) return "\"1765650000\"";
    if (chance(0.02)) return "1765650000";
    if (chance(0.02)) return "9e9";
    if (chance(0.01)) return "NaN";
    return number(1765650000.0 + std::uniform_real_distribution<double>(0, 1e6)(rng_));
  }
  std::string dt() {
    static const char* kOdd[] = {"0", "-0.002", "61", "60", "2e-3", "\"0.002\"", "null", "1e-300"};
    if (chance(0.1)) return kOdd[pick(0, 7)];
    return number(std::uniform_real_distribution<double>(1e-4, 0.1)(rng_));
  }
  std::string seq() {
    static const char* kOdd[] = {"0", "-0", "-1", "1.0", "1e3", "\"5\"", "18446744073709551615",
                                 "18446744073709551616", "9223372036854775808", "null", "true"};
    if (chance(0.15)) return kOdd[pick(0, 10)];
    return std::to_string(std::uniform_int_distribution<uint64_t>(1, 1u << 30)(rng_));
  }
  std::string sample() {
    static const char* kOdd[] = {"null", "-0", "-0.0", "0e0", "1e-300", "1e-320", "4.9e-324", "2e-400",
                                 "1.7976931348623157e308", "1e308", "123456789012345678901234567890",
                                 "-9223372036854775809", "18446744073709551615", "0.1000000000000000055511151231257827",
                                 "\"1.5\"", "\"NaN\"", "true", "[1]", "1E+2", "1e02", "-1.5E-7"};
    if (chance(0.15)) return kOdd[pick(0, 20)];
    if (chance(0.1)) return "null";
    const double v = std::uniform_real_distribution<double>(-1, 1)(rng_) * std::pow(10.0, pick(-8, 8));
    return number(v);
  }
  std::mt19937 rng_;
};

TEST(DecodePaths, GeneratedPayloadsDecodeAlikeOnBothPaths) {
  PayloadGenerator g(20261216);
  Tally tally;
  size_t accepted = 0;
  for (int i = 0; i < 5000; ++i) {
    const std::string p = g.payload();
    expect_same_payload(p, tally);
    accepted += detail::decode_payload_reference(p).ok();
    if (::testing::Test::HasFailure()) break;
  }
  // The generator's mix: most payloads are accepted, and the fast path takes most of those.
  EXPECT_GT(accepted, 1500u);
  EXPECT_GT(tally.fast, accepted * 8 / 10) << tally.fast << " of " << accepted;
}

TEST(DecodePaths, TheSensorsPayloadShapesTakeTheFastPath) {
  for (const char* p : {R"({"t0": 1765650000.1, "dt": 0.002, "v": [0.12, -0.3, null, 4], "seq": 17})",
                        R"({"t": 1765650000.25, "v": 19200})", R"({"t": 1765650000.25, "v": null, "seq": 3})",
                        R"({"seq": 18446744073709551615, "v": [1e-300, -0.0], "dt": 1, "t0": 1765650000, "unit": "mm"})"}) {
    const auto fast = detail::decode_payload_fast(p);
    ASSERT_TRUE(fast.has_value()) << p;
    EXPECT_TRUE(identical(*fast, detail::decode_payload_reference(p))) << p;
  }
  // And declines what only the reference may refuse or read otherwise.
  for (const char* p : {R"({"t0": 1765650000.1, "dt": 0.002, "v": [1], "seq": -0})",
                        R"({"t0": 1765650000.1, "t0": 1765650000.2, "dt": 0.002, "v": [1]})",
                        R"({"t0": 1765650000.1, "dt": 0.002, "v": [1], "seq": 1.0})",
                        R"({"t0": 1765650000.1, "dt": 0.002, "v": [1e999]})", "\xef\xbb\xbf{\"t\": 1765650000, \"v\": 1}"})
    EXPECT_FALSE(detail::decode_payload_fast(p).has_value()) << p;
}

std::string describe(const LogLine& l) {
  return fmt::format("kind {} line {} error \"{}\" t {:a} topic \"{}\" payload \"{}\" retain {}", int(l.kind),
                     l.line_number, l.error, l.record.receive_time_s, l.record.topic, l.record.payload,
                     l.record.retain ? int(*l.record.retain) : -1);
}

bool identical(const LogLine& a, const LogLine& b) {
  return a.kind == b.kind && a.line_number == b.line_number && a.error == b.error &&
         same(a.record.receive_time_s, b.record.receive_time_s) && a.record.topic == b.record.topic &&
         a.record.payload == b.record.payload && a.record.retain == b.record.retain;
}

// A stream buffer that hands out at most `step` bytes per underflow and says nothing of what
// it holds (in_avail 0): a pipe, or a slow disk.
class TrickleBuffer : public std::streambuf {
 public:
  TrickleBuffer(std::string text, size_t step) : text_(std::move(text)), step_(step) {}

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (pos_ >= text_.size()) return traits_type::eof();
    const size_t n = std::min(step_, text_.size() - pos_);
    char* p = text_.data() + pos_;
    setg(p, p, p + n);
    pos_ += n;
    return traits_type::to_int_type(*p);
  }
  std::streamsize showmanyc() override { return 0; }

 private:
  std::string text_;
  size_t step_, pos_ = 0;
};

// The whole log through LogReader, fast and reference, line by line the same.
void expect_same_log(const std::string& text, size_t max_line_bytes, size_t& fast_records) {
  std::istringstream a(text), b(text);
  LogReader fast(a, max_line_bytes), reference(b, max_line_bytes);
  detail::LogReaderAccess::use_reference(reference);
  TrickleBuffer trickle(text, 7);
  std::istream c(&trickle);
  LogReader slow(c, max_line_bytes);
  for (size_t calls = 0; calls <= text.size() + 1; ++calls) {
    const LogLine x = fast.next(), y = reference.next(), z = slow.next();
    ASSERT_TRUE(identical(x, y)) << "fast:      " << describe(x) << "\nreference: " << describe(y);
    ASSERT_TRUE(identical(z, y)) << "trickled:  " << describe(z) << "\nreference: " << describe(y);
    if (x.kind == LogLine::Kind::kRecord && detail::decode_log_line_fast(*format_log_line(x.record))) ++fast_records;
    if (x.kind == LogLine::Kind::kEnd) {
      EXPECT_EQ(fast.lines_read(), reference.lines_read());
      EXPECT_EQ(fast.next().kind, LogLine::Kind::kEnd);
      return;
    }
  }
  FAIL() << "no end";
}

TEST(DecodePaths, LogCorporaReadAlikeOnBothPaths) {
  size_t fast = 0;
  for (const char* dir : {"tests/fuzz/corpus/fuzz_log_reader", "tests/fuzz/corpus/fuzz_payload_decoder"})
    for (const std::string& bytes : files_under(kSource / dir)) {
      expect_same_log(bytes, 1u << 20, fast);
      expect_same_log(bytes, 64, fast);
      expect_same_log(bytes, 1, fast);
    }
  EXPECT_GT(fast, 0u);
}

TEST(DecodePaths, GeneratedLogsReadAlikeOnBothPaths) {
  PayloadGenerator g(7);
  std::string log;
  size_t written = 0;
  for (int i = 0; i < 3000; ++i) {
    LogRecord r{1765650000.0 + i * 0.0173, "catenary/h/main/in/sheave/" + std::to_string(i % 6) + "/deflection",
                g.payload(), std::nullopt};
    if (g.chance(0.1)) r.retain = g.chance(0.5);
    if (g.chance(0.02)) r.payload = std::string("\xff\x00\x80", 3) + r.payload;  // base64
    if (g.chance(0.02)) r.payload += "\x01\x1f\x7f\"\\/";                        // \u escapes
    if (g.chance(0.01)) r.topic = "t/\xc3\xbc";
    std::string line = *format_log_line(r);
    ++written;
    switch (g.pick(0, 40)) {
      case 0: line.insert(1, "\"x\": [1, {\"y\": 2}], "); break;  // an unknown key: ignored
      case 1: line.insert(1, "\"x\": [[[[1]]]], "); break;        // too deep
      case 2: line.insert(1, "\"t\": 1, "); break;                // a duplicate
      case 3: line += "\r"; break;
      case 4: line = "  \t "; --written; break;
      case 5: line.insert(1, "\"retain\": 1, "); break;
      case 6: line.resize(line.size() / 2); break;
      case 7: line.insert(line.size() - 1, ", \"payload_base64\": \"AA==\""); break;
      case 8: line = "{\"t\": 1e400, \"topic\": \"a\", \"payload\": \"x\"}"; break;
      case 9: line = "{\"t\": 1, \"topic\": \"\", \"payload\": \"x\"}"; break;
      case 10: line = "{\"t\": 2, \"topic\": \"a\", \"payload_base64\": \"AA=\"}"; break;
      case 11: line = "{\"t\": 2, \"topic\": \"a\", \"payload\": \"\\ud800\"}"; break;
      case 12: line = "{\"t\": 2, \"topic\": \"a\", \"payload\": \"\\ud83d\\ude00 \\u00e9\"}"; break;
      case 13: line = "[1, 2]"; break;
      case 14: line += '\0'; break;
      case 15: line.insert(1, std::string("\0", 1)); break;
      case 16: line.insert(line.size() - 1, ", \"note\": \"a\\u0000b\", \"q\": 1e-999"); break;
      default: break;
    }
    log += line + (g.chance(0.005) ? "\n\n" : "\n");
  }
  log += "{\"t\": 3, \"topic\": \"a\", \"payload\": \"torn";  // a torn last line
  size_t fast = 0;
  expect_same_log(log, 1u << 20, fast);
  EXPECT_GT(fast, written / 2) << fast << " of " << written;  // a third of the lines are altered
  expect_same_log(log, 300, fast);
  // Lines as the recorder writes them take the fast path.
  const LogRecord r{1765650000.105144, "catenary/h/main/in/sheave/1/deflection",
                    R"({"t0": 1765650000.1, "dt": 0.002, "v": [0.12, -0.3, null], "seq": 17})", std::nullopt};
  const auto back = detail::decode_log_line_fast(*format_log_line(r));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->payload, r.payload);
  EXPECT_EQ(back->topic, r.topic);
  EXPECT_EQ(back->receive_time_s, 1765650000.105144);
}

}  // namespace
}  // namespace catenary::wire
