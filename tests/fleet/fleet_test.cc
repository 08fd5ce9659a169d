// A fleet as docs/fleet.md lays it out, with the built binaries as child processes: two
// catenaryd (the paper's four-rope hoist as config/catenaryd.json has it, the six-rope hoist as
// config/north.json has it; each its own state directory, client id and topic prefix) on one
// site mosquitto; a second, central mosquitto that pulls from the site through the bridge of
// fleet.md ("The bridge at the centre": QoS 1, cleansession false, status/alarm/event/
// prediction in), its link to the site through a TCP forwarder the test can cut; a persistent
// subscriber (fixed id, clean start off, session expiry, QoS 1) on the central broker.
// catenary-replay feeds each hoist its fault scenario's log (catenary-synth) at x5 with
// --shift-to-now, and while the alarms are being raised:
//   1. the bridge link is cut until at least one more event of each hoist has been published
//      at the site, then restored;
//   2. the central broker is SIGKILLed (its persistence saved every second) for 60 s, while
//      the logs go on raising alarms at the site, then started again.
// Then the daemons stop, and:
//   - every event the site broker received from either daemon (event/alarm, event/trip) has
//     arrived at the central subscriber, exactly once after deduplication by
//     (installation_id, run, id) (fleet.md, "Deduplication of events"), in the order the site
//     received them, per hoist;
//   - what the site received is what the daemons issued: each hoist's alarm ids 1..N without
//     a gap, under the installation id in its state directory, and no event left in either
//     outbox;
//   - the retained status, alarm/# and prediction/# on the central broker equal the site's.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "mosquitto_broker.h"
#include "tcp_proxy.h"
#include "text_file.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kSource = CATENARY_SOURCE_DIR;
const std::string kSite = "catenary/yaoqiao";
const std::string kMain = kSite + "/main";    // config/catenaryd.json's prefix
const std::string kNorth = kSite + "/north";  // the six-rope hoist as the mine's second shaft
constexpr double kSpeed = 5;                  // two daemons keep up on 2 cores beside a build
constexpr auto kOutage = 60s;                 // the central broker's, as the issue asks

