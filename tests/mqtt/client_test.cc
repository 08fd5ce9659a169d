// MqttClient against a real broker on loopback: delivery, status, will, sessions, ACLs and
// the payload cap.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "catenary/mqtt/password_file.h"
#include "mqtt_test_util.h"

namespace catenary::test {
namespace {

const std::string kStatus = "catenary/test/main/status";
const std::string kOnline = R"({"state":"online"})";
const std::string kOffline = R"({"state":"offline"})";

mqtt::Options with_status(mqtt::Options o) {
  o.will = mqtt::Will{kStatus, kOffline, 1, true};
  o.online_payload = kOnline;
  return o;
}

class MqttClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    std::string error;
    ASSERT_TRUE(broker.start(&error)) << error;
  }
  MosquittoBroker broker;
  CapturingLogger log{"client-test"};
  Recorder rec;
};

TEST_F(MqttClientTest, Qos1RoundTripIsDeliveredBothWaysAndAcknowledgedByMid) {
  auto o = client_options(broker.port(), "rt-client");
  o.subscriptions = {{"rt/in/#", 1}};
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  std::string error;
  ASSERT_TRUE(client.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();

  TestObserver obs(broker.port(), "rt-observer");
  ASSERT_TRUE(obs.subscribe("rt/out/#"));
  const mqtt::PublishResult r = client.publish("rt/out/a", "hello", 1, false);
  ASSERT_TRUE(r.accepted()) << r.error;
  EXPECT_EQ(r.status, mqtt::PublishResult::Status::kSent);
  const auto got = obs.wait_for_topic("rt/out/a", kMessageWait);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->payload, "hello");
  EXPECT_EQ(got->qos, 1);
  ASSERT_TRUE(eventually([&] { return rec.delivery(r.mid).has_value(); }, kMessageWait));
  EXPECT_TRUE(std::get<1>(*rec.delivery(r.mid)));

  // The subscription was made by the client itself on connect.
  ASSERT_TRUE(eventually([&] { return obs.publish("rt/in/x", "world") == 0; }, kMessageWait));
  const auto in = client.pop_message(kMessageWait);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->topic, "rt/in/x");
  EXPECT_EQ(in->payload, "world");
  EXPECT_EQ(in->qos, 1);
  EXPECT_FALSE(in->retain);

  const mqtt::Stats s = client.stats();
  EXPECT_EQ(s.connects, 1u);
  EXPECT_EQ(s.messages_out, 1u);
  EXPECT_EQ(s.delivered, 1u);
  EXPECT_EQ(s.messages_in, 1u);
  EXPECT_GT(client.progress(), 0u);
}

// A burst of 1 kB messages (a sensor block's size) at `qos`, and the loop iterations the client
// took to read it. mosquitto_loop reads one QoS 0 packet per call, so reading message by message
// (read_interval_ms 0) takes at least one iteration per message; batched reads take one per
// read_interval_ms of the burst's span (a few) plus the iterations publishes cause (none
// here: the PUBACKs of a QoS 1 burst are written by the iteration that read it). Every
// message arrives, in order, either way.
std::uint64_t iterations_for_burst(int port, int read_interval_ms, int messages, int qos = 0) {
  auto o = client_options(port, "burst-" + std::to_string(read_interval_ms) + "-" + std::to_string(qos));
  o.subscriptions = {{"burst/#", qos}};
  o.read_interval_ms = read_interval_ms;
  Recorder rec;
  CapturingLogger log{"burst"};
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  EXPECT_TRUE(client.start(nullptr));
  EXPECT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  TestObserver obs(port, "burst-sender-" + std::to_string(read_interval_ms) + "-" + std::to_string(qos));
  // The subscription is in place once a probe comes through.
  EXPECT_TRUE(eventually([&] {
    obs.publish("burst/probe", "p", 0);
    auto m = client.pop_message(std::chrono::milliseconds(100));
    return m && m->topic == "burst/probe";
  }, kMessageWait));
  while (client.pop_message(std::chrono::milliseconds(200))) {}
  const std::string block(1000, 'x');  // about one sensor block
  const std::uint64_t before = client.progress();
  for (int i = 0; i < messages; ++i) obs.publish("burst/" + std::to_string(i), block, qos);
  for (int i = 0; i < messages; ++i) {
    auto m = client.pop_message(kMessageWait);
    if (!m) {
      ADD_FAILURE() << "message " << i << " of " << messages << " did not arrive";
      return 0;
    }
    EXPECT_EQ(m->topic, "burst/" + std::to_string(i));
  }
  return client.progress() - before;
}

