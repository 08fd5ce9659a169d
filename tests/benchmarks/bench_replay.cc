// A recorded log replayed through the whole pipeline with predictions on (service::replay_log,
// what `catenaryd --replay` runs): the bundled paper fault case (config/scenarios/
// paper-fault.json, synthesised once, about 207 s of sensor data at the paper's rates) and the
// same case at 6 m/s. `x_real_time` is the log's duration over the replay's time; the target
// is >= 1000 with the predictions on (BM_ReplayLogWithoutAdvisory: the advisory adds one speed
// envelope per prediction/advisory_interval_s of event time, docs/service.md "Replay speed").
// Baseline measured in the same run: reading the same log's records and decoding
// every payload as JSON (what any replay must do at least): BM_ReplayLog's time over
// BM_BaselineDecodeLog's says how much the estimators, the alarms and the model add on top. The decoders themselves:
// BM_DecodeLog is what a replay runs (LogReader and decode_payload, simdjson first),
// BM_ReferenceDecodeLog the same through the nlohmann-json reference paths only
// (wire/detail/decode_paths.h), BM_BaselineDecodeLog the reference reader and a bare
// nlohmann parse of each payload.
#include <benchmark/benchmark.h>

#include <ostream>
#include <sstream>
#include <streambuf>
#include <string>

#include <nlohmann/json.hpp>

#include "catenary/config/daemon_config.h"
#include "catenary/service/replay.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"
#include "catenary/wire/detail/decode_paths.h"
#include "catenary/wire/payload_decoder.h"
#include "catenary/wire/recorded_log.h"

namespace {

using namespace catenary;

const std::string kSource = CATENARY_SOURCE_DIR;

struct Log {
  std::string text;
  double duration_s = 0;
  size_t records = 0;
};

Log make_log(const std::string& scenario) {
  std::string error;
  const auto s = synth::load_scenario_file(kSource + "/config/scenarios/" + scenario + ".json", &error);
  if (!s) throw std::runtime_error(error);
  const synth::GenerateResult g = synth::generate(*s);
  if (!g.ok) throw std::runtime_error(g.message);
  std::ostringstream out;
  for (const auto& r : g.records) wire::write_log_record(out, {r.receive_time_s, r.topic, r.payload, std::nullopt});
  Log log;
  log.text = out.str();
  log.records = g.records.size();
  log.duration_s = g.records.back().receive_time_s - g.records.front().receive_time_s;
  return log;
}

const Log& log_of(int which) {
  static const Log fault = make_log("paper-fault"), slow = make_log("paper-fault-slow");
  return which == 0 ? fault : slow;
}

const config::MonitorConfig& monitor_config() {
  static const config::MonitorConfig c = [] {
    std::string error;
    auto d = config::load_daemon_config(kSource + "/config/catenaryd.json", &error);
    if (!d) throw std::runtime_error(error);
    return d->monitor;
  }();
  return c;
}

// An output that only counts what is written, as catenaryd --replay's file would take it:
// growing a string stream would measure reallocation and copies of the benchmark itself.
class CountingBuffer : public std::streambuf {
 public:
  size_t count = 0;

 protected:
  int_type overflow(int_type c) override {
    if (c != traits_type::eof()) ++count;
    return c;
  }
  std::streamsize xsputn(const char*, std::streamsize n) override {
    count += size_t(n);
    return n;
  }
};

void report(benchmark::State& state, const Log& log) {
  state.counters["x_real_time"] =
      benchmark::Counter(log.duration_s * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["records"] = double(log.records);
}

// The baseline: each record read and its payload parsed, nothing else.
void BM_BaselineDecodeLog(benchmark::State& state) {
  const Log& log = log_of(int(state.range(0)));
  for (auto _ : state) {
    std::istringstream in(log.text);
    wire::LogReader reader(in);
    wire::detail::LogReaderAccess::use_reference(reader);
    size_t n = 0;
    for (wire::LogLine line = reader.next(); line.kind != wire::LogLine::Kind::kEnd; line = reader.next()) {
      if (line.kind != wire::LogLine::Kind::kRecord) continue;
      const auto j = nlohmann::json::parse(line.record.payload, nullptr, false);
      n += j.is_object() ? j.size() : 0;
    }
    benchmark::DoNotOptimize(n);
  }
  report(state, log);
}
BENCHMARK(BM_BaselineDecodeLog)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Every record read and its payload decoded into a SampleBlock, through the given paths.
template <bool kReference>
void decode_log(benchmark::State& state) {
  const Log& log = log_of(int(state.range(0)));
  size_t samples = 0, refused = 0;
  for (auto _ : state) {
    std::istringstream in(log.text);
    wire::LogReader reader(in);
    if (kReference) wire::detail::LogReaderAccess::use_reference(reader);
    samples = refused = 0;
    for (wire::LogLine line = reader.next(); line.kind != wire::LogLine::Kind::kEnd; line = reader.next()) {
      if (line.kind != wire::LogLine::Kind::kRecord) continue;
      const wire::DecodedPayload d = kReference ? wire::detail::decode_payload_reference(line.record.payload)
                                                : wire::decode_payload(line.record.payload);
      if (d.ok()) samples += d.block->values.size();
      else ++refused;
    }
    benchmark::DoNotOptimize(samples);
  }
  report(state, log);
  state.counters["samples"] = double(samples);
  state.counters["refused"] = double(refused);
}

// What a replay's ingestion runs: simdjson first, the reference for what it declines.
void BM_DecodeLog(benchmark::State& state) { decode_log<false>(state); }
BENCHMARK(BM_DecodeLog)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same through the nlohmann-json reference paths only (before the fast path).
void BM_ReferenceDecodeLog(benchmark::State& state) { decode_log<true>(state); }
BENCHMARK(BM_ReferenceDecodeLog)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The whole pipeline, predictions (and the advisory) inline, as catenaryd --replay.
void BM_ReplayLog(benchmark::State& state) {
  const Log& log = log_of(int(state.range(0)));
  size_t published = 0;
  for (auto _ : state) {
    std::istringstream in(log.text);
    CountingBuffer sink;
    std::ostream out(&sink);
    const service::ReplaySummary s = service::replay_log(monitor_config(), in, out);
    published = s.published;
    benchmark::DoNotOptimize(sink.count);
  }
  report(state, log);
  state.counters["published"] = double(published);
}
BENCHMARK(BM_ReplayLog)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Without the advisory (prediction/advisory_interval_s 0): what the model's predictions alone cost.
void BM_ReplayLogWithoutAdvisory(benchmark::State& state) {
  const Log& log = log_of(int(state.range(0)));
  config::MonitorConfig c = monitor_config();
  c.prediction.advisory_interval_s = 0;
  for (auto _ : state) {
    std::istringstream in(log.text);
    CountingBuffer sink;
    std::ostream out(&sink);
    service::replay_log(c, in, out);
    benchmark::DoNotOptimize(sink.count);
  }
  report(state, log);
}
BENCHMARK(BM_ReplayLogWithoutAdvisory)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