json parse(const std::string& s) { return json::parse(s, nullptr, false); }
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The hoist prefix of a topic under the site ("catenary/yaoqiao/main/event/alarm" ->
// "catenary/yaoqiao/main"), or "".
std::string hoist_of(const std::string& topic) {
  if (topic.rfind(kSite + "/", 0) != 0) return "";
  const auto end = topic.find('/', kSite.size() + 1);
  return end == std::string::npos ? "" : topic.substr(0, end);
}

bool is_event(const std::string& topic) {
  const std::string h = hoist_of(topic);
  return !h.empty() && topic.rfind(h + "/event/", 0) == 0;
}

// The deduplication key of docs/fleet.md: (installation_id, run, the event's own id): `id` for
// event/alarm, `start_t` for event/trip. Empty when the payload carries no key (a failure).
std::string event_key(const TestObserver::Received& m) {
  const json e = parse(m.payload);
  if (!e.is_object() || !e.contains("installation_id") || !e["installation_id"].is_string() ||
      !e.contains("run") || !e["run"].is_number_unsigned())
    return "";
  const std::string origin = e["installation_id"].get<std::string>() + "|" + std::to_string(e["run"].get<std::uint64_t>());
  if (m.topic.ends_with("/event/alarm") && e.contains("id") && e["id"].is_number_unsigned())
    return origin + "|alarm|" + std::to_string(e["id"].get<std::uint64_t>());
  if (m.topic.ends_with("/event/trip") && e.contains("start_t") && e["start_t"].is_number())
    return origin + "|trip|" + e["start_t"].dump();
  return "";
}

// Per hoist, the keys of its events in arrival order, each once (the first arrival); the
// number of messages without a key and of duplicates on the side.
struct Deduplicated {
  std::map<std::string, std::vector<std::string>> keys;
  std::map<std::string, std::vector<json>> first;  // the payloads, in the same order
  std::size_t without_key = 0, duplicates = 0;
};

Deduplicated deduplicate(const std::vector<TestObserver::Received>& all) {
  Deduplicated d;
  std::set<std::string> seen;
  for (const auto& m : all) {
    if (!is_event(m.topic)) continue;
    const std::string key = event_key(m);
    if (key.empty()) {
      ++d.without_key;
      continue;
    }
    if (!seen.insert(key).second) {
      ++d.duplicates;
      continue;
    }
    d.keys[hoist_of(m.topic)].push_back(key);
    d.first[hoist_of(m.topic)].push_back(parse(m.payload));
  }
  return d;
}

std::size_t events_of(const std::vector<TestObserver::Received>& all, const std::string& hoist) {
  std::size_t n = 0;
  for (const auto& m : all) n += is_event(m.topic) && hoist_of(m.topic) == hoist ? 1 : 0;
  return n;
}

// The retained messages under `filters` on a broker now: a fresh subscriber, until nothing new
// has come for 1 s.
std::map<std::string, std::string> retained(int port, const std::string& id, const std::vector<std::string>& filters) {
  ObserverOptions o = observer(id);
  o.subscribe = filters;
  TestObserver obs(port, o);
  std::map<std::string, std::string> out;
  if (!obs.wait_ready(10s)) return out;
  std::size_t seen = 0;
  for (auto until = Clock::now() + 1s; Clock::now() < until;) {
    std::this_thread::sleep_for(100ms);
    const std::size_t n = obs.received().size();
    if (n != seen) {
      seen = n;
      until = Clock::now() + 1s;
    }
  }
  for (const auto& m : obs.received())
    if (m.retain) out[m.topic] = m.payload;
  return out;
}

std::string diff(const std::map<std::string, std::string>& site, const std::map<std::string, std::string>& central) {
  std::string out;
  for (const auto& [t, p] : site) {
    const auto it = central.find(t);
    if (it == central.end()) out += "\n  only at the site: " + t;
    else if (it->second != p) out += "\n  differs: " + t + "\n    site:    " + p + "\n    central: " + it->second;
  }
  for (const auto& [t, p] : central)
    if (!site.count(t)) out += "\n  only at the centre: " + t;
  return out;
}

// One hoist: its configuration (the bundled file pointed at the site broker), its log.
struct Hoist {
  std::string prefix, config_file, state_dir, log, daemon_log;
};

Hoist make_hoist(const TempDir& dir, const std::string& name, const std::string& bundled_config,
                 const std::string& hoist_file, const std::string& scenario, const std::string& prefix, int port,
                 const std::string& tag) {
  Hoist h;
  h.prefix = prefix;
  h.state_dir = dir.file(name + "-state");
  h.daemon_log = dir.file(name + "-catenaryd.txt");
  json c = parse(read_text(kSource + "/config/" + bundled_config));
  c["hoist_file"] = kSource + "/config/hoists/" + hoist_file;
  c["topic_prefix"] = prefix;
  c["broker"]["port"] = port;
  c["broker"]["client_id"] = "catenaryd-" + name + "-" + tag;
  c["broker"]["reconnect_min_s"] = 0.1;
  c["broker"]["reconnect_max_s"] = 0.5;
  c["state_dir"] = h.state_dir;
  c["clock"] = "event";  // the replayed log's time, as tests/e2e
  h.config_file = dir.file(name + ".json");
  write_text(h.config_file, c.dump(2));

  // The scenario's log, its topics moved under this hoist's prefix (a scenario's log uses the
  // prefix of its hoist file's site and hoist).
  const std::string synth_log = dir.file(name + "-synth.log");
  const std::string scenario_file = kSource + "/config/scenarios/" + scenario + ".json";
  EXPECT_EQ(run_bounded({CATENARY_SYNTH_BINARY, "--scenario", scenario_file, "--out", synth_log},
                        dir.file(name + "-synth.txt"), 120s),
            0)
      << read_text(dir.file(name + "-synth.txt"));
  const json hf = parse(read_text(kSource + "/config/hoists/" + hoist_file));
  const std::string from = "\"catenary/" + hf.value("site", "") + "/" + hf.value("hoist", "") + "/";
  h.log = dir.file(name + ".log");
  std::ofstream out(h.log);
  for (std::string line : read_lines(synth_log)) {
    const std::string to = "\"" + prefix + "/";
    for (auto at = line.find(from); at != std::string::npos; at = line.find(from, at + to.size()))
      line.replace(at, from.size(), to);
    out << line << "\n";
  }
  return h;
}

// The bridge at the centre of docs/fleet.md, without TLS (loopback), a fast restart and the
// central broker's persistence saved every second (a SIGKILL loses at most that second).
std::string central_bridge_config(int site_port) {
  return "autosave_interval 1\n"
         "connection pull-yaoqiao\n"
         "address 127.0.0.1:" + std::to_string(site_port) + "\n"
         "remote_clientid central-pull-yaoqiao\n"
         "cleansession false\n"
         "bridge_protocol_version mqttv311\n"
         "try_private true\n"
         "start_type automatic\n"
         "keepalive_interval 5\n"
         "restart_timeout 1\n"
         "notifications true\n"
         "notification_topic " + kSite + "/bridge/central/state\n"
         "topic " + kSite + "/+/status in 1\n"
         "topic " + kSite + "/+/alarm/# in 1\n"
         "topic " + kSite + "/+/event/# in 1\n"
         "topic " + kSite + "/+/prediction/# in 1\n";
}

TEST(Fleet, TwoHoistsBridgedToACentreLoseNoEventThroughACentralOutageAndALinkCut) {
  SKIP_WITHOUT_BROKER();
  const auto t_start = Clock::now();
  TempDir dir("catenary-fleet");
  const std::string tag = std::to_string(getpid());
  std::string error;

  // The site broker: a queue per client that outlasts the outage (fleet.md's site.conf).
  BrokerOptions site_options;
  site_options.extra_config = "max_queued_messages 100000\n";
  MosquittoBroker site(site_options);
  ASSERT_TRUE(site.start(&error)) << error;
  TcpProxy link(site.port());
  ASSERT_TRUE(link.listening());
  BrokerOptions central_options;
  central_options.persistence = true;
  central_options.extra_config = central_bridge_config(link.port());
  MosquittoBroker central(central_options);
  ASSERT_TRUE(central.start(&error)) << error;

  const Hoist h_main = make_hoist(dir, "main", "catenaryd.json", "yaoqiao.json", "paper-fault", kMain, site.port(), tag);
  const Hoist h_north = make_hoist(dir, "north", "north.json", "six-rope.json", "six-rope-fault", kNorth, site.port(), tag);
  ASSERT_FALSE(::testing::Test::HasFailure());

  // What the site broker says was published: a subscriber there for the whole test.
  const std::vector<std::string> filters = {kSite + "/+/event/#", kSite + "/+/alarm/#", kSite + "/+/status"};
  ObserverOptions so = observer("site-witness-" + tag);
  so.subscribe = filters;
  TestObserver at_site(site.port(), so);
  ASSERT_TRUE(at_site.wait_ready(10s));
  // The central SCADA: a persistent session (fleet.md, "What the central SCADA subscribes to").
  ObserverOptions co = observer("central-scada-" + tag);
  co.clean_start = false;
  co.session_expiry_s = 3600;
  co.subscribe = {"catenary/+/+/event/#", "catenary/+/+/alarm/#", "catenary/+/+/status"};
  auto at_centre = std::make_unique<TestObserver>(central.port(), co);
  ASSERT_TRUE(at_centre->wait_ready(10s));
  std::vector<TestObserver::Received> centre_before;  // what the sessions before a restart received
  ASSERT_TRUE(eventually([&] { return retained_payload(central.port(), kSite + "/bridge/central/state", 1s) == "1"; }, 20s))
      << "the bridge did not connect\n" << central.log();
  std::this_thread::sleep_for(1500ms);  // an autosave of the central broker holds the SCADA session

  ChildProcess d_main({CATENARYD_BINARY, "--config", h_main.config_file}, h_main.daemon_log);
  ChildProcess d_north({CATENARYD_BINARY, "--config", h_north.config_file}, h_north.daemon_log);
  for (const std::string& p : {kMain, kNorth})
    ASSERT_TRUE(at_site.wait_for([&](const auto& m) { return m.topic == p + "/status" && parse(m.payload).value("state", "") == "online"; }, 20s))
        << p << "\n" << read_text(h_main.daemon_log) << read_text(h_north.daemon_log);
  std::this_thread::sleep_for(300ms);  // the daemons' SUBACKs

  auto replay = [&](const Hoist& h, const std::string& name) {
    return std::make_unique<ChildProcess>(
        command_line(CATENARY_REPLAY_BINARY, {h.log, "--port", std::to_string(site.port()), "--client-id",
                                              "replay-" + name + "-" + tag, "--speed", std::to_string(kSpeed),
                                              "--shift-to-now"}),
        dir.file(name + "-replay.txt"));
  };
  const auto t_replay = Clock::now();
  auto r_main = replay(h_main, "main");
  auto r_north = replay(h_north, "north");

  auto site_events = [&](const std::string& hoist) { return events_of(at_site.received(), hoist); };
  auto both_new_since = [&](std::size_t m0, std::size_t n0) { return site_events(kMain) > m0 && site_events(kNorth) > n0; };

  // 1. In the middle of the alarms: once each hoist has had an event at the centre, cut the
  // link until each has had another at the site.
  ASSERT_TRUE(eventually([&] { return events_of(at_centre->received(), kMain) > 0 && events_of(at_centre->received(), kNorth) > 0; }, 120s))
      << "no event of both hoists at the centre\n" << central.log();
  const std::size_t cut_main = site_events(kMain), cut_north = site_events(kNorth);
  const auto t_cut = Clock::now();
  link.cut();
  EXPECT_TRUE(eventually([&] { return both_new_since(cut_main, cut_north); }, 60s)) << "no event of each hoist during the cut";
  const double cut_s = seconds_since(t_cut);
  const std::size_t during_cut = site_events(kMain) - cut_main + site_events(kNorth) - cut_north;
  ASSERT_TRUE(link.restore());

  // 2. Once the centre has caught up with the site (nothing in flight to lose in the kill but
  // what a crash loses anyway), kill the central broker for 60 s while alarms go on.
  auto caught_up = [&] { return deduplicate(at_centre->received()).keys == deduplicate(at_site.received()).keys; };
  ASSERT_TRUE(eventually([&] { return caught_up() && (std::this_thread::sleep_for(50ms), caught_up()); }, 60s))
      << "the centre did not catch up after the link came back\n" << central.log();
  const std::size_t kill_main = site_events(kMain), kill_north = site_events(kNorth);
  central.kill();
  centre_before = at_centre->received();
  at_centre.reset();
  std::this_thread::sleep_for(kOutage);
  const std::size_t outage_main = site_events(kMain) - kill_main, outage_north = site_events(kNorth) - kill_north;
  ASSERT_TRUE(central.start(&error)) << error;
  at_centre = std::make_unique<TestObserver>(central.port(), co);
  ASSERT_TRUE(at_centre->wait_ready(10s));
  EXPECT_TRUE(at_centre->session_present()) << "the central broker lost the SCADA session";

  // The logs are over by now (~40 s at x5); the daemons stop (status "offline", outbox flushed).
  EXPECT_EQ(r_main->wait_or_kill(120s), 0) << r_main->log();
  EXPECT_EQ(r_north->wait_or_kill(120s), 0) << r_north->log();
  const double replay_s = seconds_since(t_replay);
  d_main.signal(SIGTERM);
  d_north.signal(SIGTERM);
  EXPECT_EQ(d_main.wait_or_kill(20s), 0);
  EXPECT_EQ(d_north.wait_or_kill(20s), 0);

  auto centre_all = [&] {
    auto all = centre_before;
    for (auto& m : at_centre->received()) all.push_back(std::move(m));
    return all;
  };
  // Everything the site has, at the centre (bounded: the bridge's restart is 1 s).
  eventually([&] {
    const Deduplicated s = deduplicate(at_site.received()), c = deduplicate(centre_all());
    return s.keys == c.keys;
  }, 30s);
  const auto site_all = at_site.received();
  Deduplicated s = deduplicate(site_all), c = deduplicate(centre_all());

  // What the site received is what the daemons issued.
  std::map<std::string, std::string> installation;
  for (const Hoist* h : {&h_main, &h_north}) {
    const json f = parse(read_text(h->state_dir + "/installation.json"));
    ASSERT_TRUE(f.is_object()) << h->state_dir;
    installation[h->prefix] = f.value("installation_id", "");
    const std::string log = read_text(h->daemon_log);
    EXPECT_NE(log.find("stopped; 0 alarm events pending in the outbox"), std::string::npos) << log;
    const auto& events = s.first[h->prefix];
    ASSERT_FALSE(events.empty()) << h->prefix;
    std::uint64_t next_id = 1;
    for (const json& e : events) {
      EXPECT_EQ(e.value("installation_id", ""), installation[h->prefix]) << e.dump();
      EXPECT_EQ(e.value("run", 0), 1) << e.dump();
      if (e.contains("id")) {
        EXPECT_EQ(e["id"].get<std::uint64_t>(), next_id++) << h->prefix << ": " << e.dump();
      }
    }
  }
  EXPECT_NE(installation[kMain], installation[kNorth]);
  EXPECT_EQ(s.without_key, 0u);
  EXPECT_EQ(c.without_key, 0u);
  EXPECT_GT(outage_main, 0u) << "no event of main while the centre was down";
  EXPECT_GT(outage_north, 0u) << "no event of north while the centre was down";

  // Every event exactly once after deduplication, in the site's order, per hoist.
  for (const std::string& h : {kMain, kNorth}) {
    const auto& at_s = s.keys[h];
    const auto& at_c = c.keys[h];
    EXPECT_EQ(at_c, at_s) << h << ": " << at_c.size() << " events at the centre, " << at_s.size() << " at the site";
    std::vector<std::string> missing;
    for (const auto& k : at_s)
      if (std::find(at_c.begin(), at_c.end(), k) == at_c.end()) missing.push_back(k);
    EXPECT_TRUE(missing.empty()) << h << ": missing at the centre: " << missing.size() << ", first " << missing.front();
  }

  // The retained states at the centre equal the site's (the daemons stopped: nothing changes).
  const std::vector<std::string> kept = {kSite + "/+/status", kSite + "/+/alarm/#", kSite + "/+/prediction/#"};
  std::map<std::string, std::string> rs, rc;
  eventually([&] {
    rs = retained(site.port(), "site-retained-" + tag, kept);
    rc = retained(central.port(), "central-retained-" + tag, kept);
    return rs == rc;
  }, 20s);
  EXPECT_EQ(rs, rc) << diff(rs, rc);
  EXPECT_EQ(parse(rs[kMain + "/status"]).value("state", ""), "offline");
  EXPECT_EQ(parse(rs[kNorth + "/status"]).value("state", ""), "offline");
  std::size_t alarm_states = 0;
  for (const auto& [t, p] : rs) alarm_states += t.find("/alarm/") != std::string::npos ? 1 : 0;
  EXPECT_GT(alarm_states, 0u);

  std::cout << "[ fleet    ] events at the site: main " << s.keys[kMain].size() << ", north " << s.keys[kNorth].size()
            << "; at the centre " << centre_all().size() << " event and state messages, " << c.duplicates
            << " duplicate events dropped by the key\n"
            << "[ fleet    ] link cut " << cut_s << " s (" << during_cut << " events meanwhile); central outage "
            << std::chrono::duration<double>(kOutage).count() << " s (main " << outage_main << ", north "
            << outage_north << " events meanwhile); the replays were done " << replay_s << " s after their start\n"
            << "[ fleet    ] retained topics compared: " << rs.size() << " (" << alarm_states << " alarm states)\n"
            << "[ fleet    ] total " << seconds_since(t_start) << " s" << std::endl;
}

}  // namespace
}  // namespace catenary::test