TEST_F(MqttClientTest, BatchedReadsTakeABurstInFewIterationsAndLoseNothing) {
  constexpr int kMessages = 500;
  const std::uint64_t one_by_one = iterations_for_burst(broker.port(), 0, kMessages);
  const std::uint64_t batched = iterations_for_burst(broker.port(), 50, kMessages);
  // One iteration per message, but the one that read the last may not have counted itself yet
  // when the last message is popped.
  EXPECT_GE(one_by_one, std::uint64_t(kMessages - 1)) << "batched: " << batched;
  // The burst is sent within about a second even on a loaded machine: 20 intervals of 50 ms
  // and the wait for the last message; a quarter of the messages bounds that with room.
  EXPECT_LT(batched, std::uint64_t(kMessages / 4)) << "one by one: " << one_by_one;
}

// At QoS 1 every message read queues a PUBACK. libmosquitto's own loop is woken by its socket
// pair once per packet queued and takes one wakeup per call: it went round once more per
// message after each batch. The batched loop writes the batch's PUBACKs at once.
TEST_F(MqttClientTest, BatchedReadsOfAQos1BurstWriteItsAcknowledgementsInFewIterations) {
  constexpr int kMessages = 500;
  const std::uint64_t batched = iterations_for_burst(broker.port(), 50, kMessages, 1);
  EXPECT_LT(batched, std::uint64_t(kMessages / 4));
}

// A client whose batched loop sleeps a whole second between reads (read_interval_ms and
// loop_timeout_ms 1000), connected: a publish that waited for that sleep would show.
std::unique_ptr<mqtt::MqttClient> slow_loop_client(int port, const std::string& id, Recorder& rec,
                                                   CapturingLogger& log) {
  auto o = client_options(port, id);
  o.read_interval_ms = 1000;
  o.loop_timeout_ms = 1000;
  auto client = std::make_unique<mqtt::MqttClient>(o, rec.handlers(), log.logger);
  EXPECT_TRUE(client->start(nullptr));
  EXPECT_TRUE(eventually([&] { return client->connected(); }, kConnectWait));
  return client;
}

// Batched, the loop sleeps up to min(read_interval_ms, loop_timeout_ms); a publish from another
// thread must not wait for that. At 1000 ms a publish that waited for the loop's timeout would
// arrive up to 1 s later (each of the five about 0.86 s here, without the wakeup); woken, each
// is written at once (a few ms; 300 ms leaves room for a loaded machine).
TEST_F(MqttClientTest, BatchedReadsStillWriteAPublishAtOnce) {
  const auto owned = slow_loop_client(broker.port(), "batched-publisher", rec, log);
  ASSERT_TRUE(owned->connected());
  mqtt::MqttClient& client = *owned;
  TestObserver obs(broker.port(), "batched-observer");
  ASSERT_TRUE(obs.subscribe("batched/out/#"));
  for (int i = 0; i < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(137));  // another phase of the loop's sleep
    const auto sent = std::chrono::steady_clock::now();
    const std::string topic = "batched/out/" + std::to_string(i);
    ASSERT_TRUE(client.publish(topic, "x", 1, false).accepted());
    ASSERT_TRUE(obs.wait_for_topic(topic, kMessageWait)) << topic;
    EXPECT_LT(std::chrono::steady_clock::now() - sent, std::chrono::milliseconds(300)) << topic;
  }
}

// Publishes inside a WakeupBatch wake the loop once, when it ends: all of them then go at
// once (without that wakeup they would wait for the loop's 1 s timeout, as above).
TEST_F(MqttClientTest, PublishesOfAWakeupBatchGoWhenItEnds) {
  const auto owned = slow_loop_client(broker.port(), "batch-publisher", rec, log);
  ASSERT_TRUE(owned->connected());
  mqtt::MqttClient& client = *owned;
  TestObserver obs(broker.port(), "batch-observer");
  ASSERT_TRUE(obs.subscribe("batch/out/#"));
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(std::chrono::milliseconds(137));
    std::chrono::steady_clock::time_point ended;
    {
      const mqtt::MqttClient::WakeupBatch batch(client);
      for (int i = 0; i < 5; ++i)
        ASSERT_TRUE(client.publish("batch/out/" + std::to_string(round) + "/" + std::to_string(i), "x", 1, false).accepted());
      ended = std::chrono::steady_clock::now();
    }
    const std::string last = "batch/out/" + std::to_string(round) + "/4";
    ASSERT_TRUE(obs.wait_for_topic(last, kMessageWait)) << last;
    EXPECT_LT(std::chrono::steady_clock::now() - ended, std::chrono::milliseconds(300)) << last;
    for (int i = 0; i < 5; ++i) EXPECT_EQ(obs.count("batch/out/" + std::to_string(round) + "/" + std::to_string(i)), 1u);
  }
}

