// Security: TLS with client certificates (and a wrong CA), username/password, a broker ACL
// under which only the operator may command, payload caps and command validation, and that
// nothing but the explicit insecure_skip_verify option turns TLS verification off.

#include "faults_support.h"

namespace catenary::test::faults {
namespace {

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    CATENARY_REQUIRE_PROGRAM("openssl");           // the test PKI
    CATENARY_REQUIRE_PROGRAM("mosquitto_passwd");  // the broker's password file
  }
  std::string state_dir(const std::string& name) {
    std::filesystem::create_directories(dir_.file(name));
    return dir_.file(name);
  }
  std::string write_config(const json& c, const std::string& name) {
    write_text(dir_.file(name), c.dump(2));
    return dir_.file(name);
  }
  TempDir dir_{"catenary-security"};
};

TEST_F(SecurityTest, TlsWithClientCertificatesConnectsAndAWrongCaNeverDoes) {
  TempDir pki_dir("catenary-security-pki");
  std::string error;
  const auto pki = make_test_pki(pki_dir.path(), "site", &error);
  ASSERT_TRUE(pki) << error;
  const auto other = make_test_pki(pki_dir.path(), "other", &error);
  ASSERT_TRUE(other) << error;
  BrokerOptions bo;
  bo.tls = BrokerOptions::Tls{pki->ca_file, pki->server_cert, pki->server_key, true};
  MosquittoBroker broker(bo);
  ASSERT_TRUE(broker.start(&error)) << error;
  ObserverAuth auth;
  auth.ca_file = pki->ca_file;
  auth.cert_file = pki->client_cert;
  auth.key_file = pki->client_key;

  auto tls_config = [&](const std::string& prefix, const std::string& ca, bool client_cert) {
    json c = daemon_config(broker.port(), prefix, state_dir(prefix.substr(6)));
    c["broker"]["tls"] = {{"ca_file", ca}};
    if (client_cert) {
      c["broker"]["tls"]["cert_file"] = pki->client_cert;
      c["broker"]["tls"]["key_file"] = pki->client_key;
    }
    return c;
  };
  const std::string good = unique_prefix(), wrong_ca = unique_prefix(), no_cert = unique_prefix(),
                    insecure = unique_prefix();
  DaemonProcess d({"--config", write_config(tls_config(good, pki->ca_file, true), "good.json")}, dir_.file("good.log"));
  DaemonProcess w({"--config", write_config(tls_config(wrong_ca, other->ca_file, true), "wrong.json")},
                  dir_.file("wrong.log"));
  DaemonProcess n({"--config", write_config(tls_config(no_cert, pki->ca_file, false), "nocert.json")},
                  dir_.file("nocert.log"));
  json ic = tls_config(insecure, other->ca_file, true);
  ic["broker"]["tls"]["insecure_skip_verify"] = true;
  DaemonProcess i({"--config", write_config(ic, "insecure.json")}, dir_.file("insecure.log"));

  const auto status = retained(broker.port(), good + "/status", kWait, auth);
  ASSERT_TRUE(status) << d.log() << broker.log();
  EXPECT_EQ(parse(*status).value("state", ""), "online");
  EXPECT_TRUE(retained(broker.port(), good + "/alarm/sensor/winder-speed", kWait, auth));

  // The wrong CA: never connects, keeps retrying, says why.
  EXPECT_TRUE(w.log_contains("certificate verify failed", kWait)) << w.log();
  // No client certificate: the broker (require_certificate) refuses the handshake.
  EXPECT_TRUE(eventually([&] { return n.count_in_log("cannot connect") + n.count_in_log("lost") > 0; }, kWait)) << n.log();
  // The escape hatch connects despite the wrong CA, and says so loudly.
  EXPECT_TRUE(i.log_contains("connected WITHOUT TLS certificate verification", kWait)) << i.log();
  EXPECT_NE(i.log().find("TLS certificate verification is DISABLED"), std::string::npos);
  std::this_thread::sleep_for(1s);
  for (auto* p : {&w, &n}) {
    EXPECT_TRUE(p->running());
    EXPECT_EQ(p->count_in_log("connected as"), 0u) << p->log();
  }
  EXPECT_FALSE(retained(broker.port(), wrong_ca + "/status", 500ms, auth));
  EXPECT_FALSE(retained(broker.port(), no_cert + "/status", 500ms, auth));
  // A plain-TCP client gets nowhere on the TLS listener.
  TestObserver plain(broker.port(), observer("plain-" + good.substr(6)));
  EXPECT_FALSE(plain.connected(1s));
  for (auto* p : {&d, &w, &n, &i}) {
    p->signal(SIGTERM);
    EXPECT_EQ(p->wait(kWait), 0) << p->log();
  }
}

