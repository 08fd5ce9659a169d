// The adapter on a site, against a real mosquitto on loopback: what the broker may send
// (Maximum Packet Size, retain handling, SUBACK reason codes), the inbox's byte bound, two
// clients with one id, a name server or a port that never answers, and the log of an outage.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include "mqtt_test_util.h"
#include "resolver.h"

namespace catenary::test {
namespace {

// Lines of the captured log at warning level that contain `text`.
std::size_t warnings(const CapturingLogger& log, const std::string& text) {
  std::size_t n = 0;
  for (const auto& line : log.ring->last_formatted())
    if (line.find("[warning]") != std::string::npos && line.find(text) != std::string::npos) ++n;
  return n;
}

class MqttHardeningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    std::string error;
    ASSERT_TRUE(broker.start(&error)) << error;
  }
  MosquittoBroker broker;
  CapturingLogger log{"hardening-test"};
  Recorder rec;
};

// max_payload_bytes 100 + packet_overhead_bytes 64: the client announces a Maximum Packet
// Size of 164. A PUBLISH's size as the broker counts it is its remaining length plus the
// bytes of that length: for topic "cap/in" (2 + 6), packet id (2), no properties (1) and a
// payload of 150 bytes, 161 + 2 = 163 <= 164: sent, and dropped by the client as over 100.
// A 1000-byte payload is never sent: the broker drops it and says so in its log.
TEST_F(MqttHardeningTest, TheBrokerSendsNothingOverTheMaximumPacketSize) {
  auto o = client_options(broker.port(), "maxpacket-client");
  o.subscriptions = {{"cap/in", 1}};
  o.max_payload_bytes = 100;
  o.packet_overhead_bytes = 64;
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  TestObserver pub(broker.port(), "maxpacket-pub");
  ASSERT_TRUE(eventually([&] { return pub.publish("cap/in", std::string(1000, 'x')) == 0; },
                         kMessageWait));
  EXPECT_EQ(pub.publish("cap/in", std::string(150, 'z')), 0);
  EXPECT_EQ(pub.publish("cap/in", std::string(100, 'y')), 0);
  const auto m = client.pop_message(kMessageWait);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->payload, std::string(100, 'y'));
  EXPECT_FALSE(client.pop_message(200ms));
  EXPECT_EQ(client.stats().dropped_oversize, 1u) << "only the 150-byte payload was read";
  {
    std::lock_guard lock(rec.mu);
    ASSERT_EQ(rec.dropped.size(), 1u);
    EXPECT_EQ(rec.dropped[0].payload_bytes, 150u);
  }
  EXPECT_TRUE(eventually([&] { return broker.log().find("Dropping too large outgoing PUBLISH") !=
                                      std::string::npos; },
                         kMessageWait))
      << broker.log();
}

TEST_F(MqttHardeningTest, TheInboxIsBoundedInBytesAsWellAsInMessages) {
  auto o = client_options(broker.port(), "inbox-bytes-client");
  o.subscriptions = {{"ib/in", 1}};
  o.max_payload_bytes = 400;
  o.inbox_max_bytes = 1000;  // two messages of 5 + 400 bytes fit, a third does not
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  TestObserver pub(broker.port(), "inbox-bytes-pub");
  ASSERT_TRUE(eventually([&] { return pub.publish("ib/in", std::string(400, 'a')) == 0; },
                         kMessageWait));
  EXPECT_EQ(pub.publish("ib/in", std::string(400, 'b')), 0);
  EXPECT_EQ(pub.publish("ib/in", std::string(400, 'c')), 0);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(rec.mu);
    return rec.dropped.size() == 1;  // on_dropped runs after the counter moved
  }, kMessageWait));
  EXPECT_EQ(client.stats().dropped_inbox_full, 1u);
  {
    std::lock_guard lock(rec.mu);
    ASSERT_EQ(rec.dropped.size(), 1u);
    EXPECT_EQ(rec.dropped[0].reason, "inbox full (inbox_max_bytes 1000: 810 bytes waiting)");
  }
  ASSERT_EQ(client.pop_message(kMessageWait).value_or(mqtt::Message{}).payload[0], 'a');
  // Room again: the next one is taken.
  EXPECT_EQ(pub.publish("ib/in", std::string(400, 'd')), 0);
  ASSERT_EQ(client.pop_message(kMessageWait).value_or(mqtt::Message{}).payload[0], 'b');
  ASSERT_EQ(client.pop_message(kMessageWait).value_or(mqtt::Message{}).payload[0], 'd');
  EXPECT_EQ(client.stats().messages_in, 3u);
}

