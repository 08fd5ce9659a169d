#include "catenary/alarm/outbox.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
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

std::unique_ptr<Outbox> Outbox::open(const std::string& dir, std::string* error,
                                     OutboxOptions options) {
  if (!durable::ensure_directory(dir, error)) return nullptr;
  std::unique_ptr<Outbox> box(new Outbox(dir, dir + "/" + kOutboxFileName, options));
  std::string text, read_error;
  const auto status = durable::read_file(box->file_, &text, &read_error);
  if (status == durable::ReadStatus::kFailed) {
    if (error) *error = read_error;
    return nullptr;
  }
  // Replay the journal; the first record that is incomplete or does not check ends it.
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto rec = parse_record(text, pos);
    if (!rec) break;
    pos += rec->bytes;
    switch (rec->kind) {
      case 'A':
        box->pending_[rec->id] = rec->message;
        box->max_id_ = std::max(box->max_id_, rec->id);
        break;
      case 'D':
        box->pending_.erase(rec->id);
        break;
      case 'H':
        box->max_id_ = std::max(box->max_id_, rec->id);
        break;
    }
  }
  if (pos < text.size()) {
    // A crash while appending leaves a torn last record: expected, and nothing acknowledged
    // is lost (its add never returned true). Anything else there is kept aside for a person.
    const std::string aside = box->file_ + ".damaged";
    std::string msg = box->file_ + ": ignored the last " + std::to_string(text.size() - pos) +
                      " bytes from offset " + std::to_string(pos) +
                      " (an incomplete or damaged record, e.g. from a crash while writing)";
    std::string copy_error;
    if (durable::replace_file(aside, text, &copy_error)) msg += "; the journal as found is kept in " + aside;
    else msg += "; could not keep a copy: " + copy_error;
    box->warnings_.push_back(msg);
  }
  // Start from a clean journal: the pending messages only, after the high-water mark. This
  // also drops a torn tail so that new records never follow garbage.
  if (!box->compact(error)) return nullptr;
  return box;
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

bool Outbox::add(const OutboxMessage& message, std::string* error) {
  std::lock_guard lock(mutex_);
  if (message.id == 0) {
    if (error) *error = "outbox: message id 0 is not allowed";
    return false;
  }
  if (pending_.count(message.id)) {
    if (error) *error = "outbox: message " + std::to_string(message.id) + " is already pending";
    return false;
  }
  if (!append(add_record(message), true, error)) return false;
  pending_[message.id] = message;
  max_id_ = std::max(max_id_, message.id);
  return true;
}

// A delivery record is not fsynced: if a crash loses it the message is published again,
// which the at-least-once contract allows (receivers drop duplicates by id).
bool Outbox::mark_delivered(std::uint64_t id, std::string* error) {
  std::lock_guard lock(mutex_);
  if (!pending_.count(id)) {
    if (error) *error = "outbox: message " + std::to_string(id) + " is not pending";
    return false;
  }
  if (!append(done_record(id), false, error)) return false;
  pending_.erase(id);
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
