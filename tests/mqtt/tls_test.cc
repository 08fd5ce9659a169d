// TLS: a verified connection with a client certificate that survives a SIGKILLed broker,
// and a wrong CA that fails clearly and keeps retrying.
#include <gtest/gtest.h>

#include <thread>

#include "mqtt_test_util.h"

namespace catenary::test {
namespace {

class MqttTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    CATENARY_REQUIRE_PROGRAM("openssl");
    std::string error;
    auto p = make_test_pki(pki_dir.path(), "site", &error);
    ASSERT_TRUE(p) << error;
    pki = *p;
    BrokerOptions bo;
    bo.tls = BrokerOptions::Tls{pki.ca_file, pki.server_cert, pki.server_key, true};
    broker = std::make_unique<MosquittoBroker>(bo);
    ASSERT_TRUE(broker->start(&error)) << error;
  }
  mqtt::Options tls_options(const std::string& id) {
    auto o = client_options(broker->port(), id);
    o.tls.enabled = true;
    o.tls.ca_file = pki.ca_file;
    o.tls.cert_file = pki.client_cert;
    o.tls.key_file = pki.client_key;
    return o;
  }
  ObserverAuth observer_auth() const {
    ObserverAuth a;
    a.ca_file = pki.ca_file;
    a.cert_file = pki.client_cert;
    a.key_file = pki.client_key;
    return a;
  }

  TempDir pki_dir{"catenary-pki"};
  TestPki pki;
  std::unique_ptr<MosquittoBroker> broker;
  CapturingLogger log{"tls-test"};
  Recorder rec;
};

TEST_F(MqttTlsTest, VerifiedTlsClientReconnectsAfterBrokerSigkill) {
  auto o = tls_options("tls-client");
  o.subscriptions = {{"tls/in", 1}};
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  std::string error;
  ASSERT_TRUE(client.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker->log();

  for (const std::string round : {"before", "after"}) {
    TestObserver obs(broker->port(), "tls-obs-" + round, observer_auth());
    ASSERT_TRUE(obs.subscribe("tls/out")) << broker->log();
    ASSERT_TRUE(client.publish("tls/out", round, 1, false).accepted());
    const auto got = obs.wait_for_topic("tls/out", kMessageWait);
    ASSERT_TRUE(got) << round;
    EXPECT_EQ(got->payload, round);
    ASSERT_TRUE(eventually([&] { return obs.publish("tls/in", round) == 0; }, kMessageWait));
    const auto in = client.pop_message(kMessageWait);
    ASSERT_TRUE(in) << round;
    EXPECT_EQ(in->payload, round);
    if (round == "before") {
      broker->kill();  // a loop_forever() client would never come back from this
      ASSERT_TRUE(eventually([&] { return !client.connected(); }, kConnectWait));
      std::this_thread::sleep_for(300ms);  // a few failed (refused) attempts
      ASSERT_TRUE(broker->start(&error)) << error;
      ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker->log();
    }
  }
  EXPECT_EQ(client.stats().connects, 2u);
}

TEST_F(MqttTlsTest, WrongCaFailsWithAClearErrorAndKeepsRetryingWithBackoff) {
  TempDir other_dir("catenary-pki-other");
  std::string error;
  const auto other = make_test_pki(other_dir.path(), "other", &error);
  ASSERT_TRUE(other) << error;
  auto o = tls_options("tls-wrong-ca");
  o.tls.ca_file = other->ca_file;
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(&error)) << error;
  std::this_thread::sleep_for(1500ms);
  EXPECT_FALSE(client.connected());
  const auto s = client.stats();
  EXPECT_EQ(s.connects, 0u);
  EXPECT_GE(s.connect_failures, 3u);   // keeps retrying
  EXPECT_LE(s.connect_failures, 15u);  // 0.1, 0.2, 0.4, 0.5... s apart: no spin
  EXPECT_TRUE(log.contains("certificate verify failed")) << "the log should say why";
  EXPECT_TRUE(log.contains("cannot connect"));
  // Identical failures are rate-limited: one warning, the repeats at debug.
  std::size_t warnings = 0;
  for (const auto& line : log.ring->last_formatted())
    if (line.find("[warning]") != std::string::npos && line.find("cannot connect") != std::string::npos)
      ++warnings;
  EXPECT_LE(warnings, 2u);
}

// The escape hatch works only when asked for, and says so on every connection.
TEST_F(MqttTlsTest, InsecureSkipVerifyConnectsDespiteAWrongCaAndWarns) {
  TempDir other_dir("catenary-pki-other");
  std::string error;
  const auto other = make_test_pki(other_dir.path(), "other", &error);
  ASSERT_TRUE(other) << error;
  auto o = tls_options("tls-insecure");
  o.tls.ca_file = other->ca_file;
  o.tls.insecure_skip_verify = true;
  mqtt::MqttClient client(o, rec.handlers(), log.logger);
  ASSERT_TRUE(client.start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return client.connected(); }, kConnectWait)) << broker->log();
  EXPECT_TRUE(log.contains("TLS certificate verification is DISABLED"));
  EXPECT_TRUE(log.contains("connected WITHOUT TLS certificate verification"));
}

}  // namespace
}  // namespace catenary::test
