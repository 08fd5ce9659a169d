#include "catenary/alarm/outbox.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <ctime>
#include <optional>
#include <vector>
#include <fmt/format.h>

#include "durable_file.h"

namespace catenary::alarm {

// Journal records, each ending in '\n', each with the CRC-32 (8 hex digits) of everything
// before the CRC's field plus, for an add, its body:
//   A <id> <retain 0|1> <topic bytes> <payload bytes> <crc>\n<topic><payload>\n
//   D <id> <crc>\n           the message id was delivered
//   H <max id> <crc>\n       the largest id ever added (first record after a rewrite)
// Lengths make topics and payloads binary-safe; the CRC catches a torn or garbled record.
namespace {

constexpr std::size_t kMaxRecordBytes = 64u << 20;  // far above any MQTT alarm payload

std::string hex8(std::uint32_t v) { return fmt::format("{:08x}", v); }

std::string with_crc(const std::string& head, std::string_view body = {}) {
  const std::uint32_t crc = durable::crc32(body, durable::crc32(head));
  return head + " " + hex8(crc) + "\n";
}

std::string add_record(const OutboxMessage& m) {
  const std::string head = "A " + std::to_string(m.id) + " " + (m.retain ? "1" : "0") + " " +
                           std::to_string(m.topic.size()) + " " + std::to_string(m.payload.size());
  const std::string body = m.topic + m.payload;
  return with_crc(head, body) + body + "\n";
}

std::string done_record(std::uint64_t id) { return with_crc("D " + std::to_string(id)); }
std::string high_water_record(std::uint64_t id) { return with_crc("H " + std::to_string(id)); }

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  size_t p = 0;
  while (p <= line.size()) {
    const size_t q = line.find(' ', p);
    const size_t end = q == std::string_view::npos ? line.size() : q;
    out.push_back(line.substr(p, end - p));
    if (q == std::string_view::npos) break;
    p = q + 1;
  }
  return out;
}

template <typename T>
bool parse_uint(std::string_view s, T* out, int base = 10) {
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out, base);
  return ec == std::errc() && ptr == s.data() + s.size();
}

// One parsed record.
struct Record {
  char kind = 0;
  std::uint64_t id = 0;
  OutboxMessage message;
  std::size_t bytes = 0;
};

// Parses the record at `text[pos]`, or nullopt when it is incomplete or does not check.
std::optional<Record> parse_record(std::string_view text, std::size_t pos) {
  const size_t eol = text.find('\n', pos);
  if (eol == std::string_view::npos || eol - pos > 256) return std::nullopt;
  const std::string_view line = text.substr(pos, eol - pos);
  const auto fields = split(line);
  if (fields.size() < 3 || fields[0].size() != 1) return std::nullopt;
  std::uint32_t crc = 0;
  if (fields.back().size() != 8 || !parse_uint(fields.back(), &crc, 16)) return std::nullopt;
  const std::string_view head = line.substr(0, line.size() - 9);
  Record r;
  r.kind = fields[0][0];
  if (!parse_uint(fields[1], &r.id)) return std::nullopt;
  if ((r.kind == 'D' || r.kind == 'H') && fields.size() == 3) {
    if (durable::crc32(head) != crc) return std::nullopt;
    r.bytes = eol + 1 - pos;
    return r;
  }
  if (r.kind != 'A' || fields.size() != 6) return std::nullopt;
  std::size_t topic_bytes = 0, payload_bytes = 0;
  if (fields[2] != "0" && fields[2] != "1") return std::nullopt;
  if (!parse_uint(fields[3], &topic_bytes) || !parse_uint(fields[4], &payload_bytes))
    return std::nullopt;
  if (topic_bytes > kMaxRecordBytes || payload_bytes > kMaxRecordBytes) return std::nullopt;
  const size_t body_at = eol + 1, body_bytes = topic_bytes + payload_bytes;
  if (text.size() < body_at + body_bytes + 1 || text[body_at + body_bytes] != '\n')
    return std::nullopt;
  const std::string_view body = text.substr(body_at, body_bytes);
  if (durable::crc32(body, durable::crc32(head)) != crc) return std::nullopt;
  r.message.id = r.id;
  r.message.retain = fields[2] == "1";
  r.message.topic = std::string(body.substr(0, topic_bytes));
  r.message.payload = std::string(body.substr(topic_bytes));
  r.bytes = body_at + body_bytes + 1 - pos;
  return r;
}

}  // namespace