TEST_F(SecurityTest, PasswordsAndAnAclLetOnlyTheOperatorCommand) {
  const std::string prefix = unique_prefix();
  BrokerOptions bo;
  bo.allow_anonymous = false;
  bo.users = {{"catenaryd", "daemon-secret"}, {"operator", "op-secret"}, {"intruder", "guess"}, {"scada", "scada-secret"}};
  bo.acl =
      "user catenaryd\n"
      "topic write " + prefix + "/#\n"
      "topic read " + prefix + "/in/#\n"
      "topic read " + prefix + "/cmd/#\n"
      "user operator\n"
      "topic write " + prefix + "/cmd/#\n"
      "topic read " + prefix + "/#\n"
      "user scada\n"
      "topic read " + prefix + "/#\n"
      "user intruder\n"
      "topic read " + prefix + "/#\n";
  MosquittoBroker broker(bo);
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;

  write_text(dir_.file("daemon.pw"), "daemon-secret\n");
  const auto owner_only = std::filesystem::perms::owner_read | std::filesystem::perms::owner_write;
  std::filesystem::permissions(dir_.file("daemon.pw"), owner_only);
  json c = daemon_config(broker.port(), prefix, state_dir("state"));
  c["broker"]["username"] = "catenaryd";
  c["broker"]["password_file"] = dir_.file("daemon.pw");
  DaemonProcess d({"--config", write_config(c, "catenaryd.json")}, dir_.file("daemon.log"));
  // A wrong password: refused by the broker, logged, retried.
  write_text(dir_.file("wrong.pw"), "not-the-password\n");
  std::filesystem::permissions(dir_.file("wrong.pw"), owner_only);
  const std::string other_prefix = unique_prefix();
  json wc = daemon_config(broker.port(), other_prefix, state_dir("wrong-state"));
  wc["broker"]["username"] = "catenaryd";
  wc["broker"]["password_file"] = dir_.file("wrong.pw");
  DaemonProcess wrong({"--config", write_config(wc, "wrong.json")}, dir_.file("wrong.log"));

  ObserverOptions so = observer("scada-" + prefix.substr(6));
  so.subscribe = {prefix + "/#"};
  so.auth.username = "scada";
  so.auth.password = "scada-secret";
  TestObserver scada(broker.port(), so);
  ASSERT_TRUE(scada.wait_ready(kWait));
  const std::string alarm = prefix + "/alarm/sensor/winder-speed";
  ASSERT_TRUE(scada.wait_for([&](const auto& m) { return m.topic == alarm && parse(m.payload).value("active", false); },
                             kWait))
      << d.log() << broker.log();

  // Anonymous clients are refused; the intruder's commands are denied by the ACL.
  TestObserver anonymous(broker.port(), observer("anon-" + prefix.substr(6)));
  EXPECT_FALSE(anonymous.connected(1s));
  ObserverOptions io = observer("intruder-" + prefix.substr(6));
  io.auth.username = "intruder";
  io.auth.password = "guess";
  TestObserver intruder(broker.port(), io);
  ASSERT_TRUE(intruder.connected(kWait));
  EXPECT_GE(intruder.publish(prefix + "/cmd/alarm/ack", R"({"alarm":"sensor/winder-speed","by":"intruder"})"), 0x80);
  EXPECT_GE(intruder.publish(prefix + "/cmd/alarm/shelve",
                             R"({"alarm":"sensor/winder-speed","duration_s":3600,"by":"intruder"})"),
            0x80);
  // Nor may it forge sensor data or alarm states.
  EXPECT_GE(intruder.publish(prefix + "/in/winder/speed", R"({"t0":1,"dt":0.05,"v":[0]})"), 0x80);
  EXPECT_GE(intruder.publish(alarm, R"({"active":false})"), 0x80);
  std::this_thread::sleep_for(700ms);
  auto state = retained(broker.port(), alarm, 5s, user_auth("scada", "scada-secret"));
  ASSERT_TRUE(state);
  EXPECT_FALSE(parse(*state).value("acked", true)) << *state;
  EXPECT_FALSE(parse(*state).value("shelved", true)) << *state;
  EXPECT_EQ(scada.count(prefix + "/event/command"), 0u);

  // The operator may.
  ObserverOptions oo = observer("operator-" + prefix.substr(6));
  oo.auth.username = "operator";
  oo.auth.password = "op-secret";
  TestObserver op(broker.port(), oo);
  ASSERT_TRUE(op.connected(kWait));
  const int reason = op.publish(prefix + "/cmd/alarm/ack", R"({"alarm":"sensor/winder-speed","by":"operator"})");
  EXPECT_LT(reason, 0x80);
  EXPECT_GE(reason, 0);
  ASSERT_TRUE(scada.wait_for([&](const auto& m) {
    const json j = parse(m.payload);
    return m.topic == prefix + "/event/alarm" && j.value("cause", "") == "ack" && j["by"] == "operator";
  }, kWait)) << d.log();
  ASSERT_TRUE(eventually([&] {
    state = retained(broker.port(), alarm, 2s, user_auth("scada", "scada-secret"));
    return state && parse(*state).value("acked", false);
  }, kWait));
  EXPECT_EQ(parse(*state)["acked_by"], "operator");

  EXPECT_TRUE(wrong.log_contains("reason 135", kWait)) << wrong.log();
  EXPECT_EQ(wrong.count_in_log("connected as"), 0u);
  for (auto* p : {&d, &wrong}) {
    p->signal(SIGTERM);
    EXPECT_EQ(p->wait(kWait), 0) << p->log();
  }
}

