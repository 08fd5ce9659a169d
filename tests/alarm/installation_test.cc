#include "catenary/alarm/installation.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "temp_dir.h"  // tests/support

namespace catenary::alarm {
namespace {

namespace fs = std::filesystem;

Installation start(const std::string& dir) {
  std::string error;
  auto in = start_installation(dir, &error);
  EXPECT_TRUE(in) << error;
  return in ? *in : Installation{};
}

bool is_hex_id(const std::string& id) {
  return id.size() == 32 && id.find_first_not_of("0123456789abcdef") == std::string::npos;
}

TEST(Installation, FirstStartMakesAnIdAndRunOne) {
  test::TempDir dir{"catenary-installation"};
  const Installation in = start(dir.path());
  EXPECT_TRUE(is_hex_id(in.id)) << in.id;
  EXPECT_EQ(in.run, 1u);
  EXPECT_TRUE(in.created);
  EXPECT_TRUE(in.persisted);
  EXPECT_TRUE(in.warnings.empty());
  EXPECT_TRUE(fs::exists(dir.file(kInstallationFileName)));
}

TEST(Installation, ARestartKeepsTheIdAndRaisesTheRun) {
  test::TempDir dir{"catenary-installation"};
  const Installation first = start(dir.path());
  for (std::uint64_t run = 2; run <= 4; ++run) {
    const Installation again = start(dir.path());
    EXPECT_EQ(again.id, first.id);
    EXPECT_EQ(again.run, run);
    EXPECT_FALSE(again.created);
    EXPECT_TRUE(again.persisted);
  }
  std::string error;
  const auto saved = read_installation(dir.path(), &error);
  ASSERT_TRUE(saved) << error;
  EXPECT_EQ(saved->id, first.id);
  EXPECT_EQ(saved->run, 4u);
}

// A lost state directory: a new id, so (installation_id, run, id) cannot repeat a key of the
// old directory even though the event ids start again at 1.
TEST(Installation, ADeletedStateDirectoryGivesANewId) {
  test::TempDir dir{"catenary-installation"};
  const std::string state = dir.file("state");
  fs::create_directory(state);
  const Installation before = start(state);
  start(state);
  fs::remove_all(state);
  fs::create_directory(state);
  const Installation after = start(state);
  EXPECT_NE(after.id, before.id);
  EXPECT_EQ(after.run, 1u);
  EXPECT_TRUE(after.created);
}

TEST(Installation, ABadFileIsKeptAsideAndANewIdMade) {
  test::TempDir dir{"catenary-installation"};
  const Installation before = start(dir.path());
  for (const char* text : {"{not json", R"({"format": "catenaryd-installation", "installation_id": "XYZ", "run": 3})",
                           R"({"format": "catenaryd-installation", "installation_id": "0123456789abcdef0123456789abcdef", "run": 0})",
                           "[]"}) {
    std::ofstream(dir.file(kInstallationFileName), std::ios::trunc) << text;
    const Installation in = start(dir.path());
    EXPECT_NE(in.id, before.id) << text;
    EXPECT_EQ(in.run, 1u) << text;
    EXPECT_TRUE(in.persisted) << text;
    ASSERT_EQ(in.warnings.size(), 1u) << text;
    EXPECT_NE(in.warnings[0].find(dir.file(kInstallationFileName)), std::string::npos) << in.warnings[0];
    EXPECT_TRUE(fs::exists(dir.file(std::string(kInstallationFileName) + ".bad"))) << text;
  }
}

// A read error (here EISDIR: root reads files whatever their mode) is not corruption: the
// file stays, and this run has an id of its own, different every time, never written.
TEST(Installation, AnUnreadableFileIsLeftAndTheRunGetsAnIdOfItsOwn) {
  test::TempDir dir{"catenary-installation"};
  fs::create_directory(dir.file(kInstallationFileName));
  const Installation a = start(dir.path());
  const Installation b = start(dir.path());
  EXPECT_TRUE(is_hex_id(a.id));
  EXPECT_NE(a.id, b.id);
  EXPECT_FALSE(a.persisted);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("cannot read"), std::string::npos) << a.warnings[0];
  EXPECT_TRUE(fs::is_directory(dir.file(kInstallationFileName)));
}

// The raised run cannot be written (here: its temporary file cannot be made): the same
// (id, run) would come again at the next start, so this run takes an id of its own.
TEST(Installation, ARunThatCannotBeSavedGetsAnIdOfItsOwn) {
  test::TempDir dir{"catenary-installation"};
  const Installation first = start(dir.path());
  fs::create_directory(dir.file(std::string(kInstallationFileName) + ".tmp"));
  const Installation second = start(dir.path());
  EXPECT_NE(second.id, first.id);
  EXPECT_FALSE(second.persisted);
  ASSERT_EQ(second.warnings.size(), 1u);
  EXPECT_NE(second.warnings[0].find(first.id + " run 2"), std::string::npos) << second.warnings[0];
  fs::remove(dir.file(std::string(kInstallationFileName) + ".tmp"));
  const Installation third = start(dir.path());
  EXPECT_EQ(third.id, first.id);
  EXPECT_EQ(third.run, 2u);  // run 2 was never on disk under this id, nor published under it
}

// 128 random bits: 10 000 ids without a repeat (a repeat would have probability ~1e-31).
TEST(Installation, RandomIdsDoNotRepeat) {
  std::set<std::string> seen;
  std::string error;
  for (int i = 0; i < 10000; ++i) {
    auto id = random_installation_id(&error);
    ASSERT_TRUE(id) << error;
    ASSERT_TRUE(is_hex_id(*id));
    ASSERT_TRUE(seen.insert(*id).second);
  }
}

}  // namespace
}  // namespace catenary::alarm
