// The disk fails under catenaryd: full at start, full mid-run, a failing fsync, a state file
// that cannot be read. The faults come from an LD_PRELOAD library (tests/support/
// fault_preload.cc) that makes the file system calls on the state directory fail with ENOSPC
// or EIO while the test says so. In every case the daemon keeps running, the alarms keep
// reaching the subscriber (every event id, none lost), daemon/storage says what failed while
// it fails and clears once the disk works again, and the outbox on disk then holds what is
// still pending (docs/daemon.md, "When the disk fails").
//
// Not run under the sanitizers: their runtimes define these libc functions in the program
// itself, which an LD_PRELOAD library cannot then replace.
#include <fstream>

#include "catenary/alarm/outbox.h"
#include "faults_support.h"

namespace catenary::test::faults {
namespace {

constexpr const char* kStorageTopic = "/alarm/daemon/storage";

class StorageFaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
    control_ = dir_.file("faults");
    state_ = dir_.file("state");
  }
  std::string write_config(const json& c) {
    write_text(dir_.file("catenaryd.json"), c.dump(2));
    return dir_.file("catenaryd.json");
  }
  // Starts the faults `lines` ("<call> <errno> <path part>", fault_preload.cc), or none.
  void faults(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    // A new file each time (rename): the library sees a new size or mtime at once.
    write_text(control_ + ".tmp", text);
    std::filesystem::rename(control_ + ".tmp", control_);
  }
  // A full disk under the state directory: nothing can be created, written or renamed there.
  std::vector<std::string> full_disk() const {
    return {"open ENOSPC " + state_, "write ENOSPC " + state_, "rename ENOSPC " + state_, "mkdir ENOSPC " + state_};
  }
  std::unique_ptr<DaemonProcess> start_daemon(int port, const std::string& log) {
    return std::make_unique<DaemonProcess>(
        std::vector<std::string>{"--config", write_config(daemon_config(port, prefix_, state_))}, dir_.file(log));
  }
  // catenaryd with the fault library, on the paper's hoist or on the configuration `config_file`.
  std::unique_ptr<ChildProcess> start_faulty_daemon(int port, const std::string& log) {
    return start_faulty_daemon(write_config(daemon_config(port, prefix_, state_)), log);
  }
  std::unique_ptr<ChildProcess> start_faulty_daemon(const std::string& config_file, const std::string& log) {
    return std::make_unique<ChildProcess>(
        command_line(kDaemon, {"--config", config_file}), dir_.file(log),
        std::vector<std::string>{std::string("LD_PRELOAD=") + CATENARY_FAULT_PRELOAD, "CATENARY_FAULT_CONTROL=" + control_});
  }
  // The retained daemon/storage state, once `active` is as asked (or the last seen).
  json storage_state(int port, bool active, std::chrono::milliseconds timeout = 5s) {
    json last;
    eventually([&] {
      const auto p = retained(port, prefix_ + kStorageTopic, 1s);
      if (p) last = parse(*p);
      return last.is_object() && last.value("active", !active) == active;
    }, timeout);
    return last;
  }

  TempDir dir_{"catenary-storage"};
  std::string prefix_ = unique_prefix();
  std::string control_, state_;
};

TEST_F(StorageFaultTest, AFullDiskAtStartRunsOnTheExistingJournalAndRaisesDaemonStorage) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  // An event of an earlier run, pending in the journal the daemon will find.
  std::filesystem::create_directories(state_);
  {
    auto box = alarm::Outbox::open(state_);
    std::string error;
    ASSERT_EQ(box->add({900, prefix_ + "/event/alarm", R"({"id": 900, "what": "from an earlier run"})", false}, &error),
              alarm::Added::kDurable)
        << error;
  }
  Scada scada(broker.port(), prefix_);
  ASSERT_TRUE(scada.connect());
  faults(full_disk());
  json config = daemon_config(broker.port(), prefix_, state_);
  config["history"] = {{"enabled", true}};  // <state_dir>/history.sqlite, which cannot be made
  write_config(config);
  auto d = start_faulty_daemon(dir_.file("catenaryd.json"), "daemon.log");
  ASSERT_TRUE(d->log_contains("connected as", kWait)) << d->log();

  const json raised = storage_state(broker.port(), true);
  ASSERT_TRUE(raised.value("active", false)) << raised.dump() << "\n" << d->log();
  EXPECT_NE(raised.value("message", "").find("No space left on device"), std::string::npos) << raised.dump();
  EXPECT_NE(raised.value("message", "").find("trip history"), std::string::npos) << raised.dump();
  // The pending event of the earlier run and this run's events reach the subscriber:
  // daemon/storage and the sensor alarms of the ten streams the paper's hoist requires
  // (sheaves 1-4 and drum deflection, cylinders 1-4, winder speed), never received here.
  ASSERT_TRUE(eventually([&] { return scada.ids().count(900) && scada.ids().size() >= 1 + 1 + 10; }, kWait))
      << scada.ids().size() << " events\n" << d->log();
  EXPECT_TRUE(d->running());

  // The disk has room again: within the storage check (1 s) the journal and the states are
  // written, within the history's retry (5 s) the history is opened, and the alarm clears.
  faults({});
  const json cleared = storage_state(broker.port(), false, 10s);
  EXPECT_FALSE(cleared.value("active", true)) << cleared.dump() << "\n" << d->log();
  EXPECT_TRUE(d->log_contains("the trip history is open again", 1s)) << d->log();
  EXPECT_TRUE(std::filesystem::exists(state_ + "/history.sqlite"));
  EXPECT_TRUE(std::filesystem::exists(state_ + "/alarms.json"));
  EXPECT_TRUE(std::filesystem::exists(state_ + "/" + alarm::kOutboxFileName));
  std::this_thread::sleep_for(500ms);
  d->signal(SIGTERM);
  EXPECT_EQ(d->wait(kWait), 0) << d->log();
  // Everything was delivered: nothing is left pending on disk.
  EXPECT_TRUE(alarm::Outbox::open(state_)->pending().empty());
}

