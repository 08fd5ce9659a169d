// The outbox: alarm messages that must reach the broker survive a crash. A message is added
// (durably, fsync) before it is published and leaves only when the broker has acknowledged
// it; at start the pending ones are published again, in id order. Delivery is at least once:
// receivers drop duplicates by id (docs/alarms.md, "The outbox guarantee").
//
// On disk: an append-only journal `outbox.journal` in its directory, one record per add or
// delivery, each with a CRC-32, rewritten (atomically) without the delivered ones when all
// are delivered or when most are. A torn last record (crash mid-write) is ignored with a
// warning. Thread-safe: the network thread may mark deliveries while another adds.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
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

class Outbox {
 public:
  // Opens (creating the directory's journal when absent) and reads the journal. nullptr and
  // `error` naming the file when it cannot be read or written; problems that lose nothing
  // but a torn tail are warnings().
  static std::unique_ptr<Outbox> open(const std::string& dir, std::string* error,
                                      OutboxOptions options = {});
  ~Outbox();
  Outbox(const Outbox&) = delete;
  Outbox& operator=(const Outbox&) = delete;

  // Durable when true. Refused (false, `error`) for id 0, an id already pending, or a
  // write/fsync failure.
  bool add(const OutboxMessage& message, std::string* error);
  // The broker acknowledged `id`: it is no longer pending. False when it was not pending
  // (e.g. a duplicate acknowledgement) or the journal could not be written (the message then
  // stays pending and is published again at the next start).
  bool mark_delivered(std::uint64_t id, std::string* error = nullptr);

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
  bool append(const std::string& record, bool sync, std::string* error);
  bool compact(std::string* error);  // with mutex_ held
  bool maybe_compact(std::string* error);

  mutable std::mutex mutex_;
  std::string dir_, file_;
  OutboxOptions options_;
  int fd_ = -1;
  std::map<std::uint64_t, OutboxMessage> pending_;
  std::uint64_t max_id_ = 0;
  std::size_t delivered_records_ = 0;  // done records in the journal since the last rewrite
  std::size_t bytes_ = 0;
  std::vector<std::string> warnings_;
};

}  // namespace catenary::alarm