// MQTT 5 (retain as published off): a message has retain set only when the broker sends it
// because a subscription was made; a live one never, even when published retained.
TEST_F(MqttHardeningTest, RetainFlagAndDoNotSendRetainedForCommandFilters) {
  TestObserver pub(broker.port(), "retain-pub");
  ASSERT_EQ(pub.publish("site/status", "kept", 1, true), 16);  // no subscriber yet
  ASSERT_EQ(pub.publish("site/cmd/ack", "an old command", 1, true), 16);
  auto o = client_options(broker.port(), "retain-client");
  o.subscriptions = {{"site/status", 1},
                     {"site/cmd/#", 1, mqtt::RetainHandling::kDoNotSend}};
  std::atomic<int> subacks{0};
  auto h = rec.handlers();
  h.on_subscribed = [&](const mqtt::SubscribeResult&) { ++subacks; };
  mqtt::MqttClient client(o, h, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  const auto retained = client.pop_message(kMessageWait);
  ASSERT_TRUE(retained);
  EXPECT_EQ(retained->topic, "site/status");
  EXPECT_EQ(retained->payload, "kept");
  EXPECT_TRUE(retained->retain);
  // The broker sends retained messages before the SUBACK: once both SUBACKs are in, the
  // retained command would have come.
  ASSERT_TRUE(eventually([&] { return subacks == 2; }, kMessageWait));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(pub.publish("site/cmd/ack", "a live command", 1, true), 0);
  EXPECT_EQ(pub.publish("site/status", "live", 1, false), 0);
  const auto a = client.pop_message(kMessageWait);
  const auto b = client.pop_message(kMessageWait);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->payload, "a live command") << "the retained command was sent";
  EXPECT_FALSE(a->retain);
  EXPECT_EQ(b->payload, "live");
  EXPECT_FALSE(b->retain);
}

// kSendIfNew: a second run of the client resumes its session, resubscribes (its first
// connection in the process) and gets no retained message again; kSendOnSubscribe does.
TEST_F(MqttHardeningTest, SendRetainedIfNewSkipsThemWhenTheSubscriptionExists) {
  TestObserver pub(broker.port(), "ifnew-pub");
  ASSERT_EQ(pub.publish("n/a", "retained-a", 1, true), 16);
  ASSERT_EQ(pub.publish("s/a", "retained-s", 1, true), 16);
  auto o = client_options(broker.port(), "ifnew-client");
  o.subscriptions = {{"n/#", 1, mqtt::RetainHandling::kSendIfNew},
                     {"s/#", 1, mqtt::RetainHandling::kSendOnSubscribe}};
  for (int run = 0; run < 2; ++run) {
    std::atomic<int> subacks{0};
    mqtt::Handlers h;
    h.on_subscribed = [&](const mqtt::SubscribeResult&) { ++subacks; };
    mqtt::MqttClient client(o, h, log.logger);
    ASSERT_TRUE(client.start(nullptr));
    ASSERT_TRUE(eventually([&] { return subacks == 2; }, kConnectWait)) << "run " << run;
    std::this_thread::sleep_for(200ms);
    std::vector<std::string> got;
    while (auto m = client.pop_message(100ms)) got.push_back(m->payload);
    std::sort(got.begin(), got.end());
    if (run == 0)
      EXPECT_EQ(got, (std::vector<std::string>{"retained-a", "retained-s"}));
    else
      EXPECT_EQ(got, std::vector<std::string>{"retained-s"}) << "the session was resumed";
  }
}

