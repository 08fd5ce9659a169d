// Options validation, the backoff sequence and the password file: no broker needed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "catenary/mqtt/backoff.h"
#include "catenary/mqtt/client.h"
#include "catenary/mqtt/password_file.h"
#include "mosquitto_broker.h"

namespace catenary::mqtt {
namespace {

constexpr double kTol = 1e-12;

Options valid() {
  Options o;
  o.host = "localhost";
  o.client_id = "catenaryd-test";
  o.subscriptions = {{"catenary/a/b/in/#", 1}};
  o.will = Will{"catenary/a/b/status", R"({"state":"offline"})"};
  o.online_payload = R"({"state":"online"})";
  return o;
}

std::string problems(const Options& o) {
  std::string e;
  EXPECT_FALSE(o.validate(&e));
  return e;
}

TEST(MqttOptions, ValidOptionsPass) {
  std::string e;
  EXPECT_TRUE(valid().validate(&e)) << e;
}

TEST(MqttOptions, DefaultOptionsNameTheMissingHostAndClientId) {
  const std::string e = problems(Options{});
  EXPECT_NE(e.find("host: must not be empty"), std::string::npos) << e;
  EXPECT_NE(e.find("client_id: must not be empty"), std::string::npos) << e;
}

TEST(MqttOptions, OutOfRangeNumbersNameTheOptionAndTheValue) {
  Options o = valid();
  o.port = 0;
  o.keepalive_s = 2;
  o.max_inflight = 0;
  o.read_interval_ms = 2000;
  const std::string e = problems(o);
  EXPECT_NE(e.find("read_interval_ms: must be in 0..1000, found 2000"), std::string::npos) << e;
  EXPECT_NE(e.find("port: must be in 1..65535, found 0"), std::string::npos) << e;
  EXPECT_NE(e.find("keepalive_s: must be in 5..65535, found 2"), std::string::npos) << e;
  EXPECT_NE(e.find("max_inflight:"), std::string::npos) << e;
}

TEST(MqttOptions, BadSubscriptionIsNamedByItsIndex) {
  Options o = valid();
  o.subscriptions.push_back({"catenary/#/x", 1});
  o.subscriptions.push_back({"ok/+", 3});
  const std::string e = problems(o);
  EXPECT_NE(e.find("subscriptions[1].filter: \"catenary/#/x\" is not a valid topic filter"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("subscriptions[2].qos: must be in 0..2, found 3"), std::string::npos) << e;
}

TEST(MqttOptions, WillTopicWithWildcardIsRejected) {
  Options o = valid();
  o.will->topic = "status/+";
  EXPECT_NE(problems(o).find("will.topic:"), std::string::npos);
}

TEST(MqttOptions, OnlinePayloadNeedsAWill) {
  Options o = valid();
  o.will.reset();
  EXPECT_NE(problems(o).find("online_payload: needs a will"), std::string::npos);
}

TEST(MqttOptions, PasswordWithoutUsernameIsRejected) {
  Options o = valid();
  o.password = "secret";
  EXPECT_NE(problems(o).find("password: is set but username is empty"), std::string::npos);
}

TEST(MqttOptions, TlsNeedsACaAndReadableFiles) {
  Options o = valid();
  o.tls.enabled = true;
  EXPECT_NE(problems(o).find("tls.ca_file: one of tls.ca_file and tls.ca_dir is required"),
            std::string::npos);
  o.tls.ca_file = "/nonexistent/ca.crt";
  o.tls.cert_file = "/nonexistent/client.crt";
  const std::string e = problems(o);
  EXPECT_NE(e.find("tls.ca_file: cannot read /nonexistent/ca.crt"), std::string::npos) << e;
  EXPECT_NE(e.find("tls.key_file: tls.cert_file and tls.key_file go together"),
            std::string::npos)
      << e;
}

TEST(MqttOptions, TlsSettingsWithoutTlsEnabledAreRejected) {
  Options o = valid();
  o.tls.insecure_skip_verify = true;
  EXPECT_NE(problems(o).find("tls.enabled: is false but other tls options are set"),
            std::string::npos);
}

TEST(MqttOptions, BackoffBoundsAreChecked) {
  Options o = valid();
  o.backoff = {2.0, 1.0, 1.5, 0};
  const std::string e = problems(o);
  EXPECT_NE(e.find("backoff.max_s:"), std::string::npos) << e;
  EXPECT_NE(e.find("backoff.jitter:"), std::string::npos) << e;
}

TEST(MqttOptions, PacketAndInboxBoundsAreChecked) {
  Options o = valid();
  EXPECT_EQ(o.max_packet_bytes(), (1u << 20) + 4096u);
  o.packet_overhead_bytes = 8;
  o.inbox_max_bytes = 1000;  // below max_payload_bytes: a largest message could never enter
  o.stable_connection_s = -1;
  o.outage_log_interval_s = 0;
  o.subscriptions[0].retain_handling = static_cast<RetainHandling>(3);
  const std::string e = problems(o);
  EXPECT_NE(e.find("packet_overhead_bytes: must be in 16..1048576, found 8"), std::string::npos) << e;
  EXPECT_NE(e.find("inbox_max_bytes: must be at least max_payload_bytes (1048576), found 1000"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("stable_connection_s: must be in [0, 3600]"), std::string::npos) << e;
  EXPECT_NE(e.find("outage_log_interval_s: must be in 1..86400, found 0"), std::string::npos) << e;
  EXPECT_NE(e.find("subscriptions[0].retain_handling: must be in 0..2, found 3"), std::string::npos) << e;
}

TEST(MqttOptions, MaximumPacketSizeStaysWithinMqttsLimit) {
  Options o = valid();
  o.max_payload_bytes = 268435455;  // MQTT's largest remaining length
  o.inbox_max_bytes = o.max_payload_bytes;
  const std::string e = problems(o);
  EXPECT_NE(e.find("max_payload_bytes: with packet_overhead_bytes 4096 must be at most 268431359"),
            std::string::npos)
      << e;
}

TEST(MqttClientLifecycle, StartWithInvalidOptionsFailsWithTheMessage) {
  Options o = valid();
  o.port = 70000;
  MqttClient c(o);
  std::string e;
  EXPECT_FALSE(c.start(&e));
  EXPECT_NE(e.find("port: must be in 1..65535, found 70000"), std::string::npos) << e;
  c.stop();  // harmless
}

TEST(MqttClientLifecycle, PublishBeforeStartIsRejectedNotQueued) {
  MqttClient c(valid());
  const PublishResult r = c.publish("a/b", "x", 1, false);
  EXPECT_FALSE(r.accepted());
  EXPECT_EQ(r.error, "the client is not running");
}

TEST(MqttBackoff, DoublesFromMinAndCapsAtMax) {
  Backoff b({0.5, 4.0, 0.0, 1});
  const double expected[] = {0.5, 1.0, 2.0, 4.0, 4.0, 4.0};
  for (double e : expected) EXPECT_NEAR(b.next_s(), e, kTol);
  b.reset();
  EXPECT_NEAR(b.next_s(), 0.5, kTol);
}

TEST(MqttBackoff, JitterIsBoundedAndReproducibleForASeed) {
  Backoff a({1.0, 8.0, 0.25, 42}), b({1.0, 8.0, 0.25, 42}), c({1.0, 8.0, 0.25, 43});
  bool differs = false;
  for (int i = 0; i < 10; ++i) {
    const double base = std::min(8.0, std::ldexp(1.0, i));
    const double da = a.next_s(), db = b.next_s(), dc = c.next_s();
    EXPECT_EQ(da, db);
    EXPECT_LE(da, base);
    EXPECT_GT(da, base * 0.75);
    differs = differs || da != dc;
  }
  EXPECT_TRUE(differs);
}

TEST(MqttBackoff, ManyFailuresDoNotOverflow) {
  Backoff b({0.1, 30.0, 0.0, 1});
  double d = 0;
  for (int i = 0; i < 5000; ++i) d = b.next_s();
  EXPECT_NEAR(d, 30.0, kTol);
}

class PasswordFile : public ::testing::Test {
 protected:
  test::TempDir dir{"catenary-pw"};
  std::string write(const std::string& text) {
    const std::string f = dir.file("pw");
    std::ofstream(f, std::ios::binary) << text;
    return f;
  }
};

TEST_F(PasswordFile, TrailingNewlineIsTrimmed) {
  std::string e;
  EXPECT_EQ(read_password_file(write("s3cret\n"), &e).value_or("?"), "s3cret");
  EXPECT_EQ(read_password_file(write("s3cret\r\n"), &e).value_or("?"), "s3cret");
  EXPECT_EQ(read_password_file(write("with space "), &e).value_or("?"), "with space ");
}

TEST_F(PasswordFile, MissingFileIsNamedWithTheReason) {
  std::string e;
  EXPECT_FALSE(read_password_file(dir.file("nope"), &e));
  EXPECT_EQ(e, "password file " + dir.file("nope") + ": cannot open: No such file or directory");
}

TEST_F(PasswordFile, EmptyOrMultiLineFileIsAnError) {
  std::string e;
  EXPECT_FALSE(read_password_file(write("\n"), &e));
  EXPECT_NE(e.find("is empty"), std::string::npos) << e;
  EXPECT_FALSE(read_password_file(write("a\nb\n"), &e));
  EXPECT_NE(e.find("more than one line"), std::string::npos) << e;
}

TEST_F(PasswordFile, CredentialPathNeedsCredentialsDirectory) {
  std::string e;
  unsetenv("CREDENTIALS_DIRECTORY");
  EXPECT_FALSE(credential_path("mqtt-password", &e));
  EXPECT_NE(e.find("LoadCredential=mqtt-password"), std::string::npos) << e;
  setenv("CREDENTIALS_DIRECTORY", dir.path().c_str(), 1);
  EXPECT_EQ(credential_path("mqtt-password", &e).value_or("?"), dir.file("mqtt-password"));
  unsetenv("CREDENTIALS_DIRECTORY");
}

}  // namespace
}  // namespace catenary::mqtt
