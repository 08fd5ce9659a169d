// Faults the network thread must survive on its own: the broker killed and restarted, down
// at start, frozen. Each test asserts that messages flow again afterwards, reading each packet
// as it comes (read_interval_ms 0, libmosquitto's loop) and in batches (50, the daemon's
// setting: the client's own loop over plain TCP).
#include <gtest/gtest.h>

#include <thread>

#include "mqtt_test_util.h"

namespace catenary::test {
namespace {

// Publishes to the client's subscribed topic until one arrives, and from the client to an
// observer: messages flow both ways.
void expect_flow(MosquittoBroker& broker, mqtt::MqttClient& client, const std::string& tag) {
  TestObserver obs(broker.port(), "flow-" + tag);
  ASSERT_TRUE(obs.subscribe("fault/out/#")) << broker.log();
  const auto r = client.publish("fault/out/" + tag, tag, 1, false);
  ASSERT_TRUE(r.accepted()) << r.error;
  EXPECT_TRUE(obs.wait_for_topic("fault/out/" + tag, kMessageWait)) << tag;
  ASSERT_TRUE(eventually([&] { return obs.publish("fault/in", tag) == 0; }, kMessageWait)) << tag;
  std::optional<mqtt::Message> m;
  while ((m = client.pop_message(kMessageWait)) && m->payload != tag) {
  }
  EXPECT_TRUE(m) << "no message in after " << tag;
}

class MqttFaultTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override { SKIP_WITHOUT_BROKER(); }
  mqtt::Options options(const std::string& id) {
    auto o = client_options(broker.port(), id + "-" + std::to_string(GetParam()));
    o.subscriptions = {{"fault/in", 1}};
    o.read_interval_ms = GetParam();
    return o;
  }
  MosquittoBroker broker;
  CapturingLogger log{"fault-test"};
  Recorder rec;
};

TEST_P(MqttFaultTest, ReconnectsByItselfAfterBrokerSigkillAndRestart) {
  ASSERT_TRUE(broker.start(nullptr));
  mqtt::MqttClient client(options("kill-client"), rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  expect_flow(broker, client, "before");

  broker.kill();
  ASSERT_TRUE(eventually([&] { return !client.connected(); }, kConnectWait));
  // While the broker is down the thread keeps iterating (the watchdog sees progress) and a
  // QoS 1 publish is queued, not lost and not an error.
  const auto queued = client.publish("fault/out/queued", "queued", 1, false);
  EXPECT_EQ(queued.status, mqtt::PublishResult::Status::kQueued);
  const auto p0 = client.progress();
  std::this_thread::sleep_for(300ms);
  EXPECT_GT(client.progress(), p0);

  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();
  ASSERT_TRUE(eventually([&] { return rec.delivery(queued.mid).has_value(); }, kMessageWait));
  EXPECT_TRUE(std::get<1>(*rec.delivery(queued.mid)));
  expect_flow(broker, client, "after");
  EXPECT_EQ(client.stats().disconnects, 1u);
  EXPECT_EQ(client.stats().connects, 2u);
  EXPECT_EQ(rec.disconnects.load(), 1);
}

TEST_P(MqttFaultTest, ReconnectsAfterCleanBrokerStop) {
  ASSERT_TRUE(broker.start(nullptr));
  mqtt::MqttClient client(options("term-client"), rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  ASSERT_TRUE(broker.stop());
  ASSERT_TRUE(eventually([&] { return !client.connected(); }, kConnectWait));
  ASSERT_TRUE(broker.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();
  expect_flow(broker, client, "after-term");
}

TEST_P(MqttFaultTest, ConnectsOnceTheBrokerAppears) {
  mqtt::MqttClient client(options("late-client"), rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));  // returns at once: the broker is not there
  std::this_thread::sleep_for(800ms);
  EXPECT_FALSE(client.connected());
  const auto failures = client.stats().connect_failures;
  EXPECT_GE(failures, 2u);  // it keeps trying...
  EXPECT_LE(failures, 10u);  // ...with a backoff, not in a spin
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker.log();
  expect_flow(broker, client, "late");
  EXPECT_EQ(rec.connect_count(), 1u);
}

// A frozen broker keeps its sockets open and says nothing: only the keepalive notices.
// keepalive 5 s (the library's minimum): lost after 5-10 s, then attempts time out
// (connect_timeout_s) until the broker is thawed.
TEST_P(MqttFaultTest, RecoversFromAFrozenBroker) {
  ASSERT_TRUE(broker.start(nullptr));
  mqtt::MqttClient client(options("frozen-client"), rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait));
  broker.freeze();
  const auto p0 = client.progress();
  ASSERT_TRUE(eventually([&] { return !client.connected(); }, 15s));
  EXPECT_GT(client.progress(), p0);
  std::this_thread::sleep_for(500ms);
  broker.thaw();
  ASSERT_TRUE(eventually([&] { return client.connected(); }, 10s)) << broker.log();
  expect_flow(broker, client, "thawed");
}

TEST_P(MqttFaultTest, StopIsPromptWhileTheBrokerIsDown) {
  mqtt::MqttClient client(options("stop-client"), rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(nullptr));
  std::this_thread::sleep_for(200ms);
  const auto t0 = std::chrono::steady_clock::now();
  client.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

INSTANTIATE_TEST_SUITE_P(ReadInterval, MqttFaultTest, ::testing::Values(0, 50),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return i.param == 0 ? std::string("PerPacket") : "Batched" + std::to_string(i.param) + "ms";
                         });

}  // namespace
}  // namespace catenary::test