Outbox::Outbox(std::string dir, std::string file, OutboxOptions options)
    : dir_(std::move(dir)), file_(std::move(file)), options_(options) {}

Outbox::~Outbox() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<Outbox> Outbox::open(const std::string& dir, OutboxOptions options) {
  std::unique_ptr<Outbox> box(new Outbox(dir, dir + "/" + kOutboxFileName, options));
  std::lock_guard lock(box->mutex_);
  std::string error;
  const bool dir_ok = durable::ensure_directory(dir, &error);
  // Read even when the directory cannot be made or written: an existing journal's pending
  // messages are published all the same.
  const bool read = box->read_journal(nullptr);
  if (!dir_ok) {
    box->fail(error);
  } else if (read && !box->compact(&error)) {
    // Start from a clean journal: the pending messages only, after the high-water mark. This
    // also drops a torn tail so that new records never follow garbage.
    box->fail(error);
  }
  return box;
}

namespace {

// The next position after `pos` where a record that checks begins (a record begins a line),
// or npos.
std::size_t next_record(std::string_view text, std::size_t pos) {
  for (std::size_t at = text.find('\n', pos); at != std::string_view::npos; at = text.find('\n', at + 1))
    if (at + 1 < text.size() && parse_record(text, at + 1)) return at + 1;
  return std::string_view::npos;
}

}  // namespace

bool Outbox::read_journal(std::size_t* found) {
  std::string text, error;
  const auto status = durable::read_file(file_, &text, &error);
  if (status == durable::ReadStatus::kFailed) {
    journal_unread_ = true;
    fail(error + " (the journal is left as it is and read again later)");
    return false;
  }
  journal_unread_ = false;
  // Replay the journal. A record that is incomplete or does not check is skipped up to the
  // next record that checks: a damaged sector or a torn write inside the file must not throw
  // away the valid records after it.
  std::size_t pos = 0, added = 0;
  std::vector<std::string> skipped;
  while (pos < text.size()) {
    const auto rec = parse_record(text, pos);
    if (!rec) {
      const std::size_t next = next_record(text, pos);
      if (next == std::string_view::npos) {
        // A crash while appending leaves a torn last record: expected, and nothing
        // acknowledged is lost (its add never returned kDurable).
        skipped.push_back("ignored the last " + std::to_string(text.size() - pos) + " bytes from offset " +
                          std::to_string(pos) + " (an incomplete or damaged record, e.g. from a crash while writing)");
        break;
      }
      skipped.push_back("skipped " + std::to_string(next - pos) + " damaged bytes at offset " + std::to_string(pos) +
                        " (a record that does not check; the records after them are kept)");
      pos = next;
      continue;
    }
    pos += rec->bytes;
    switch (rec->kind) {
      case 'A':
        if (pending_.count(rec->id)) break;  // (retry) the same id issued again meanwhile: kept
        pending_[rec->id] = rec->message;
        max_id_ = std::max(max_id_, rec->id);
        ++added;
        break;
      case 'D':
        if (pending_.erase(rec->id) && added > 0) --added;
        break;
      case 'H':
        max_id_ = std::max(max_id_, rec->id);
        break;
    }
  }
  if (!skipped.empty()) {
    // Kept for a person, with the time in its name: each damage found has its own copy.
    std::string aside = file_ + ".damaged-" + durable::utc_stamp();
    for (int n = 2; ::access(aside.c_str(), F_OK) == 0; ++n) aside = file_ + ".damaged-" + durable::utc_stamp() + "-" + std::to_string(n);
    std::string copy_error;
    const std::string kept = durable::replace_file(aside, text, &copy_error)
                                 ? "; the journal as found is kept in " + aside
                                 : "; could not keep a copy: " + copy_error;
    for (const std::string& s : skipped) warnings_.push_back(file_ + ": " + s + kept);
  }
  if (found) *found = added;
  return true;
}

