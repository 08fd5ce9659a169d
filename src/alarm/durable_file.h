// Files that survive a crash (private to the alarm store): atomic replacement and fsync.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace catenary::alarm::durable {

// "<what> <file>: <strerror(errno)>".
std::string system_error(const std::string& what, const std::string& file, int err);

// Writes all of `data` to fd (retrying short writes and EINTR).
bool write_all(int fd, std::string_view data, int* err);

// Replaces `file` with `content` so that a crash leaves the old or the new content: writes
// `file`.tmp, fsyncs it, renames it over `file`, fsyncs the directory.
bool replace_file(const std::string& file, const std::string& content, std::string* error);

// fsync of a directory, making a rename or a new file in it durable.
bool sync_directory(const std::string& dir, std::string* error);

// Creates `dir` (one level, mode 0700) unless it exists.
bool ensure_directory(const std::string& dir, std::string* error);

enum class ReadStatus { kOk, kMissing, kFailed };
// The whole file; kMissing when it does not exist; kFailed with `error` otherwise.
ReadStatus read_file(const std::string& file, std::string* content, std::string* error);

// CRC-32 (IEEE 802.3, as zlib's crc32), for journal records.
std::uint32_t crc32(std::string_view data, std::uint32_t crc = 0);

std::string directory_of(const std::string& file);

// The UTC time now as "20261216T195500Z": a name part for the copies kept aside.
std::string utc_stamp();

}  // namespace catenary::alarm::durable