// A broker that lets anonymous clients subscribe to site/in/# only (the dynamic security
// plugin: mosquitto 2.0's acl_file never refuses a SUBSCRIBE, it filters at delivery): the
// SUBSCRIBE to site/cmd/# is answered with reason 0x87 (not authorized), and the client says
// so instead of waiting in silence for commands that will never come.
TEST(MqttSuback, ARefusedFilterIsReportedWithItsReasonCode) {
  SKIP_WITHOUT_BROKER();
  CATENARY_REQUIRE(std::filesystem::exists(MosquittoBroker::dynamic_security_plugin()),
                   "mosquitto's dynamic security plugin " << MosquittoBroker::dynamic_security_plugin());
  BrokerOptions bo;
  bo.dynamic_security = R"({
    "defaultACLAccess": {"publishClientSend": true, "publishClientReceive": true,
                         "subscribe": false, "unsubscribe": true},
    "clients": [],
    "groups": [{"groupname": "anonymous", "roles": [{"rolename": "reader"}]}],
    "roles": [{"rolename": "reader",
               "acls": [{"acltype": "subscribePattern", "topic": "site/in/#", "allow": true}]}],
    "anonymousGroup": "anonymous"
  })";
  MosquittoBroker broker(bo);
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  CapturingLogger log("suback-test");
  std::mutex mu;
  std::vector<mqtt::SubscribeResult> results;
  mqtt::Handlers h;
  h.on_subscribed = [&](const mqtt::SubscribeResult& r) {
    std::lock_guard lock(mu);
    results.push_back(r);
  };
  auto o = client_options(broker.port(), "suback-client");
  o.subscriptions = {{"site/in/#", 1}, {"site/cmd/#", 1, mqtt::RetainHandling::kDoNotSend}};
  mqtt::MqttClient client(o, h, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mu);
    return results.size() == 2;
  }, kConnectWait)) << broker.log();
  std::lock_guard lock(mu);
  std::sort(results.begin(), results.end(),
            [](const auto& a, const auto& b) { return a.filter < b.filter; });
  EXPECT_EQ(results[0].filter, "site/cmd/#");
  EXPECT_EQ(results[0].reason_code, 0x87);
  EXPECT_FALSE(results[0].granted());
  EXPECT_EQ(results[1].filter, "site/in/#");
  EXPECT_EQ(results[1].reason_code, 1);  // QoS 1 granted
  EXPECT_TRUE(results[1].granted());
  EXPECT_EQ(client.stats().subscriptions_refused, 1u);
  EXPECT_TRUE(log.contains("the broker refused the subscription to site/cmd/#: Not authorized "
                           "(reason 135)"));
}

// Two clients with one client id: each CONNACK makes the broker close the other's
// connection (the session is taken over). With backoff 0.1 s doubling to 1.6 s and
// stable_connection_s 5 s, no connection lasts 5 s while they flap (the other comes back
// within 1.6 s), so neither backoff starts again: each client connects at most once per
// delay, 0.1 + 0.2 + 0.4 + 0.8 + 1.6 + 1.6 = 4.7 s for its first six reconnects, so at most
// 7 connections each (14 both) in the first 6 s; from then on, the delays at the cap, at most
// one per 1.6 s each: 2 x (6 / 1.6 + 1) = 9.5, so 9 in the next 6 s. Counted twice: by the
// clients (Stats::connects) and by the broker (its log has a line per accepted CONNECT).
// Started again at every CONNACK (the former behaviour) one takes the session back every
// 0.1 s: about 60 per 6 s.
std::size_t broker_connections(const MosquittoBroker& broker, const std::string& client_id) {
  const std::string log = broker.log(), what = "New client connected from ";
  std::size_t n = 0;
  for (std::size_t at = log.find(what); at != std::string::npos; at = log.find(what, at + 1)) {
    const std::size_t end = log.find('\n', at);
    if (log.substr(at, end - at).find(" as " + client_id + " ") != std::string::npos) ++n;
  }
  return n;
}