void Outbox::fail(std::string why) { problem_ = std::move(why); }

std::optional<std::string> Outbox::problem() const {
  std::lock_guard lock(mutex_);
  return problem_;
}

bool Outbox::retry(std::size_t* found) {
  std::lock_guard lock(mutex_);
  if (found) *found = 0;
  if (!problem_) return true;
  std::string error;
  if (!durable::ensure_directory(dir_, &error)) {
    fail(error);
    return false;
  }
  if (journal_unread_ && !read_journal(found)) return false;
  if (!compact(&error)) {
    fail(error);
    return false;
  }
  problem_.reset();
  return true;
}

bool Outbox::compact(std::string* error) {
  std::string content = high_water_record(max_id_);
  for (const auto& [id, m] : pending_) content += add_record(m);
  if (!durable::replace_file(file_, content, error)) return false;
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(file_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) {
    if (error) *error = durable::system_error("cannot open", file_, errno);
    return false;
  }
  bytes_ = content.size();
  delivered_records_ = 0;
  return true;
}

bool Outbox::append(const std::string& record, bool sync, std::string* error) {
  if (fd_ < 0) {
    if (error) *error = file_ + ": journal not open";
    return false;
  }
  int err = 0;
  bool ok = durable::write_all(fd_, record, &err);
  if (ok && sync && ::fdatasync(fd_) != 0) {
    ok = false;
    err = errno;
  }
  if (!ok) {
    // Cut a partial record off so that later records do not follow garbage.
    if (::ftruncate(fd_, static_cast<off_t>(bytes_)) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
    if (error) *error = durable::system_error("cannot write", file_, err);
    return false;
  }
  bytes_ += record.size();
  return true;
}

Added Outbox::add(const OutboxMessage& message, std::string* error) {
  std::lock_guard lock(mutex_);
  if (message.id == 0) {
    if (error) *error = "outbox: message id 0 is not allowed";
    return Added::kRefused;
  }
  if (pending_.count(message.id)) {
    if (error) *error = "outbox: message " + std::to_string(message.id) + " is already pending";
    return Added::kRefused;
  }
  pending_[message.id] = message;
  max_id_ = std::max(max_id_, message.id);
  // Not durable: nothing is appended until retry() has rewritten the whole journal (a record
  // after a missing one would not make the journal whole).
  if (problem_) {
    if (error) *error = *problem_;
    return Added::kInMemory;
  }
  std::string why;
  if (!append(add_record(message), true, &why)) {
    fail(why);
    if (error) *error = why;
    return Added::kInMemory;
  }
  return Added::kDurable;
}

// A delivery record is not fsynced: if a crash loses it the message is published again,
// which the at-least-once contract allows (receivers drop duplicates).
bool Outbox::mark_delivered(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  if (!pending_.erase(id)) return false;
  if (problem_) return true;  // retry() rewrites the journal without it
  std::string why;
  if (!append(done_record(id), false, &why)) {
    fail(why);
    return true;
  }
  ++delivered_records_;
  // A failed rewrite loses nothing (the journal as it is stays valid): it is retried at the
  // next delivery or start.
  std::string compact_error;
  maybe_compact(&compact_error);
  return true;
}

// Rewrites when nothing is pending (the journal shrinks to its high-water mark), or when
// delivered records dominate a long journal.
bool Outbox::maybe_compact(std::string* error) {
  const bool all_done = pending_.empty() && delivered_records_ > 0;
  const bool mostly_done = delivered_records_ >= options_.compact_after_delivered &&
                           delivered_records_ >= pending_.size();
  if (!all_done && !mostly_done) return true;
  return compact(error);
}

std::vector<OutboxMessage> Outbox::pending() const {
  std::lock_guard lock(mutex_);
  std::vector<OutboxMessage> out;
  out.reserve(pending_.size());
  for (const auto& [id, m] : pending_) out.push_back(m);
  return out;
}

std::size_t Outbox::pending_count() const {
  std::lock_guard lock(mutex_);
  return pending_.size();
}

std::uint64_t Outbox::max_id() const {
  std::lock_guard lock(mutex_);
  return max_id_;
}

std::size_t Outbox::journal_bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

}  // namespace catenary::alarm