TEST_F(SecurityTest, OversizePayloadsAreDroppedAndBadCommandsRefusedWithAReason) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  const std::string prefix = unique_prefix();
  DaemonProcess d({"--config", write_config(daemon_config(broker.port(), prefix, state_dir("state")), "c.json")},
                  dir_.file("daemon.log"));
  ObserverOptions oo = observer("obs-" + prefix.substr(6));
  oo.subscribe = {prefix + "/event/#", prefix + "/estimate/health"};
  TestObserver obs(broker.port(), oo);
  ASSERT_TRUE(obs.wait_ready(kWait));
  const std::string alarm = prefix + "/alarm/sensor/winder-speed";
  ASSERT_TRUE(eventually([&] { return obs.count(prefix + "/event/alarm") >= 10; }, kWait)) << d.log();
  std::this_thread::sleep_for(500ms);
  const std::size_t events_before = obs.count(prefix + "/event/alarm");

  // An oversize sensor payload (the default cap is 256 KiB) is dropped before parsing and
  // counted; the daemon stays up. 1 KiB over the cap is within the client's announced
  // Maximum Packet Size (cap + 4096 bytes of topic and headers), so the broker sends it and
  // the client drops it; 300 KiB the broker does not send at all (docs/mqtt.md).
  ASSERT_EQ(obs.publish(prefix + "/in/winder/speed", std::string(256 * 1024 + 1024, '[')), 0);
  EXPECT_TRUE(d.log_contains("dropped by the client (oversize or inbox full) 1", kWait)) << d.log();
  ASSERT_EQ(obs.publish(prefix + "/in/winder/speed", std::string(300 * 1024, '[')), 0);
  EXPECT_TRUE(eventually([&] { return broker.log().find("Dropping too large outgoing PUBLISH") != std::string::npos; },
                         kWait))
      << broker.log();
  EXPECT_TRUE(d.running());

  struct Bad {
    std::string command, payload, reason;  // reason: a part of the expected reason
  };
  const std::string big_by(100, 'x');
  std::string big_payload = R"({"alarm":"sensor/winder-speed","by":"x","pad":")" + std::string(5000, ' ') + "\"}";
  const std::vector<Bad> bad = {
      {"alarm/ack", R"({"alarm":"sensor/no-such-channel"})", ""},
      {"alarm/ack", R"({"alarm":"bogus/thing"})", ""},
      {"alarm/ack", R"({"alarm":"sensor/Winder Speed"})", ""},
      {"alarm/ack", R"({"alarm":"../../etc/passwd"})", ""},
      {"alarm/ack", R"({"alarm":"sensor/winder-speed/extra"})", ""},
      {"alarm/ack", R"({"alarm":""})", ""},
      {"alarm/ack", R"({"alarm":7})", "\"alarm\""},
      {"alarm/ack", R"({"by":"x"})", "\"alarm\""},
      {"alarm/ack", "7", "JSON object"},
      {"alarm/ack", "[]", "JSON object"},
      {"alarm/ack", "not json", "JSON object"},
      {"alarm/ack", "", "JSON object"},
      {"alarm/ack", "{\"alarm\":\"sensor/winder-speed\",\"by\":\"\xff\xfe\"}", "JSON object"},
      {"alarm/ack", R"({"alarm":"sensor/winder-speed","by":")" + big_by + "\"}", "\"by\""},
      {"alarm/ack", big_payload, "4096"},
      {"alarm/shelve", R"({"alarm":"sensor/winder-speed"})", "duration_s"},
      {"alarm/shelve", R"({"alarm":"sensor/winder-speed","duration_s":"NaN"})", "duration_s"},
      {"alarm/shelve", R"({"alarm":"sensor/winder-speed","duration_s":-5})", "duration_s"},
      {"alarm/shelve", R"({"alarm":"sensor/winder-speed","duration_s":1e300})", ""},
      {"alarm/shelve", R"({"alarm":"sensor/winder-speed","duration_s":1e400})", ""},
      {"alarm/unshelve", R"({"alarm":"sensor/winder-speed"})", ""},
      {"alarm/ack/extra", R"({"alarm":"sensor/winder-speed"})", "unknown command"},
      {"reboot", "{}", "unknown command"},
      {"alarm/+", "{}", ""},
  };
  std::size_t replies = 0;
  for (const Bad& b : bad) {
    const std::string topic = prefix + "/cmd/" + b.command;
    const int rc = obs.publish(topic, b.payload);
    if (b.command.find('+') != std::string::npos) {
      EXPECT_LT(rc, 0) << "a wildcard in a publish topic is refused by the client library";
      continue;
    }
    ASSERT_EQ(rc, 0) << topic;
    ++replies;
    const bool got = eventually([&] { return obs.count(prefix + "/event/command") >= replies; }, kWait);
    ASSERT_TRUE(got) << "no reply to " << b.command << " " << b.payload.substr(0, 80) << "\n" << d.log();
    std::vector<TestObserver::Received> all;
    for (const auto& m : obs.received())
      if (m.topic == prefix + "/event/command") all.push_back(m);
    const json r = parse(all[replies - 1].payload);
    EXPECT_FALSE(r.value("ok", true)) << b.payload.substr(0, 80) << " -> " << r.dump();
    ASSERT_TRUE(r.contains("reason") && r["reason"].is_string()) << r.dump();
    EXPECT_FALSE(r["reason"].get<std::string>().empty());
    EXPECT_NE(r["reason"].get<std::string>().find(b.reason), std::string::npos) << r.dump();
    std::cout << "[ refused  ] " << b.command << " " << b.payload.substr(0, 50) << " -> " << r["reason"] << "\n";
  }
  // A command over the client's payload cap is dropped like a sensor payload.
  ASSERT_EQ(obs.publish(prefix + "/cmd/alarm/ack", std::string(256 * 1024 + 1024, '{')), 0);
  EXPECT_TRUE(d.log_contains("dropped by the client (oversize or inbox full)", kWait));
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(obs.count(prefix + "/event/alarm"), events_before) << "a refused command made a transition";
  EXPECT_EQ(obs.count(prefix + "/event/command"), replies);
  const auto state = retained(broker.port(), alarm, 5s);
  ASSERT_TRUE(state);
  EXPECT_EQ(parse(*state).value("state", ""), "unack_active") << *state;
  // Still up and publishing.
  const std::size_t health = obs.count(prefix + "/estimate/health");
  EXPECT_TRUE(eventually([&] { return obs.count(prefix + "/estimate/health") > health + 2; }, kWait));
  EXPECT_TRUE(d.running());
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

