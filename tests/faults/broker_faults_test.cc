// Faults with a real mosquitto on loopback and catenaryd as a child process producing a steady
// stream of alarm transitions (the Feeder shelves sensor alarms for 1 s, one command every
// 100 ms: a shelve transition, then an expiry transition made inside the daemon, which goes
// on while the broker is away). A SCADA-like subscriber with a persistent session collects
// every event/alarm. In every case catenaryd reconnects by itself and every id from 1 to the
// largest id in the retained states reaches the subscriber at least once (expect_complete_stream).
//
// Broker configuration: persistence on with `autosave_interval 1`, so that the subscriber's
// session (its subscription) survives a SIGKILL too (mosquitto only saves on a clean shutdown
// or every autosave_interval, default 1800 s), and `max_queued_messages 10000` (default 1000:
// past it the broker drops silently what it queues for an offline or slow subscriber).
// The outage tests wait 1.5 s (> autosave_interval) before a SIGKILL: a broker killed before it
// ever saved loses the subscriber's session, and the events catenaryd publishes after the
// restart, before the subscriber resubscribes, go to nobody (seen: 10 ids lost in 3 of 8 runs
// without the wait). Known limit outside catenaryd: a broker SIGKILLed after acknowledging an
// event but before saving or forwarding it loses that event (the outbox entry is delivered);
// with an online subscriber on loopback the window is one broker loop iteration.
#include "faults_support.h"

namespace catenary::test::faults {
namespace {

BrokerOptions fault_broker_options() {
  BrokerOptions bo;
  bo.persistence = true;
  bo.extra_config = "autosave_interval 1\nmax_queued_messages 10000\n";
  return bo;
}

class BrokerFaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    std::filesystem::create_directories(dir_.file("state"));
  }
  std::string write_config(const json& c, const std::string& name = "catenaryd.json") {
    write_text(dir_.file(name), c.dump(2));
    return dir_.file(name);
  }
  // Stop the commands, let the last shelves expire, read the retained states and wait until
  // the subscriber has every id up to their largest.
  void finish_and_check(Feeder& feeder, Scada& scada, int port, const std::string& context,
                        const ObserverAuth& auth = {}, std::chrono::milliseconds drain = 15s) {
    feeder.stop();
    std::this_thread::sleep_for(1500ms);  // shelves are 1 s
    const auto states = retained_states(port, prefix_, auth);
    const std::uint64_t max_id = max_event_id(states);
    eventually([&] {
      const auto ids = scada.ids();
      return ids.size() >= max_id && (ids.empty() || *ids.rbegin() >= max_id);
    }, drain);
    expect_complete_stream(scada, states, prefix_, 20, context);
    if (HasFailure() && daemon_) {
      // What the daemon said about its connection, for the failure message.
      std::istringstream in(daemon_->log());
      for (std::string line; std::getline(in, line);)
        if (line.find("MQTT") != std::string::npos || line.find("pending") != std::string::npos)
          std::cout << "  daemon: " << line.substr(0, 200) << "\n";
    }
  }
  const DaemonProcess* daemon_ = nullptr;  // the current daemon, for failure messages

  TempDir dir_{"catenary-faults"};
  std::string prefix_ = unique_prefix();
};

// --- the broker stopped mid-stream: SIGTERM / SIGKILL, plain TCP / TLS -----------------------

struct OutageCase {
  bool tls;
  bool sigkill;
};

class BrokerOutageTest : public BrokerFaultTest, public ::testing::WithParamInterface<OutageCase> {};