TEST_F(MqttHardeningTest, TwoClientsWithOneIdBackOffInsteadOfFlapping) {
  auto o = client_options(broker.port(), "twin");
  o.backoff = {0.1, 1.6, 0.0, 1};
  o.stable_connection_s = 5;
  mqtt::MqttClient a(o, {}, log.logger), b(o, {}, log.logger);
  ASSERT_TRUE(a.start(nullptr));
  ASSERT_TRUE(eventually([&] { return a.connected(); }, kConnectWait));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(b.start(nullptr));
  std::this_thread::sleep_until(t0 + 6s);
  const auto sa = a.stats(), sb = b.stats();
  const std::size_t at_6s = broker_connections(broker, "twin");
  std::this_thread::sleep_until(t0 + 12s);
  const std::size_t at_12s = broker_connections(broker, "twin");
  a.stop();
  b.stop();
  std::cout << "[ twins    ] connections a " << sa.connects << ", b " << sb.connects << " in 6 s; broker: "
            << at_6s << " in 6 s, " << at_12s - at_6s << " in the next 6 s\n";
  EXPECT_GE(sa.connects + sb.connects, 4u) << "they did take the session from each other";
  EXPECT_LE(sa.connects + sb.connects, 14u);
  EXPECT_GE(at_6s, 4u) << broker.log();
  EXPECT_LE(at_6s, 14u);
  EXPECT_GE(at_12s - at_6s, 2u) << "they went on taking the session from each other";
  EXPECT_LE(at_12s - at_6s, 9u) << "more connections than the backoff's cap allows";
  EXPECT_GE(sa.disconnects, 1u);
  EXPECT_GE(sa.attempts_in_outage + sb.attempts_in_outage, 4u) << "no connection was stable";
  // mosquitto 2.0.11 closes the old connection without a DISCONNECT (0x8E comes with 2.1).
  EXPECT_TRUE(log.contains("connection lost"));
}

TEST_F(MqttHardeningTest, AConnectionUpForStableConnectionSEndsTheOutage) {
  auto o = client_options(broker.port(), "stable-client");
  o.stable_connection_s = 0.5;
  mqtt::MqttClient client(o, {}, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  EXPECT_FALSE(client.stats().next_attempt);
  ASSERT_TRUE(eventually([&] { return client.stats().attempts_in_outage == 0; }, kConnectWait));
}

// Progress sampled every 100 ms over `span`: true when it moved in every 500 ms window.
bool progress_keeps_moving(const mqtt::MqttClient& client, std::chrono::milliseconds span) {
  const auto end = std::chrono::steady_clock::now() + span;
  std::uint64_t last = client.progress();
  auto last_move = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(100ms);
    const auto p = client.progress();
    const auto now = std::chrono::steady_clock::now();
    if (p != last) {
      last = p;
      last_move = now;
    } else if (now - last_move > 500ms) {
      return false;
    }
  }
  return true;
}