TEST_F(MqttClientTest, NoMatchingSubscribersIsStillASuccessfulDelivery) {
  mqtt::MqttClient client(client_options(broker.port(), "nosub-client"), rec.handlers(),
                          log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  const auto r = client.publish("nobody/listens", "x", 1, false);
  ASSERT_TRUE(r.accepted());
  ASSERT_TRUE(eventually([&] { return rec.delivery(r.mid).has_value(); }, kMessageWait));
  EXPECT_EQ(*rec.delivery(r.mid), std::make_tuple(r.mid, true, 16));
}

TEST_F(MqttClientTest, RetainedStatusIsOnlineWhileConnectedAndOfflineAfterStop) {
  {
    mqtt::MqttClient client(with_status(client_options(broker.port(), "status-client")),
                            rec.handlers(), log.logger);
    ASSERT_TRUE(client.start(nullptr));
    ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
    EXPECT_EQ(retained_payload(broker.port(), kStatus, kMessageWait).value_or("none"), kOnline);
    client.stop();
    EXPECT_FALSE(client.connected());
    EXPECT_EQ(retained_payload(broker.port(), kStatus, kMessageWait).value_or("none"), kOffline);
    // The offline status is the client's own message, acknowledged before the disconnect.
    EXPECT_FALSE(log.contains("was not acknowledged"));
  }
  // stop() twice (explicit, then the destructor) is harmless.
}

// The will: a client process killed with SIGKILL sends no DISCONNECT, the broker publishes
// the retained "offline" will for it.
TEST_F(MqttClientTest, WillSetsStatusOfflineWhenTheProcessDiesUncleanly) {
  const int port = broker.port();
  // Fork before this process has other threads; the child only runs a client.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto quiet = std::make_shared<spdlog::logger>("child", std::make_shared<spdlog::sinks::null_sink_mt>());
    mqtt::MqttClient c(with_status(client_options(port, "will-client")), {}, quiet);
    if (!c.start(nullptr)) _exit(3);
    for (;;) pause();
  }
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  } reaper{child};

  ASSERT_TRUE(eventually(
      [&] { return retained_payload(port, kStatus, 200ms).value_or("") == kOnline; }, kConnectWait))
      << broker.log();
  ASSERT_EQ(kill(child, SIGKILL), 0);
  EXPECT_TRUE(eventually(
      [&] { return retained_payload(port, kStatus, 200ms).value_or("") == kOffline; }, kMessageWait))
      << broker.log();
}

// A persistent session: the session expiry goes with the first CONNECT and with every
// reconnect, so messages published while the client is away are kept for it.
TEST(MqttClientSession, MessagesPublishedWhileOfflineArriveAfterReconnect) {
  SKIP_WITHOUT_BROKER();
  BrokerOptions bo;
  bo.persistence = true;
  MosquittoBroker broker(bo);
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  CapturingLogger log("session-test");
  Recorder rec;
  auto o = client_options(broker.port(), "session-client");
  o.subscriptions = {{"session/in", 1}};
  {
    mqtt::MqttClient client(o, rec.handlers(), log.logger);
    ASSERT_TRUE(client.start(nullptr));
    ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
    {
      TestObserver pub(broker.port(), "session-pub");
      ASSERT_TRUE(eventually([&] { return pub.publish("session/in", "first") == 0; }, kMessageWait));
    }
    ASSERT_TRUE(client.pop_message(kMessageWait));
    // A broker restart: the session was saved and is resumed by the reconnect.
    ASSERT_TRUE(broker.restart(&error)) << error;
    ASSERT_TRUE(eventually([&] { return rec.connect_count() == 2; }, kConnectWait)) << broker.log();
    EXPECT_TRUE(rec.connects.at(1)) << "session not present after the broker restart";
    client.stop();  // a clean disconnect keeps a session whose expiry is > 0
  }
  {
    TestObserver pub(broker.port(), "session-pub2");
    EXPECT_EQ(pub.publish("session/in", "while-away-1"), 0);  // 0: a subscriber (offline) exists
    EXPECT_EQ(pub.publish("session/in", "while-away-2"), 0);
  }
  Recorder rec2;
  mqtt::MqttClient again(o, rec2.handlers(), log.logger);
  ASSERT_TRUE(again.start(nullptr));
  const auto m1 = again.pop_message(kMessageWait);
  const auto m2 = again.pop_message(kMessageWait);
  ASSERT_TRUE(m1 && m2);
  EXPECT_EQ(m1->payload, "while-away-1");
  EXPECT_EQ(m2->payload, "while-away-2");
  ASSERT_EQ(rec2.connect_count(), 1u);
  EXPECT_TRUE(rec2.connects.at(0));
}