TEST_P(BrokerOutageTest, DaemonReconnectsAndEveryEventReachesThePersistentSubscriber) {
  const OutageCase c = GetParam();
  BrokerOptions bo = fault_broker_options();
  ObserverAuth auth;
  TempDir pki_dir("catenary-faults-pki");
  json config;
  if (c.tls) {
    CATENARY_REQUIRE_PROGRAM("openssl");
    std::string error;
    const auto pki = make_test_pki(pki_dir.path(), "site", &error);
    ASSERT_TRUE(pki) << error;
    bo.tls = BrokerOptions::Tls{pki->ca_file, pki->server_cert, pki->server_key, true};
    auth.ca_file = pki->ca_file;
    auth.cert_file = pki->client_cert;
    auth.key_file = pki->client_key;
  }
  MosquittoBroker broker(bo);
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  config = daemon_config(broker.port(), prefix_, dir_.file("state"));
  if (c.tls)
    config["broker"]["tls"] = {{"ca_file", auth.ca_file}, {"cert_file", auth.cert_file}, {"key_file", auth.key_file}};

  Scada scada(broker.port(), prefix_, auth);
  ASSERT_TRUE(scada.connect()) << broker.log();
  DaemonProcess d({"--config", write_config(config)}, dir_.file("daemon.log"));
  daemon_ = &d;
  ASSERT_TRUE(d.log_contains("connected as", kWait)) << d.log();
  Feeder feeder(broker.port(), prefix_, auth);
  ASSERT_TRUE(eventually([&] { return scada.ids().size() >= 20; }, kWait)) << d.log();
  // autosave_interval 1: let the broker save both sessions before a SIGKILL can lose them.
  std::this_thread::sleep_for(1500ms);

  if (c.sigkill)
    broker.kill();
  else
    ASSERT_TRUE(broker.stop());
  ASSERT_TRUE(d.log_contains("connection lost", kWait)) << d.log();
  std::this_thread::sleep_for(1500ms);  // expiries keep coming: outbox / client queue only
  ASSERT_TRUE(broker.start(&error)) << error;
  // The daemon first (it publishes what it queued at once), the subscriber after it: its
  // session, restored by the broker, must have kept those events.
  ASSERT_TRUE(eventually([&] { return d.count_in_log("connected as") >= 2; }, kWait)) << d.log();
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(scada.reconnect()) << broker.log();
  EXPECT_TRUE(scada.session_present()) << "the broker lost the subscriber's session";
  EXPECT_EQ(d.count_in_log("(session resumed)"), 1u) << d.log();
  std::this_thread::sleep_for(1500ms);  // more stream after the reconnection

  finish_and_check(feeder, scada, broker.port(), std::string(c.tls ? "tls" : "tcp") + (c.sigkill ? " sigkill" : " sigterm"),
                   auth);
  EXPECT_TRUE(d.running());
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

INSTANTIATE_TEST_SUITE_P(Faults, BrokerOutageTest,
                         ::testing::Values(OutageCase{false, false}, OutageCase{false, true}, OutageCase{true, false},
                                           OutageCase{true, true}),
                         [](const auto& i) {
                           return std::string(i.param.tls ? "Tls" : "Tcp") + (i.param.sigkill ? "Sigkill" : "Sigterm");
                         });

// --- the broker down when catenaryd starts ------------------------------------------------

TEST_F(BrokerFaultTest, BrokerDownWhenTheDaemonStarts) {
  MosquittoBroker broker(fault_broker_options());
  ASSERT_TRUE(broker.start());
  Scada scada(broker.port(), prefix_);
  ASSERT_TRUE(scada.connect());  // the session exists before the outage
  scada.disconnect();
  ASSERT_TRUE(broker.stop());

  DaemonProcess d({"--config", write_config(daemon_config(broker.port(), prefix_, dir_.file("state")))},
                  dir_.file("daemon.log"));

  daemon_ = &d;
  // The sensor alarms rise after the 1 s grace with nobody to publish to.
  ASSERT_TRUE(d.log_contains("winder-speed", kWait)) << d.log();
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(d.count_in_log("connected as"), 0u);
  ASSERT_TRUE(broker.start());
  ASSERT_TRUE(scada.reconnect());
  ASSERT_TRUE(d.log_contains("connected as", kWait)) << d.log();
  Feeder feeder(broker.port(), prefix_);
  ASSERT_TRUE(eventually([&] { return scada.ids().size() >= 40; }, kWait)) << d.log();
  finish_and_check(feeder, scada, broker.port(), "broker down at start");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

// --- the broker frozen (SIGSTOP) longer than 1.5x keepalive, then SIGCONT ----------------

TEST_F(BrokerFaultTest, BrokerFrozenLongerThanTheKeepalive) {
  MosquittoBroker broker(fault_broker_options());
  ASSERT_TRUE(broker.start());
  Scada scada(broker.port(), prefix_);  // keepalive 30 s: its connection outlives the freeze
  ASSERT_TRUE(scada.connect());
  DaemonProcess d({"--config", write_config(daemon_config(broker.port(), prefix_, dir_.file("state")))},
                  dir_.file("daemon.log"));
  daemon_ = &d;
  ASSERT_TRUE(d.log_contains("connected as", kWait)) << d.log();
  Feeder feeder(broker.port(), prefix_);
  ASSERT_TRUE(eventually([&] { return scada.ids().size() >= 20; }, kWait)) << d.log();

  broker.freeze();
  const auto frozen_at = std::chrono::steady_clock::now();
  // keepalive_s 5: libmosquitto sends PINGREQ after a keepalive without traffic in, and gives
  // up after another one without an answer: 1-2x keepalive_s. The broker is thawed after
  // 11 s (> 1.5x, the broker's own limit for its clients, and > 2x).
  EXPECT_TRUE(d.log_contains("connection lost", 10500ms)) << d.log();
  const double noticed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - frozen_at).count();
  EXPECT_GE(noticed_s, 4.5);
  std::this_thread::sleep_until(frozen_at + 11s);
  broker.thaw();
  ASSERT_TRUE(eventually([&] { return d.count_in_log("connected as") >= 2; }, 15s)) << d.log();
  std::cout << "[ frozen   ] noticed after " << noticed_s << " s\n";
  if (!scada.connected()) {
    ASSERT_TRUE(scada.reconnect());
  }
  std::this_thread::sleep_for(1500ms);
  finish_and_check(feeder, scada, broker.port(), "broker frozen 11 s");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

// --- catenaryd SIGKILLed mid-stream, and SIGKILLed with events pending -------------------

TEST_F(BrokerFaultTest, DaemonSigkilledMidStreamRestartsWithItsStatesAndReplaysTheOutbox) {
  MosquittoBroker broker(fault_broker_options());
  ASSERT_TRUE(broker.start());
  Scada scada(broker.port(), prefix_);
  ASSERT_TRUE(scada.connect());
  const std::string config = write_config(daemon_config(broker.port(), prefix_, dir_.file("state")));
  Feeder feeder(broker.port(), prefix_);
  std::uint64_t seen_before = 0;
  {
    DaemonProcess d({"--config", config}, dir_.file("daemon1.log"));
    daemon_ = &d;
    ASSERT_TRUE(eventually([&] { return scada.ids().size() >= 30; }, kWait)) << d.log();
    d.signal(SIGKILL);  // mid-stream: commands and expiries keep coming
    EXPECT_EQ(d.wait(kWait), -1);
    seen_before = *scada.ids().rbegin();
  }
  {
    DaemonProcess d({"--config", config}, dir_.file("daemon2.log"));
    daemon_ = &d;
    // Right afterwards the retained states are all there, none older than what was seen.
    ASSERT_TRUE(d.log_contains("connected as", kWait)) << d.log();
    const auto states = retained_states(broker.port(), prefix_);
    EXPECT_EQ(states.size(), kAlarmCount);
    EXPECT_GE(max_event_id(states), seen_before);
    const auto status = retained(broker.port(), prefix_ + "/status", 5s);
    ASSERT_TRUE(status);
    EXPECT_EQ(parse(*status).value("state", ""), "online");
    std::this_thread::sleep_for(1s);

    // Now with the broker frozen: shelves expire, their events cannot be acknowledged, and
    // the daemon is killed with them pending in its outbox.
    broker.freeze();
    std::this_thread::sleep_for(1500ms);
    d.signal(SIGKILL);
    EXPECT_EQ(d.wait(kWait), -1);
    broker.thaw();
  }
  DaemonProcess d({"--config", config}, dir_.file("daemon3.log"));
  daemon_ = &d;
  ASSERT_TRUE(d.log_contains("alarm events from an earlier run are pending", kWait)) << d.log();
  ASSERT_TRUE(d.log_contains("connected as", kWait)) << d.log();
  if (!scada.connected()) {
    ASSERT_TRUE(scada.reconnect());
  }
  std::this_thread::sleep_for(1s);
  finish_and_check(feeder, scada, broker.port(), "daemon sigkill");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
  EXPECT_NE(d.log().find("0 alarm events pending"), std::string::npos) << d.log();
}

// --- SCADA offline for a while, and SCADA slow -------------------------------------------

TEST_F(BrokerFaultTest, OfflineSubscriberGetsEveryMissedEventWhenItComesBack) {
  MosquittoBroker broker(fault_broker_options());
  ASSERT_TRUE(broker.start());
  Scada scada(broker.port(), prefix_);
  ASSERT_TRUE(scada.connect());
  DaemonProcess d({"--config", write_config(daemon_config(broker.port(), prefix_, dir_.file("state")))},
                  dir_.file("daemon.log"));
  daemon_ = &d;
  Feeder feeder(broker.port(), prefix_);
  ASSERT_TRUE(eventually([&] { return scada.ids().size() >= 20; }, kWait)) << d.log();
  scada.disconnect();
  const std::size_t before = scada.ids().size();
  std::this_thread::sleep_for(3s);  // ~60 transitions while it is away
  ASSERT_TRUE(scada.connect());
  finish_and_check(feeder, scada, broker.port(), "subscriber offline 3 s");
  EXPECT_GE(scada.ids().size(), before + 40);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

TEST_F(BrokerFaultTest, SlowSubscriberLosesNothingAndDoesNotBlockTheDaemon) {
  MosquittoBroker broker(fault_broker_options());
  ASSERT_TRUE(broker.start());
  // Receive maximum 2 and 80 ms per message: at most 12 events/s.
  Scada scada(broker.port(), prefix_, {}, 2, 80ms);
  ASSERT_TRUE(scada.connect());
  ObserverOptions fast_options;
  fast_options.client_id = "fast-" + prefix_.substr(6);
  fast_options.subscribe = {prefix_ + "/estimate/health", prefix_ + "/event/command"};
  TestObserver fast(broker.port(), fast_options);
  ASSERT_TRUE(fast.wait_ready(kWait));
  DaemonProcess d({"--config", write_config(daemon_config(broker.port(), prefix_, dir_.file("state")))},
                  dir_.file("daemon.log"));
  daemon_ = &d;
  ASSERT_TRUE(d.log_contains("connected as", kWait)) << d.log();
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t health0 = fast.count(prefix_ + "/estimate/health");
  {
    // 20 commands/s for 4 s: ~20 transitions/s, more than the subscriber reads (12/s).
    Feeder feeder(broker.port(), prefix_, {}, 50ms, 1.0);
    std::this_thread::sleep_for(4s);
    // The daemon is not held back: health every 0.2 s, a reply to each command.
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t health = fast.count(prefix_ + "/estimate/health") - health0;
    EXPECT_GE(static_cast<double>(health), 0.6 * elapsed / 0.2) << "health messages in " << elapsed << " s";
    EXPECT_GE(fast.count(prefix_ + "/event/command") + 10, feeder.accepted());
    const std::size_t got = scada.ids().size();
    std::cout << "[ slow     ] after " << elapsed << " s: subscriber has " << got << " events, " << health
              << " health messages, " << feeder.accepted() << " commands\n";
    // An ack while the subscriber lags is answered at once.
    const std::size_t replies = fast.count(prefix_ + "/event/command");
    const auto asked = std::chrono::steady_clock::now();
    TestObserver op(broker.port(), observer("op-" + prefix_.substr(6)));
    ASSERT_TRUE(op.connected(kWait));
    feeder.stop();
    ASSERT_EQ(op.publish(prefix_ + "/cmd/alarm/ack", R"({"alarm":"model/prediction"})"), 0);
    ASSERT_TRUE(eventually([&] { return fast.count(prefix_ + "/event/command") > replies; }, 2s));
    std::cout << "[ slow     ] command reply after "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count() << " s\n";
    EXPECT_LT(got, feeder.accepted()) << "the subscriber should have been behind";
    finish_and_check(feeder, scada, broker.port(), "slow subscriber", {}, 25s);
  }
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(kWait), 0) << d.log();
}

}  // namespace
}  // namespace catenary::test::faults
