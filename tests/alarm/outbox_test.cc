#include "catenary/alarm/outbox.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "temp_dir.h"  // tests/support

namespace catenary::alarm {
namespace {

OutboxMessage message(std::uint64_t id) {
  return {id, "catenary/yaoqiao/main/event/alarm",
          R"({"id": )" + std::to_string(id) + R"(, "message": "catenaries 3# and 4#"})", false};
}

std::unique_ptr<Outbox> open_ok(const std::string& dir) {
  auto box = Outbox::open(dir);
  EXPECT_TRUE(box->durable()) << box->problem().value_or("");
  return box;
}

// The timestamped copies of a damaged journal in `dir`.
std::vector<std::string> damaged_copies(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind(std::string(kOutboxFileName) + ".damaged-", 0) == 0)
      out.push_back(e.path().string());
  return out;
}

std::vector<std::uint64_t> ids(const std::vector<OutboxMessage>& list) {
  std::vector<std::uint64_t> out;
  for (const auto& m : list) out.push_back(m.id);
  return out;
}

TEST(Outbox, PendingMessagesSurviveAReopenInIdOrder) {
  test::TempDir dir{"catenary-alarm"};
  {
    auto box = open_ok(dir.path());
    std::string error;
    OutboxMessage retained = message(7);
    retained.retain = true;
    retained.payload = std::string("line\nbreak, NUL \0 and \xff", 24);  // binary-safe
    ASSERT_EQ(box->add(message(9), &error), Added::kDurable) << error;
    ASSERT_EQ(box->add(retained, &error), Added::kDurable) << error;
    ASSERT_EQ(box->add(message(8), &error), Added::kDurable) << error;
    EXPECT_TRUE(box->mark_delivered(8));
    EXPECT_FALSE(box->mark_delivered(8));   // already delivered
    EXPECT_FALSE(box->mark_delivered(100)); // never added
    EXPECT_EQ(box->add(message(9), &error), Added::kRefused);
    EXPECT_EQ(error, "outbox: message 9 is already pending");
    EXPECT_EQ(box->add(message(0), &error), Added::kRefused);
  }  // no clean shutdown step: what add() returned true for is on disk
  auto box = open_ok(dir.path());
  EXPECT_TRUE(box->warnings().empty());
  const auto pending = box->pending();
  ASSERT_EQ(ids(pending), (std::vector<std::uint64_t>{7, 9}));
  EXPECT_TRUE(pending[0].retain);
  EXPECT_EQ(pending[0].payload, std::string("line\nbreak, NUL \0 and \xff", 24));
  EXPECT_EQ(pending[1], message(9));
  EXPECT_EQ(box->max_id(), 9u);
}

TEST(Outbox, ATornLastRecordIsIgnoredWithAWarning) {
  test::TempDir dir{"catenary-alarm"};
  std::uintmax_t size_after_two = 0;
  {
    auto box = open_ok(dir.path());
    std::string error;
    ASSERT_EQ(box->add(message(1), &error), Added::kDurable);
    ASSERT_EQ(box->add(message(2), &error), Added::kDurable);
    size_after_two = std::filesystem::file_size(box->file());
    ASSERT_EQ(box->add(message(3), &error), Added::kDurable);
  }
  const auto file = dir.file(kOutboxFileName);
  const auto full = std::filesystem::file_size(file);
  // Cut the last record at every point inside it: each time the first two come back.
  for (std::uintmax_t cut = size_after_two + 1; cut < full; cut += 7) {
    test::TempDir copy_dir("catenary-alarm-cut-" + std::to_string(cut));
    std::filesystem::copy_file(file, copy_dir.file(kOutboxFileName));
    std::filesystem::resize_file(copy_dir.file(kOutboxFileName), cut);
    auto box = open_ok(copy_dir.path());
    ASSERT_EQ(ids(box->pending()), (std::vector<std::uint64_t>{1, 2})) << "cut at " << cut;
    ASSERT_EQ(box->warnings().size(), 1u);
    EXPECT_NE(box->warnings()[0].find("ignored the last " + std::to_string(cut - size_after_two) +
                                      " bytes"),
              std::string::npos)
        << box->warnings()[0];
    // The journal is usable again: a new record does not follow the garbage.
    std::string error;
    ASSERT_EQ(box->add(message(4), &error), Added::kDurable) << error;
    box.reset();
    box = open_ok(copy_dir.path());
    EXPECT_EQ(ids(box->pending()), (std::vector<std::uint64_t>{1, 2, 4}));
    EXPECT_TRUE(box->warnings().empty());
  }
}

TEST(Outbox, AGarbledRecordIsNotTakenForAMessage) {
  test::TempDir dir{"catenary-alarm"};
  {
    auto box = open_ok(dir.path());
    std::string error;
    ASSERT_EQ(box->add(message(1), &error), Added::kDurable);
  }
  const auto file = dir.file(kOutboxFileName);
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(-5, std::ios::end);
  f.put('X');  // inside the payload: the CRC no longer matches
  f.close();
  auto box = open_ok(dir.path());
  EXPECT_TRUE(box->pending().empty());
  ASSERT_EQ(box->warnings().size(), 1u);
  EXPECT_EQ(damaged_copies(dir.path()).size(), 1u);
}

TEST(Outbox, ManyMessagesAndCompactionKeepOnlyThePending) {
  test::TempDir dir{"catenary-alarm"};
  OutboxOptions options;
  options.compact_after_delivered = 50;  // the default (1024) would need many more messages
  const std::uint64_t n = 400;
  {
    std::string error;
    auto box = Outbox::open(dir.path(), options);
    ASSERT_TRUE(box->durable()) << box->problem().value_or("");
    for (std::uint64_t id = 1; id <= n; ++id) ASSERT_EQ(box->add(message(id), &error), Added::kDurable);
    const auto all_bytes = box->journal_bytes();
    for (std::uint64_t id = 1; id <= n; id += 2) ASSERT_TRUE(box->mark_delivered(id));
    EXPECT_EQ(box->pending_count(), n / 2);
    // Compaction ran (as many delivered as pending): the journal is about half.
    EXPECT_LT(box->journal_bytes(), all_bytes * 3 / 4);
    EXPECT_EQ(box->journal_bytes(), std::filesystem::file_size(box->file()));
  }
  {
    auto box = open_ok(dir.path());
    const auto pending = box->pending();
    ASSERT_EQ(pending.size(), n / 2);
    for (size_t i = 0; i < pending.size(); ++i) ASSERT_EQ(pending[i], message(2 * (i + 1)));
    for (const auto& m : pending) ASSERT_TRUE(box->mark_delivered(m.id));
    // All delivered: the journal shrinks to its high-water mark record.
    EXPECT_EQ(box->journal_bytes(), std::filesystem::file_size(box->file()));
    EXPECT_LT(box->journal_bytes(), 32u);
    EXPECT_EQ(box->max_id(), n);
  }
  auto box = open_ok(dir.path());
  EXPECT_TRUE(box->pending().empty());
  EXPECT_EQ(box->max_id(), n);  // kept across compaction, so ids are never reissued
}

TEST(Outbox, CompactsWhenAllAreDelivered) {
  test::TempDir dir{"catenary-alarm"};
  auto box = open_ok(dir.path());
  const auto empty_bytes = box->journal_bytes();
  std::string error;
  ASSERT_EQ(box->add(message(5), &error), Added::kDurable);
  ASSERT_EQ(box->add(message(6), &error), Added::kDurable);
  EXPECT_GT(box->journal_bytes(), empty_bytes);
  ASSERT_TRUE(box->mark_delivered(5));
  EXPECT_GT(box->journal_bytes(), empty_bytes);
  ASSERT_TRUE(box->mark_delivered(6));
  EXPECT_EQ(std::filesystem::file_size(box->file()), box->journal_bytes());
  EXPECT_LE(box->journal_bytes(), empty_bytes + 1);  // "H 6 ..." vs "H 0 ..."
}

TEST(Outbox, ADirectoryThatCannotBeMadeGivesAnOutboxInMemoryThatSaysWhy) {
  test::TempDir dir{"catenary-alarm"};
  std::ofstream(dir.file("file")) << "x";
  auto box = Outbox::open(dir.file("file"));
  ASSERT_FALSE(box->durable());
  EXPECT_NE(box->problem()->find("not a directory"), std::string::npos) << *box->problem();
  std::string error;
  EXPECT_EQ(box->add(message(1), &error), Added::kInMemory);
  EXPECT_NE(error.find("not a directory"), std::string::npos) << error;
  EXPECT_EQ(ids(box->pending()), (std::vector<std::uint64_t>{1}));
  EXPECT_FALSE(box->retry());
  // The directory becomes possible: retry() writes the journal with the message in it.
  std::filesystem::remove(dir.file("file"));
  EXPECT_TRUE(box->retry());
  EXPECT_TRUE(box->durable());
  EXPECT_EQ(ids(open_ok(dir.file("file"))->pending()), (std::vector<std::uint64_t>{1}));
}

// A damaged record inside the journal (a bad sector, a garbled write) costs that record only:
// the records after it are read, and the journal as found is kept with the time in its name.
TEST(Outbox, ADamagedRecordInsideTheJournalIsSkippedAndTheRecordsAfterItAreKept) {
  test::TempDir dir{"catenary-alarm"};
  std::uintmax_t after_one = 0, after_two = 0;
  {
    auto box = open_ok(dir.path());
    std::string error;
    ASSERT_EQ(box->add(message(1), &error), Added::kDurable);
    after_one = std::filesystem::file_size(box->file());
    ASSERT_EQ(box->add(message(2), &error), Added::kDurable);
    after_two = std::filesystem::file_size(box->file());
    ASSERT_EQ(box->add(message(3), &error), Added::kDurable);
    ASSERT_EQ(box->add(message(4), &error), Added::kDurable);
    ASSERT_TRUE(box->mark_delivered(4));
  }
  const auto file = dir.file(kOutboxFileName);
  // Garble a byte in the middle of record 2's header, then one in its body: each time 1, 3
  // come back (4 was delivered after the damage: its delivery record is read too).
  for (const std::uintmax_t at : {after_one + 2, (after_one + after_two) / 2 + 10}) {
    test::TempDir copy_dir("catenary-alarm-garbled-" + std::to_string(at));
    std::filesystem::copy_file(file, copy_dir.file(kOutboxFileName));
    {
      std::fstream f(copy_dir.file(kOutboxFileName), std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(at));
      f.put('#');
    }
    auto box = open_ok(copy_dir.path());
    EXPECT_EQ(ids(box->pending()), (std::vector<std::uint64_t>{1, 3})) << "garbled at " << at;
    ASSERT_EQ(box->warnings().size(), 1u);
    EXPECT_NE(box->warnings()[0].find("damaged bytes at offset " + std::to_string(after_one)), std::string::npos)
        << box->warnings()[0];
    EXPECT_NE(box->warnings()[0].find("the records after them are kept"), std::string::npos);
    const auto copies = damaged_copies(copy_dir.path());
    ASSERT_EQ(copies.size(), 1u);
    EXPECT_EQ(std::filesystem::file_size(copies[0]), std::filesystem::file_size(file));
    // The journal was rewritten clean: the next open finds nothing wrong, and a second damage
    // gets a copy of its own.
    box.reset();
    EXPECT_TRUE(open_ok(copy_dir.path())->warnings().empty());
    EXPECT_EQ(damaged_copies(copy_dir.path()).size(), 1u);
  }
}

TEST(Outbox, AJournalThatCannotBeReadIsLeftAsItIsAndReadByARetry) {
  test::TempDir dir{"catenary-alarm"};
  {
    auto box = open_ok(dir.path());
    std::string error;
    ASSERT_EQ(box->add(message(1), &error), Added::kDurable);
    ASSERT_EQ(box->add(message(2), &error), Added::kDurable);
  }
  const auto file = dir.file(kOutboxFileName);
  const std::string kept = dir.file("journal-kept");
  std::filesystem::rename(file, kept);
  std::filesystem::create_directory(file);  // read(2) fails with EISDIR: not corruption
  auto box = Outbox::open(dir.path());
  ASSERT_FALSE(box->durable());
  EXPECT_NE(box->problem()->find("cannot read"), std::string::npos) << *box->problem();
  EXPECT_TRUE(box->warnings().empty());
  std::string error;
  EXPECT_EQ(box->add(message(3), &error), Added::kInMemory);
  EXPECT_TRUE(box->mark_delivered(3));
  EXPECT_EQ(box->add(message(4), &error), Added::kInMemory);
  std::size_t found = 9;
  EXPECT_FALSE(box->retry(&found));
  EXPECT_EQ(found, 0u);
  // The journal is readable again: its messages join the one still pending.
  std::filesystem::remove(file);
  std::filesystem::rename(kept, file);
  EXPECT_TRUE(box->retry(&found));
  EXPECT_EQ(found, 2u);
  EXPECT_EQ(ids(box->pending()), (std::vector<std::uint64_t>{1, 2, 4}));
  EXPECT_EQ(box->max_id(), 4u);
  box.reset();
  EXPECT_EQ(ids(open_ok(dir.path())->pending()), (std::vector<std::uint64_t>{1, 2, 4}));
}

}  // namespace
}  // namespace catenary::alarm