TEST(MqttClientAuth, PasswordFromFileAuthenticatesAndAclDenialIsReportedAsFailed) {
  SKIP_WITHOUT_BROKER();
  CATENARY_REQUIRE_PROGRAM("mosquitto_passwd");
  BrokerOptions bo;
  bo.allow_anonymous = false;
  bo.users = {{"catenaryd", "hoist-pw"}};
  bo.acl = "user catenaryd\ntopic readwrite catenary/ok/#\ntopic read catenary/ro/#\n";
  MosquittoBroker broker(bo);
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  TempDir secrets("catenary-secret");
  {
    std::ofstream(secrets.file("mqtt-password")) << "hoist-pw\n";
  }
  CapturingLogger log("acl-test");
  Recorder rec;
  auto o = client_options(broker.port(), "acl-client");
  o.username = "catenaryd";
  o.password = mqtt::read_password_file(secrets.file("mqtt-password"), &error).value_or("");
  ASSERT_EQ(o.password, "hoist-pw") << error;
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();

  const auto denied = client.publish("catenary/ro/x", "no", 1, false);
  const auto allowed = client.publish("catenary/ok/x", "yes", 1, false);
  ASSERT_TRUE(denied.accepted() && allowed.accepted());
  ASSERT_TRUE(eventually([&] { return rec.delivery(denied.mid) && rec.delivery(allowed.mid); },
                         kMessageWait));
  EXPECT_EQ(*rec.delivery(denied.mid), std::make_tuple(denied.mid, false, 0x87));
  EXPECT_TRUE(std::get<1>(*rec.delivery(allowed.mid)));
  EXPECT_EQ(client.stats().publish_failures, 1u);
  EXPECT_TRUE(log.contains("the broker refused message"));
}

TEST(MqttClientAuth, WrongPasswordIsRefusedWithTheReasonAndRetried) {
  SKIP_WITHOUT_BROKER();
  CATENARY_REQUIRE_PROGRAM("mosquitto_passwd");
  BrokerOptions bo;
  bo.allow_anonymous = false;
  bo.users = {{"catenaryd", "right"}};
  MosquittoBroker broker(bo);
  ASSERT_TRUE(broker.start(nullptr));
  CapturingLogger log("badpw-test");
  auto o = client_options(broker.port(), "badpw-client");
  o.username = "catenaryd";
  o.password = "wrong";
  mqtt::MqttClient client(o, {}, log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.stats().connect_failures >= 2; }, kConnectWait));
  EXPECT_FALSE(client.connected());
  // mosquitto 2.0.11 answers a wrong password with reason 135 (not authorized).
  EXPECT_TRUE(log.contains("the broker refused the connection: Not authorized (reason 135)"))
      << "the log should give the CONNACK reason";
}

TEST_F(MqttClientTest, OversizePayloadIsDroppedCountedAndTheNextMessageStillArrives) {
  auto o = client_options(broker.port(), "cap-client");
  o.subscriptions = {{"cap/in", 1}};
  o.max_payload_bytes = 100;
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  TestObserver pub(broker.port(), "cap-pub");
  ASSERT_TRUE(eventually([&] { return pub.publish("cap/in", std::string(1000, 'x')) == 0; },
                         kMessageWait));
  EXPECT_EQ(pub.publish("cap/in", std::string(100, 'y')), 0);
  const auto m = client.pop_message(kMessageWait);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->payload, std::string(100, 'y'));
  EXPECT_EQ(client.stats().dropped_oversize, 1u);
  EXPECT_EQ(client.stats().messages_in, 1u);
  std::lock_guard lock(rec.mu);
  ASSERT_EQ(rec.dropped.size(), 1u);
  EXPECT_EQ(rec.dropped[0].topic, "cap/in");
  EXPECT_EQ(rec.dropped[0].payload_bytes, 1000u);
  EXPECT_EQ(rec.dropped[0].reason, "payload of 1000 bytes exceeds max_payload_bytes 100");
}

}  // namespace
}  // namespace catenary::test
