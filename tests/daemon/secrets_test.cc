// Secrets (docs/daemon.md): a password or TLS key file open to group or others is refused
// with the fix in the message; the password comes from systemd's LoadCredential=; and
// --check-config warns on insecure_skip_verify.
//
// LoadCredential= needs systemd as the service manager (PID 1), which a test container does
// not have (systemd-run fails there). The test sets up what systemd gives a unit instead: a
// private directory (mode 0500) holding the credential as a file (mode 0400), named by
// $CREDENTIALS_DIRECTORY in the service's environment (systemd.exec(5), "Credentials").
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "catenary/daemon/broker_options.h"
#include "mosquitto_broker.h"
#include "paper_daemon_config.h"
#include "temp_dir.h"
#include "text_file.h"

namespace catenary::daemon {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

std::string secret(const TempDir& dir, const std::string& name, const std::string& text, fs::perms mode) {
  const std::string file = dir.file(name);
  EXPECT_TRUE(test::write_text(file, text));
  fs::permissions(file, mode);
  return file;
}

constexpr fs::perms kOwnerOnly = fs::perms::owner_read | fs::perms::owner_write;

TEST(Secrets, APasswordFileReadableByOthersIsRefusedWithTheFix) {
  TempDir dir("catenary-secrets");
  for (fs::perms open : {fs::perms::group_read, fs::perms::others_read, fs::perms::others_write}) {
    const std::string file = secret(dir, "pw", "s3cret\n", kOwnerOnly | open);
    mqtt::Options o;
    o.username = "catenaryd";
    std::string error;
    EXPECT_FALSE(load_password(o, file, &error));
    EXPECT_TRUE(o.password.empty());
    EXPECT_NE(error.find(file), std::string::npos) << error;
    EXPECT_NE(error.find("chmod 600 " + file), std::string::npos) << error;
    EXPECT_NE(error.find("LoadCredential="), std::string::npos) << error;
  }
  // Owner only (0600 or 0400): read.
  for (fs::perms ok : {kOwnerOnly, fs::perms::owner_read}) {
    const std::string file = secret(dir, "pw", "s3cret\n", ok);
    mqtt::Options o;
    std::string error;
    EXPECT_TRUE(load_password(o, file, &error)) << error;
    EXPECT_EQ(o.password, "s3cret");
  }
}

TEST(Secrets, ATlsKeyFileReadableByGroupIsRefused) {
  TempDir dir("catenary-secrets");
  config::BrokerConfig b;
  b.host = "127.0.0.1";
  b.client_id = "x";
  b.tls.enabled = true;
  b.tls.key_file = secret(dir, "client.key", "-----BEGIN PRIVATE KEY-----\n", kOwnerOnly | fs::perms::group_read);
  mqtt::Options o = client_options(b);
  std::string error;
  EXPECT_FALSE(complete_client_options(o, b, "p/status", {"p/cmd/#"}, 0, &error, "p/cmd/#"));
  EXPECT_NE(error.find("TLS key file"), std::string::npos) << error;
  EXPECT_NE(error.find("mode 0640"), std::string::npos) << error;
  fs::permissions(b.tls.key_file, kOwnerOnly);
  o = client_options(b);
  EXPECT_TRUE(complete_client_options(o, b, "p/status", {"p/cmd/#", "p/in/winder/speed"}, 0, &error, "p/cmd/#"))
      << error;
  // The command filter is subscribed with retain handling "do not send", the inputs not.
  ASSERT_EQ(o.subscriptions.size(), 2u);
  EXPECT_EQ(o.subscriptions[0].retain_handling, mqtt::RetainHandling::kDoNotSend);
  EXPECT_EQ(o.subscriptions[1].retain_handling, mqtt::RetainHandling::kSendOnSubscribe);
}

// What systemd's LoadCredential=mqtt-password:/etc/catenaryd/mqtt-password gives the service.
TEST(Secrets, ThePasswordComesFromASystemdCredential) {
  TempDir dir("catenary-credentials");
  const std::string creds = dir.file("credentials");
  fs::create_directory(creds);
  const std::string file = creds + "/mqtt-password";
  ASSERT_TRUE(test::write_text(file, "from-systemd\n"));
  fs::permissions(file, fs::perms::owner_read);
  fs::permissions(creds, fs::perms::owner_read | fs::perms::owner_exec);
  ASSERT_EQ(setenv("CREDENTIALS_DIRECTORY", creds.c_str(), 1), 0);
  mqtt::Options o;
  o.username = "catenaryd";
  std::string error;
  EXPECT_TRUE(load_password(o, "", &error)) << error;
  EXPECT_EQ(o.password, "from-systemd");
  // Without a username no credential is looked at (anonymous).
  mqtt::Options anonymous;
  EXPECT_TRUE(load_password(anonymous, "", &error));
  EXPECT_TRUE(anonymous.password.empty());
  // A credential made readable by others (not systemd's doing) is refused as a file would be.
  fs::permissions(creds, fs::perms::owner_all);
  fs::permissions(file, fs::perms::owner_read | fs::perms::others_read);
  mqtt::Options again;
  again.username = "catenaryd";
  EXPECT_FALSE(load_password(again, "", &error));
  EXPECT_NE(error.find("mqtt-password"), std::string::npos) << error;
  unsetenv("CREDENTIALS_DIRECTORY");
}

TEST(Secrets, CheckConfigWarnsOnInsecureSkipVerifyAndRefusesAnOpenPasswordFile) {
  TempDir dir("catenary-secrets");
  nlohmann::json c = test::paper_daemon_config(8883, "catenary/test/secrets", dir.file("state"), "secrets");
  ASSERT_TRUE(test::write_text(dir.file("ca.crt"), "-----BEGIN CERTIFICATE-----\n"));
  c["broker"]["tls"] = {{"ca_file", dir.file("ca.crt")}, {"insecure_skip_verify", true}};
  const std::string insecure = dir.file("insecure.json");
  ASSERT_TRUE(test::write_text(insecure, c.dump(2)));
  const std::string log = dir.file("insecure.log");
  EXPECT_EQ(test::run_command({CATENARYD_BINARY, "--check-config", insecure}, log), 0) << test::read_text(log);
  EXPECT_NE(test::read_text(log).find("/broker/tls/insecure_skip_verify: warning"), std::string::npos)
      << test::read_text(log);

  nlohmann::json p = test::paper_daemon_config(1883, "catenary/test/secrets", dir.file("state"), "secrets");
  p["broker"]["username"] = "catenaryd";
  p["broker"]["password_file"] = secret(dir, "pw", "s3cret\n", kOwnerOnly | fs::perms::others_read);
  const std::string open = dir.file("open.json");
  ASSERT_TRUE(test::write_text(open, p.dump(2)));
  const std::string open_log = dir.file("open.log");
  EXPECT_EQ(test::run_command({CATENARYD_BINARY, "--check-config", open}, open_log), 2) << test::read_text(open_log);
  EXPECT_NE(test::read_text(open_log).find("/broker/password_file"), std::string::npos) << test::read_text(open_log);
  EXPECT_NE(test::read_text(open_log).find("chmod 600"), std::string::npos) << test::read_text(open_log);
}

}  // namespace
}  // namespace catenary::daemon
