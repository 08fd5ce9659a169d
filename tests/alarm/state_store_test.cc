#include "catenary/alarm/state_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "temp_dir.h"  // tests/support

namespace catenary::alarm {
namespace {

constexpr double kT0 = 1765650000.0;

AlarmRule amplitude_rule() {
  AlarmRule r;
  r.id = amplitude_id(2);
  r.unit = "mm";
  r.warning = 40;
  r.alarm = 50;
  r.on_delay_s = 1;
  return r;
}

void write(const std::string& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

TEST(StateStore, SavesAndLoadsTheEngineSoIdsKeepIncreasing) {
  test::TempDir dir{"catenary-alarm"};
  const StateStore store(dir.path());
  std::uint64_t last_id = 0;
  {
    AlarmEngine e({amplitude_rule()});
    e.update(amplitude_id(2), 55, kT0, {OperatingState::kSteady});
    const auto out = e.tick(kT0 + 2);
    ASSERT_EQ(out.size(), 1u);
    last_id = out[0].event_id;
    std::string error;
    ASSERT_TRUE(store.save(e.snapshot(), &error)) << error;
  }
  EXPECT_TRUE(std::filesystem::exists(store.file()));
  EXPECT_FALSE(std::filesystem::exists(store.file() + ".tmp"));

  const auto loaded = store.load();
  ASSERT_EQ(loaded.status, StateStore::LoadStatus::kLoaded) << loaded.message;
  AlarmEngine e({amplitude_rule()});
  EXPECT_TRUE(e.restore(loaded.snapshot).empty());
  const AlarmState& s = e.state(amplitude_id(2));
  EXPECT_EQ(s.isa, IsaState::kUnackActive);
  EXPECT_EQ(s.severity, Severity::kAlarm);
  EXPECT_DOUBLE_EQ(*s.since_s, kT0 + 1);
  const CommandResult ack = e.acknowledge(amplitude_id(2), kT0 + 3, "op");
  ASSERT_TRUE(ack.ok);
  EXPECT_EQ(ack.transitions.at(0).event_id, last_id + 1);
}

TEST(StateStore, AMissingFileIsNotAnError) {
  test::TempDir dir{"catenary-alarm"};
  const auto r = StateStore(dir.path()).load();
  EXPECT_EQ(r.status, StateStore::LoadStatus::kMissing);
  EXPECT_TRUE(r.message.empty());
}

TEST(StateStore, CorruptFilesGiveAMessageNamingTheFileAndTheProblem) {
  test::TempDir dir{"catenary-alarm"};
  const StateStore store(dir.path());

  write(store.file(), "{\"format\": \"catenaryd-alarm-state\", \"next_ev");  // torn
  auto r = store.load();
  EXPECT_EQ(r.status, StateStore::LoadStatus::kBad);
  EXPECT_EQ(r.message.rfind(store.file() + ": not valid JSON: line 1", 0), 0u) << r.message;

  write(store.file(), "");
  r = store.load();
  EXPECT_EQ(r.status, StateStore::LoadStatus::kBad);
  EXPECT_NE(r.message.find("empty file"), std::string::npos);

  write(store.file(), R"({"format": "catenaryd-alarm-state", "version": 1, "next_event_id": 5,
                          "alarms": [{"type": "amplitude", "subject": "rope-1"}]})");
  r = store.load();
  EXPECT_EQ(r.status, StateStore::LoadStatus::kBad);
  EXPECT_NE(r.message.find(store.file() + ": /alarms/0/subject: expected a subject of the form "
                                          "catenary-<k>"),
            std::string::npos)
      << r.message;

  write(store.file(), "7");
  r = store.load();
  EXPECT_EQ(r.status, StateStore::LoadStatus::kBad);
  EXPECT_NE(r.message.find("expected an object"), std::string::npos) << r.message;
}

// A read that fails is not corruption: the daemon then keeps the file aside instead of
// calling it bad (docs/daemon.md, "When the disk fails").
TEST(StateStore, AFileThatCannotBeReadIsUnreadableNotBad) {
  test::TempDir dir{"catenary-alarm"};
  const StateStore store(dir.path());
  std::filesystem::create_directory(store.file());  // read(2) fails with EISDIR
  const auto r = store.load();
  EXPECT_EQ(r.status, StateStore::LoadStatus::kUnreadable);
  EXPECT_EQ(r.message.rfind("cannot read " + store.file() + ": ", 0), 0u) << r.message;
  std::string error;
  const auto aside = store.set_aside_unreadable(&error);
  ASSERT_TRUE(aside) << error;
  EXPECT_EQ(aside->rfind(store.file() + ".unreadable-", 0), 0u) << *aside;
  EXPECT_TRUE(std::filesystem::is_directory(*aside));  // moved, not copied nor read
  EXPECT_FALSE(std::filesystem::exists(store.file()));
}

TEST(StateStore, SaveFailsCleanlyWhenTheDirectoryIsMissing) {
  test::TempDir dir{"catenary-alarm"};
  const StateStore store(dir.path() + "/absent");
  std::string error;
  EXPECT_FALSE(store.save(EngineSnapshot{}, &error));
  EXPECT_NE(error.find("absent/alarms.json.tmp"), std::string::npos) << error;
}

}  // namespace
}  // namespace catenary::alarm
