// The outbox: alarm messages that must reach the broker survive a crash. A message is added
// (durably, fsync) before it is published and leaves only when the broker has acknowledged
// it; at start the pending ones are published again, in id order. Delivery is at least once:
// receivers drop duplicates by (installation_id, run, id) (docs/alarms.md, "The outbox
// guarantee").
//
// On disk: an append-only journal `outbox.journal` in its directory, one record per add or
// delivery, each with a CRC-32, rewritten (atomically) without the delivered ones when all
// are delivered or when most are. A torn last record (crash mid-write) is ignored with a
// warning; a damaged record inside the journal is skipped and the valid records after it are
// kept (resync on the next record that checks). Either way the journal as found is kept in a
// timestamped `outbox.journal.damaged-<UTC time>`.
//
// When the disk fails (ENOSPC, EIO, a failed fsync) the outbox does not lose a message: it
// keeps every pending one in memory, says it is not durable (problem()), and retry() rewrites
// the whole journal once the disk takes it again. A journal that cannot be read at open is
// left as it is (a read error is not corruption) and read again by retry().
// Thread-safe: the network thread may mark deliveries while another adds.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace catenary::alarm {

inline constexpr const char* kOutboxFileName = "outbox.journal";

struct OutboxMessage {
  std::uint64_t id = 0;  // the alarm event id: unique, and the replay order
  std::string topic;
  std::string payload;
  bool retain = false;
  bool operator==(const OutboxMessage&) const = default;
};

struct OutboxOptions {
  // Rewrite the journal once this many delivery records have piled up and they
  // are at least as many as the pending messages (it is always rewritten when nothing is
  // pending).
  std::size_t compact_after_delivered = 1024;
};

// What add() did with a message.
enum class Added {
  kDurable,   // in the journal, fsynced
  kInMemory,  // pending, but the journal could not take it (problem() says why): retry()
  kRefused,   // id 0 or an id already pending: not added
};

class Outbox {
 public:
  // Opens (creating the directory and its journal when absent) and reads the journal. Never
  // fails: when the directory or the journal cannot be made, read or written the outbox
  // keeps its messages in memory and problem() says why. What open() found damaged and
  // skipped is in warnings().
  static std::unique_ptr<Outbox> open(const std::string& dir, OutboxOptions options = {});
  ~Outbox();
  Outbox(const Outbox&) = delete;
  Outbox& operator=(const Outbox&) = delete;

  // kDurable, or kInMemory with `error` naming the file and the system error (the message is
  // pending all the same), or kRefused with `error`.
  Added add(const OutboxMessage& message, std::string* error);
  // The broker acknowledged `id`: it is no longer pending. False when it was not pending
  // (e.g. a duplicate acknowledgement). A delivery record the journal cannot take makes the
  // outbox not durable (the journal then still holds the message: published again at a
  // start before retry() succeeded, which the at-least-once contract allows).
  bool mark_delivered(std::uint64_t id);

  // Nothing when the journal on disk holds every pending message; else why not (the file
  // and the system error), as the last failure said it.
  std::optional<std::string> problem() const;
  bool durable() const { return !problem(); }
  // When not durable: reads a journal that could not be read at open (its pending messages
  // join these; the count of messages it brought is returned in `found`), then rewrites the
  // journal with every pending message. True when the outbox is durable again.
  bool retry(std::size_t* found = nullptr);

  std::vector<OutboxMessage> pending() const;  // in id order
  std::size_t pending_count() const;
  // The largest id ever added (kept across compaction): the engine must issue ids above it.
  std::uint64_t max_id() const;
  // What open() found and dropped (torn tail) or kept aside (a damaged journal's copy).
  const std::vector<std::string>& warnings() const { return warnings_; }

  const std::string& file() const { return file_; }
  std::size_t journal_bytes() const;  // for tests and metrics

 private:
  Outbox(std::string dir, std::string file, OutboxOptions options);
  // With mutex_ held:
  bool read_journal(std::size_t* found);  // false: unreadable (problem_ set)
  bool append(const std::string& record, bool sync, std::string* error);
  bool compact(std::string* error);
  bool maybe_compact(std::string* error);
  void fail(std::string why);  // not durable from now on, until retry()

  mutable std::mutex mutex_;
  std::string dir_, file_;
  OutboxOptions options_;
  int fd_ = -1;
  std::map<std::uint64_t, OutboxMessage> pending_;
  std::uint64_t max_id_ = 0;
  std::size_t delivered_records_ = 0;  // done records in the journal since the last rewrite
  std::size_t bytes_ = 0;
  bool journal_unread_ = false;         // the journal exists but could not be read
  std::optional<std::string> problem_;  // set: the journal does not hold every pending message
  std::vector<std::string> warnings_;
};

}  // namespace catenary::alarm