TEST_F(StorageFaultTest, AFullDiskAndAFailingFsyncMidRunLoseNoEvent) {
  int run = 0;
  for (const std::string& fault : {std::string("full disk"), std::string("fsync EIO")}) {
    SCOPED_TRACE(fault);
    prefix_ = unique_prefix();
    MosquittoBroker broker;
    ASSERT_TRUE(broker.start());
    Scada scada(broker.port(), prefix_);
    ASSERT_TRUE(scada.connect());
    faults({});
    auto d = start_faulty_daemon(broker.port(), "daemon-" + std::to_string(++run) + ".log");
    ASSERT_TRUE(d->log_contains("connected as", kWait)) << d->log();
    Feeder feeder(broker.port(), prefix_);
    ASSERT_TRUE(eventually([&] { return scada.ids().size() >= 20; }, kWait)) << d->log();

    faults(fault == "full disk" ? full_disk() : std::vector<std::string>{"fsync EIO " + state_});
    const json raised = storage_state(broker.port(), true);
    ASSERT_TRUE(raised.value("active", false)) << raised.dump() << "\n" << d->log();
    const std::string says = fault == "full disk" ? "No space left on device" : "Input/output error";
    EXPECT_NE(raised.value("message", "").find(says), std::string::npos) << raised.dump();
    // The stream goes on while the disk fails: shelves and their expiries, about 20 a second.
    const std::size_t at_fault = scada.ids().size();
    ASSERT_TRUE(eventually([&] { return scada.ids().size() >= at_fault + 20; }, kWait)) << d->log();

    faults({});
    const json cleared = storage_state(broker.port(), false);
    EXPECT_FALSE(cleared.value("active", true)) << cleared.dump();
    // Every id from 1 to the last arrived: none was lost while the outbox was in memory.
    feeder.stop();
    std::this_thread::sleep_for(1500ms);  // the last shelves (1 s) expire
    const auto states = retained_states(broker.port(), prefix_);
    const std::uint64_t max_id = max_event_id(states);
    eventually([&] { return scada.ids().size() >= max_id; }, kWait);
    expect_complete_stream(scada, states, prefix_, 40, fault);
    d->signal(SIGTERM);
    EXPECT_EQ(d->wait(kWait), 0) << d->log();
    EXPECT_NE(d->log().find("0 alarm events pending"), std::string::npos) << d->log();
    std::filesystem::remove_all(state_);
  }
}

TEST_F(StorageFaultTest, AStateFileThatCannotBeReadIsKeptAsideNotCalledBad) {
  MosquittoBroker broker;
  ASSERT_TRUE(broker.start());
  {
    auto d = start_daemon(broker.port(), "daemon1.log");
    ASSERT_TRUE(d->log_contains("connected as", kWait)) << d->log();
    std::this_thread::sleep_for(2s);  // the sensor alarms are raised and saved
    d->signal(SIGTERM);
    ASSERT_EQ(d->wait(kWait), 0) << d->log();
  }
  const std::string file = state_ + "/alarms.json";
  ASSERT_TRUE(std::filesystem::exists(file));
  const std::string saved = read_text(file);

  Scada scada(broker.port(), prefix_);
  ASSERT_TRUE(scada.connect());
  faults({"read EIO " + file});
  auto d = start_faulty_daemon(broker.port(), "daemon2.log");
  ASSERT_TRUE(d->log_contains("connected as", kWait)) << d->log();
  EXPECT_GE(d->count_in_log("cannot read the saved alarm states"), 2u) << d->log();  // read again before giving up
  // daemon/storage was raised for it (then cleared: the disk writes fine).
  ASSERT_TRUE(eventually([&] {
    for (const json& e : scada.events())
      if (e.value("topic", "") == "alarm/daemon/storage" && e.value("active", false)) return true;
    return false;
  }, kWait)) << d->log();
  // Kept aside under a name that says what happened, with its content, and never .bad.
  std::string aside;
  for (const auto& e : std::filesystem::directory_iterator(state_))
    if (e.path().filename().string().rfind("alarms.json.unreadable-", 0) == 0) aside = e.path().string();
  ASSERT_FALSE(aside.empty()) << d->log();
  EXPECT_EQ(read_text(aside), saved);
  EXPECT_FALSE(std::filesystem::exists(file + ".bad"));
  faults({});
  EXPECT_FALSE(storage_state(broker.port(), false).value("active", true));
  d->signal(SIGTERM);
  EXPECT_EQ(d->wait(kWait), 0) << d->log();
}

}  // namespace
}  // namespace catenary::test::faults