// `word` followed, after optional blanks, by `next` (a character), and then not by `not_after`
// (0: anything). Plain string search: <regex> drew false GCC 12 warnings in this file.
bool followed_by(const std::string& text, const std::string& word, char next, char not_after = 0) {
  for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    auto k = at + word.size();
    while (k < text.size() && (text[k] == ' ' || text[k] == '\t')) ++k;
    if (k < text.size() && text[k] == next && (not_after == 0 || k + 1 >= text.size() || text[k + 1] != not_after))
      return true;
  }
  return false;
}

// A call or a use that could weaken TLS verification.
bool weakens_verification(const std::string& code) {
  for (const char* word : {"tls_insecure_set", "tls_opts_set", "SSL_VERIFY_NONE", "verify_peer", "CURLOPT_SSL_VERIFY"})
    if (code.find(word) != std::string::npos) return true;
  return followed_by(code, "set_verify", '(');
}

// Only the explicit option turns verification off: every call that could weaken it in the
// sources is guarded by `insecure_skip_verify`, which is read from the file and logged.
TEST(SecuritySources, OnlyInsecureSkipVerifyTurnsTlsVerificationOff) {
  const std::filesystem::path root = CATENARY_SOURCE_DIR;
  std::vector<std::string> hits;
  for (const char* dir : {"src", "include", "tools"}) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(root / dir)) {
      if (!e.is_regular_file()) continue;
      const auto ext = e.path().extension().string();
      if (ext != ".cc" && ext != ".h" && ext != ".cpp" && ext != ".hpp") continue;
      std::istringstream in(read_text(e.path().string()));
      std::vector<std::string> lines;
      for (std::string l; std::getline(in, l);) lines.push_back(l);
      for (std::size_t i = 0; i < lines.size(); ++i) {
        const std::string code = lines[i].substr(0, lines[i].find("//"));  // comments do not count
        if (!weakens_verification(code)) continue;
        const std::string where = std::filesystem::relative(e.path(), root).string() + ":" + std::to_string(i + 1);
        hits.push_back(where);
        bool guarded = false;
        for (std::size_t k = i >= 4 ? i - 4 : 0; k < i; ++k)
          guarded = guarded || lines[k].find("if (opts.tls.insecure_skip_verify)") != std::string::npos;
        EXPECT_TRUE(guarded) << where << ": " << lines[i] << " is not guarded by tls.insecure_skip_verify";
      }
    }
  }
  EXPECT_EQ(hits.size(), 2u) << "expected mosquitto_tls_opts_set and mosquitto_tls_insecure_set once each";
  std::string client;  // the adapter's sources, in whichever of its files the warnings live
  for (const auto& e : std::filesystem::directory_iterator(root / "src/mqtt"))
    if (e.path().extension() == ".cc") client += read_text(e.path().string());
  EXPECT_NE(client.find("TLS certificate verification is DISABLED"), std::string::npos);
  EXPECT_NE(client.find("connected WITHOUT TLS certificate verification"), std::string::npos);
  // Nothing sets the option but the configuration reader and the daemon, which copies it
  // from the configuration into the client's options (the CLI tools have no flag).
  for (const char* dir : {"src", "tools"})
    for (const auto& e : std::filesystem::recursive_directory_iterator(root / dir)) {
      if (!e.is_regular_file() || e.path().extension() != ".cc") continue;
      // An assignment: `insecure_skip_verify =` but not `==`.
      if (!followed_by(read_text(e.path().string()), "insecure_skip_verify", '=', '=')) continue;
      const std::string file = std::filesystem::relative(e.path(), root).string();
      EXPECT_TRUE(file == "src/config/daemon_config.cc" || file == "src/daemon/broker_options.cc") << file;
    }
}

}  // namespace
}  // namespace catenary::test::faults
