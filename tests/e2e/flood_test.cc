// catenaryd under a flood, through a real broker: the paper's fault case (config/scenarios/
// paper-fault.json, made by catenary-synth) replayed at x1 with --shift-to-now while three
// flooders publish, for kFloodS:
//   - the rate flood: 100x the scenario's nominal message rate, the scenario's own messages
//     on its own sensor topics with their time moved to 1970, so that the daemon parses each
//     in full and then refuses it (`bad-time`) without touching a channel: the load of a
//     gateway gone wild, and the scenario's alarms stay decidable;
//   - the size flood: payloads of exactly broker/max_payload_bytes (let through by the client,
//     refused by the decoder unread: `payload-too-large`) and of one byte more (dropped by the
//     client: `dropped.oversize`);
//   - in the last kParseFloodS, the parse flood: blocks just under the decoder's 64 KiB cap
//     (6400 samples each), parsed in full and then refused (`bad-time`). Reading one costs
//     the client's network thread a copy, parsing it costs the main thread about a
//     millisecond: the inbox fills up to its byte bound and the client drops the rest
//     (`dropped.inbox_full`), which the other floods never achieve (the broker's queue for the
//     daemon, max_queued_messages, overflows first). It starts after the scenario's groove
//     and collision alarms (23-25 s into the log), whose data it would displace.
// catenaryd's RSS (VmRSS, VmHWM of /proc/<pid>/status) is sampled through the flood and must
// stay under the bound below; its estimates and alarms must keep coming; and every drop must
// be counted in estimate/health and in the STATUS= line.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "mosquitto_broker.h"
#include "mqtt_flooder.h"
#include "notify_socket.h"
#include "text_file.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kSource = CATENARY_SOURCE_DIR;
const std::string kPrefix = "catenary/yaoqiao/main";

constexpr double kMiB = 1024.0 * 1024.0;
constexpr auto kFloodS = 60s;
constexpr double kRateFactor = 100;  // the rate flood, x the scenario's nominal message rate
// The size flood: 25 payloads of each size per second (2 x 6.25 MiB/s). More would only
// measure the broker: the client copies and the daemon refuses such a payload in microseconds.
constexpr double kSizeFloodHz = 50;
constexpr auto kParseFloodS = 20s;
constexpr double kParseFloodHz = 2000;  // aimed at: 125 MiB/s, twice what the daemon parses

// The RSS bound, from the daemon's own bounds (docs/mqtt.md, docs/ingest.md,
// docs/estimators.md) over its RSS before any data came (`baseline`):
//   - the inbox: inbox_max_bytes (64 MiB) of topics and payloads, plus the bookkeeping of at
//     most inbox_capacity (10000) messages (two strings and a deque slot, < 128 B each);
//   - libmosquitto's packet being read: at most the announced Maximum Packet Size,
//     max_payload_bytes + 4096;
//   - the windows at their sample bounds: 16 channel buffers (the paper's hoist: 5 deflection,
//     4 pressure, 4 transverse, speed, position, payload) of at most 65536 samples of 24 B
//     (a time and an optional value), 24 MiB; 5 groove windows of at most 42001 samples of
//     (t, theta, e) and the publish's scratch copies, 48 B each, 9.6 MiB; rotation history
//     24002 knots, end-stop 6001 snapshots, a trip's 36000 bins, each < 64 B, 4.1 MiB: 38 MiB;
//   - 16 MiB for the allocator (the network thread allocates the payloads in its own arena,
//     the main thread frees them; glibc keeps freed chunks for reuse) and thread stacks.
constexpr double kInboxBoundMiB = 64 + 10000 * 128 / kMiB;
constexpr double kPacketBoundMiB = (262144 + 4096) / kMiB;
constexpr double kWindowsBoundMiB = 38;
constexpr double kSlackMiB = 16;

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

// VmRSS and VmHWM of a process, in MiB; zero when it has gone.
struct Rss {
  double rss_mib = 0, hwm_mib = 0;
};
Rss read_rss(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  Rss r;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string key;
    double kib = 0;
    words >> key >> kib;
    if (key == "VmRSS:") r.rss_mib = kib / 1024;
    if (key == "VmHWM:") r.hwm_mib = kib / 1024;
  }
  return r;
}