// A name server that never answers, simulated by a resolve function that sleeps 30 s (what
// getaddrinfo does with a silent server and a long resolver timeout): the attempt gives up
// after connect_timeout_s, the network thread keeps iterating (the watchdog sees progress),
// one lookup runs however many attempts wait for it, and stop() is prompt.
TEST(MqttSlowNetwork, ANameServerThatNeverAnswersDoesNotStopProgress) {
  auto calls = std::make_shared<std::atomic<int>>(0);
  mqtt::detail::ScopedResolveFunction hang([calls](const std::string&, int) {
    ++*calls;
    std::this_thread::sleep_for(30s);
    return mqtt::detail::Resolution{{}, "too late"};
  });
  CapturingLogger log("dns-test");
  auto o = client_options(1883, "dns-client");
  o.host = "broker.invalid";
  o.connect_timeout_s = 1;
  mqtt::MqttClient client(o, {}, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  EXPECT_TRUE(progress_keeps_moving(client, 3s));
  EXPECT_GE(client.stats().connect_failures, 2u);
  EXPECT_EQ(calls->load(), 1);
  EXPECT_TRUE(log.contains("cannot resolve broker.invalid: no answer within connect_timeout_s 1 s"));
  const auto t0 = std::chrono::steady_clock::now();
  client.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

// A name found by the resolver (here a stand-in that answers the broker's loopback address)
// is connected to by its address.
TEST(MqttSlowNetwork, ANameIsConnectedToAtTheAddressTheResolverFound) {
  SKIP_WITHOUT_BROKER();
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start(nullptr));
  mqtt::detail::ScopedResolveFunction site_dns([](const std::string& host, int) {
    return host == "broker.site" ? mqtt::detail::Resolution{{"127.0.0.1"}, {}}
                                 : mqtt::detail::Resolution{{}, "Name or service not known"};
  });
  CapturingLogger log("name-test");
  auto o = client_options(broker.port(), "name-client");
  o.host = "broker.site";
  mqtt::MqttClient client(o, {}, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();
  EXPECT_TRUE(log.contains("broker.site:" + std::to_string(broker.port()) + " (127.0.0.1): connected"));
}

// A port that never answers: a loopback listener with a backlog of 0 whose one slot is taken
// by a connection nobody accepts drops every further SYN, so a connect to it stays pending
// (as to a silent host). The attempt gives up after connect_timeout_s; progress moves.
TEST(MqttSlowNetwork, APortThatNeverAnswersDoesNotStopProgress) {
  const int listener = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  ASSERT_EQ(bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(listen(listener, 0), 0);
  ASSERT_EQ(getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const int filler = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_EQ(connect(filler, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  struct Closer {
    int a, b;
    ~Closer() {
      close(a);
      close(b);
    }
  } closer{listener, filler};

  CapturingLogger log("silent-port-test");
  auto o = client_options(ntohs(addr.sin_port), "silent-port-client");
  o.connect_timeout_s = 1;
  mqtt::MqttClient client(o, {}, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  EXPECT_TRUE(progress_keeps_moving(client, 3s));
  EXPECT_FALSE(client.connected());
  EXPECT_GE(client.stats().connect_failures, 1u);
  EXPECT_TRUE(log.contains("no CONNACK within connect_timeout_s 1 s"));
  const auto t0 = std::chrono::steady_clock::now();
  client.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

// Issue 17: started with no broker, the client said "cannot connect: Connection refused" once
// and then nothing, as if hung. Now the first failure is logged at once, its repeats go to
// debug, and a line with the attempts, the last error and the next attempt comes at most every
// outage_log_interval_s (1 s here: over 3.5 s, 2 to 4 of them, for about 10 attempts).
TEST(MqttOutageLog, WithoutABrokerTheStateIsLoggedAtABoundedRate) {
  SKIP_WITHOUT_BROKER();
  MosquittoBroker broker;  // its port, not started yet
  CapturingLogger log("outage-test");
  auto o = client_options(broker.port(), "outage-client");
  o.backoff = {0.1, 0.4, 0.0, 1};
  o.outage_log_interval_s = 1;
  o.stable_connection_s = 0.5;
  mqtt::MqttClient client(o, {}, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  std::this_thread::sleep_for(3500ms);
  const std::string where = "127.0.0.1:" + std::to_string(broker.port());
  EXPECT_EQ(warnings(log, where + ": cannot connect: Connection refused"), 1u);
  const std::size_t lines = warnings(log, where + ": not connected for ");
  EXPECT_GE(lines, 2u);
  EXPECT_LE(lines, 4u);
  EXPECT_TRUE(log.contains("attempts; last error: Connection refused; next attempt in"));
  const auto s = client.stats();
  EXPECT_GE(s.attempts_in_outage, 5u);
  EXPECT_EQ(s.attempts_in_outage, s.connect_attempts);
  ASSERT_TRUE(s.next_attempt || s.connect_attempts > s.connect_failures);  // or one under way
  if (s.next_attempt) {
    EXPECT_LE(*s.next_attempt, std::chrono::steady_clock::now() + 500ms);
  }

  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();
  ASSERT_TRUE(eventually([&] { return client.stats().attempts_in_outage == 0; }, kConnectWait));
  const std::size_t after = warnings(log, where + ": not connected for ");
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(warnings(log, where + ": not connected for "), after) << "connected: no outage line";
}

}  // namespace
}  // namespace catenary::test