// The rate flood's messages: the log's first records, each on its own topic with its time
// set to 1.0 (1970: refused as bad-time once parsed, docs/ingest.md), the rest unchanged.
std::vector<FloodMessage> refused_copies(const std::vector<std::string>& log_lines, std::size_t at_most) {
  std::vector<FloodMessage> out;
  for (const std::string& line : log_lines) {
    if (out.size() >= at_most) break;
    const json r = parse(line);
    if (!r.is_object() || !r.contains("payload") || !r["payload"].is_string()) continue;
    json p = parse(r["payload"].get<std::string>());
    if (!p.is_object()) continue;
    if (p.contains("t0")) p["t0"] = 1.0;
    if (p.contains("t")) p["t"] = 1.0;
    out.push_back({r.value("topic", std::string()), p.dump()});
  }
  return out;
}

// A block of `samples` samples timed in 1970, its time after the array, so that the whole
// array is read before the time is seen whatever the parser.
std::string parsed_then_refused(std::size_t samples) {
  std::string v;
  for (std::size_t i = 0; i < samples; ++i) v += (i ? ", " : "") + std::to_string(0.5 + 1e-4 * double(i % 1000));
  return R"({"v": [)" + v + R"(], "dt": 0.002, "t0": 1})";
}

// A JSON sensor payload of exactly `bytes` bytes (its array padded with blanks).
std::string payload_of_size(std::size_t bytes) {
  const std::string head = R"({"t0": 1765650000, "dt": 0.002, "v": [0)";
  const std::string tail = "]}";
  return head + std::string(bytes - head.size() - tail.size(), ' ') + tail;
}

// The messages per second of a recorded log (its records over its span of receive times).
double nominal_rate_hz(const std::vector<std::string>& log_lines) {
  double first = 0, last = 0;
  std::size_t n = 0;
  for (const std::string& line : log_lines) {
    const json r = parse(line);
    if (!r.is_object() || !r.contains("t") || !r["t"].is_number()) continue;
    const double t = r["t"].get<double>();
    if (n++ == 0) first = t;
    last = t;
  }
  return n > 1 && last > first ? double(n - 1) / (last - first) : 0;
}

std::uint64_t count_of(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number_unsigned() ? j[key].get<std::uint64_t>() : 0;
}

TEST(FloodThroughBroker, RssStaysBoundedAlarmsKeepComingDropsAreCounted) {
  SKIP_WITHOUT_BROKER();
  TempDir dir("catenary-flood");
  const auto t_start = Clock::now();
  const std::string tag = std::to_string(getpid());

  // The scenario's log.
  const std::string scenario_file = kSource + "/config/scenarios/paper-fault.json";
  const std::string log = dir.file("paper-fault.log");
  ASSERT_EQ(run_bounded({CATENARY_SYNTH_BINARY, "--scenario", scenario_file, "--out", log}, dir.file("synth.txt"), 60s),
            0)
      << read_text(dir.file("synth.txt"));
  const std::vector<std::string> log_lines = read_lines(log);
  const double nominal_hz = nominal_rate_hz(log_lines);
  ASSERT_GT(nominal_hz, 50) << "the paper's case sends about 110 messages/s";

  // The broker and catenaryd with the bundled configuration pointed at it (wall clock, as on
  // site).
  MosquittoBroker broker;
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  json config = parse(read_text(kSource + "/config/catenaryd.json"));
  ASSERT_TRUE(config.is_object());
  config["hoist_file"] = kSource + "/config/hoists/yaoqiao.json";
  config["broker"]["port"] = broker.port();
  config["broker"]["client_id"] = "catenaryd-flood-" + tag;
  config["broker"]["reconnect_min_s"] = 0.1;
  config["broker"]["reconnect_max_s"] = 0.5;
  config["state_dir"] = dir.file("state");
  const std::string config_file = dir.file("catenaryd.json");
  ASSERT_TRUE(write_text(config_file, config.dump(2)));
  const std::size_t max_payload_bytes = config["broker"].value("max_payload_bytes", std::size_t{262144});

  TestObserver scada(broker.port(), "flood-scada-" + tag);
  ASSERT_TRUE(scada.connected(5s));
  for (const char* f : {"/event/alarm", "/estimate/health", "/status"})
    ASSERT_TRUE(scada.subscribe(kPrefix + f, 1)) << f;

  NotifySocket notify(dir.file("notify.sock"));
  ChildProcess daemon({CATENARYD_BINARY, "--config", config_file}, dir.file("catenaryd.txt"),
                      {"NOTIFY_SOCKET=" + notify.path()});
  ASSERT_TRUE(daemon.started());
  ASSERT_TRUE(scada.wait_for([](const TestObserver::Received& m) {
    return m.topic == kPrefix + "/status" && parse(m.payload).value("state", "") == "online";
  }, 10s)) << daemon.log();
  const pid_t pid = daemon.pid();
  ASSERT_GT(pid, 0);
  const Rss baseline = read_rss(pid);

  // The scenario at x1.
  ChildProcess replay({CATENARY_REPLAY_BINARY, log, "--port", std::to_string(broker.port()), "--client-id",
                       "flood-replay-" + tag, "--speed", "1", "--shift-to-now"},
                      dir.file("replay.txt"));
  ASSERT_TRUE(replay.started());
  ASSERT_TRUE(scada.wait_for([](const TestObserver::Received& m) {
    return m.topic == kPrefix + "/estimate/health" && count_of(parse(m.payload), "accepted_messages") > 0;
  }, 10s)) << daemon.log();

  // The flood.
  MqttFlooder rate_flood(broker.port(), {"flood-rate-" + tag, kRateFactor * nominal_hz, 200},
                         refused_copies(log_lines, 2000));
  MqttFlooder size_flood(broker.port(), {"flood-size-" + tag, kSizeFloodHz, 8},
                         {{kPrefix + "/in/sheave/1/deflection", payload_of_size(max_payload_bytes)},
                          {kPrefix + "/in/sheave/1/deflection", payload_of_size(max_payload_bytes + 1)}});
  const std::string big_block = parsed_then_refused(6400);
  ASSERT_LT(big_block.size(), 65536u) << "over the decoder's cap, it would not be parsed";
  MqttFlooder parse_flood(broker.port(), {"flood-parse-" + tag, kParseFloodHz, 50},
                          {{kPrefix + "/in/sheave/2/deflection", big_block}});
  Rss peak;
  // A jthread: an assertion that returns early still stops and joins it.
  std::jthread sampler([&](std::stop_token stop) {
    while (!stop.stop_requested()) {
      const Rss r = read_rss(pid);
      peak.rss_mib = std::max(peak.rss_mib, r.rss_mib);
      peak.hwm_mib = std::max(peak.hwm_mib, r.hwm_mib);
      std::this_thread::sleep_for(100ms);
    }
  });
  const double flood_begin_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  ASSERT_TRUE(rate_flood.start(&error)) << error;
  ASSERT_TRUE(size_flood.start(&error)) << error;
  std::this_thread::sleep_for(kFloodS - kParseFloodS);
  const std::uint64_t rate_sent_before_parse = rate_flood.sent();
  ASSERT_TRUE(parse_flood.start(&error)) << error;
  std::this_thread::sleep_for(kParseFloodS);
  rate_flood.stop();
  size_flood.stop();
  parse_flood.stop();
  const double flood_end_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  // Two evaluations after the flood: the counters of its last messages are in a health payload.
  std::this_thread::sleep_for(2500ms);
  sampler.request_stop();
  sampler.join();
  const Rss after = read_rss(pid);
  peak.hwm_mib = std::max(peak.hwm_mib, after.hwm_mib);

  const std::vector<std::string> status_lines = notify.messages();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait_or_kill(15s), 0) << daemon.log();
  replay.signal(SIGINT);
  replay.wait_or_kill(10s);

  // Memory.
  const double bound_mib = baseline.rss_mib + kInboxBoundMiB + kPacketBoundMiB + kWindowsBoundMiB + kSlackMiB;
  EXPECT_LT(peak.hwm_mib, bound_mib) << "VmHWM over the bound: baseline " << baseline.rss_mib << " MiB";
  EXPECT_LT(peak.rss_mib, bound_mib);

  // The estimates kept coming: estimate/health at publish_interval_s (1 s) through the flood.
  // A gap of 5 s at most: the interval, plus a main-loop iteration (at most 1000 messages,
  // tens of ms), plus the waits of a 2-core machine that runs the broker, two flooders, the
  // replay and the daemon at once.
  std::vector<json> health;
  for (const auto& m : scada.received())
    if (m.topic == kPrefix + "/estimate/health") health.push_back(parse(m.payload));
  ASSERT_FALSE(health.empty());
  double last_t = flood_begin_s, max_gap_s = 0;
  for (const json& h : health) {
    const double t = h.value("t", 0.0);
    if (t < flood_begin_s || t > flood_end_s) continue;
    max_gap_s = std::max(max_gap_s, t - last_t);
    last_t = t;
  }
  max_gap_s = std::max(max_gap_s, flood_end_s - last_t);
  EXPECT_LE(max_gap_s, 5.0) << "estimate/health stopped during the flood";

  // The alarms kept coming: the scenario's groove alarms and its collision alarm (raised 23
  // and 25 s into the log in a direct replay, on the first trip) were raised during the
  // flood, from the data the floods did not displace.
  std::set<std::string> raised;
  std::uint64_t events = 0;
  for (const auto& m : scada.received()) {
    if (m.topic != kPrefix + "/event/alarm") continue;
    ++events;
    const json e = parse(m.payload);
    if (e.value("active", false) && e.value("t", 0.0) >= flood_begin_s)
      raised.insert(e.value("type", std::string()) + "/" + e.value("subject", std::string()));
  }
  for (const char* a : {"deflection/sheave-2", "deflection/sheave-3", "deflection/sheave-4", "collision/catenary-3-4"})
    EXPECT_TRUE(raised.count(a)) << "not raised during the flood: " << a;

  // Every drop is counted. The newest health payload holds the totals.
  const json& last = health.back();
  const json rejected = last.value("rejected", json::object());
  const json dropped = last.value("dropped", json::object());
  const std::uint64_t bad_time = count_of(rejected, "bad-time");
  const std::uint64_t too_large = count_of(rejected, "payload-too-large");
  const std::uint64_t oversize = count_of(dropped, "oversize");
  const std::uint64_t inbox_full = count_of(dropped, "inbox_full");
  const std::uint64_t handled = count_of(last, "messages");
  const std::uint64_t flood_sent = rate_flood.sent() + size_flood.sent() + parse_flood.sent();
  // The size flood alternates its two sizes: each got half of what it sent, less what the
  // broker or the inbox dropped.
  EXPECT_GT(too_large, 0u);
  EXPECT_GT(oversize, 0u);
  EXPECT_LE(oversize, (size_flood.sent() + 1) / 2);
  EXPECT_LE(too_large, (size_flood.sent() + 1) / 2);
  EXPECT_GT(bad_time, 0u);
  EXPECT_LE(bad_time, rate_flood.sent() + parse_flood.sent());
  EXPECT_GT(inbox_full, 0u) << "the parse flood did not fill the inbox";
  // Nothing counted twice: what the daemon read plus what its client dropped is at most what
  // was published (the flood and the replay).
  EXPECT_LE(handled + oversize + inbox_full, flood_sent + log_lines.size());
  // STATUS= says the same (every 5 s).
  std::string last_status;
  for (const auto& s : status_lines)
    if (s.find("STATUS=") != std::string::npos && s.find("dropped") != std::string::npos) last_status = s;
  EXPECT_NE(last_status.find("oversize"), std::string::npos) << "no STATUS= line with the drops";

  // What the broker dropped for the daemon (beyond its max_queued_messages) never reached it:
  // reported, not asserted (the broker's policy, not the daemon's).
  const std::string broker_log = broker.log();
  std::size_t broker_drop_lines = 0;
  for (std::size_t at = broker_log.find("are being dropped"); at != std::string::npos;
       at = broker_log.find("are being dropped", at + 1))
    ++broker_drop_lines;

  const double flood_s = std::chrono::duration<double>(kFloodS).count();
  const double before_s = std::chrono::duration<double>(kFloodS - kParseFloodS).count();
  std::cout << "[ flood    ] rate flood before the parse flood: " << rate_sent_before_parse / before_s
            << " msg/s, during it: " << (rate_flood.sent() - rate_sent_before_parse) / (flood_s - before_s) << " msg/s\n";
  std::cout << "[ flood    ] nominal " << nominal_hz << " msg/s; rate flood sent " << rate_flood.sent() << " ("
            << rate_flood.sent() / flood_s << " msg/s, aimed at " << kRateFactor * nominal_hz << "), size flood sent "
            << size_flood.sent() << " (" << size_flood.sent_bytes() / kMiB << " MiB), parse flood sent " << parse_flood.sent()
            << " (" << parse_flood.sent_bytes() / kMiB << " MiB)\n"
            << "[ flood    ] daemon: messages " << handled << ", bad-time " << bad_time << ", payload-too-large "
            << too_large << ", dropped oversize " << oversize << ", inbox full " << inbox_full << "; events "
            << events << "; health gap max " << max_gap_s << " s; broker drop warnings " << broker_drop_lines << "\n"
            << "[ flood    ] RSS baseline " << baseline.rss_mib << " MiB, peak " << peak.rss_mib << " MiB, VmHWM "
            << peak.hwm_mib << " MiB, bound " << bound_mib << " MiB\n"
            << "[ flood    ] " << last_status << "\n"
            << "[ flood    ] total " << std::chrono::duration<double>(Clock::now() - t_start).count() << " s"
            << std::endl;
}

}  // namespace
}  // namespace catenary::test
