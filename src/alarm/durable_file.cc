#include "durable_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <boost/crc.hpp>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace catenary::alarm::durable {

std::string system_error(const std::string& what, const std::string& file, int err) {
  return what + " " + file + ": " + std::strerror(err);
}

bool write_all(int fd, std::string_view data, int* err) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      if (err) *err = errno;
      return false;
    }
    data.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

std::string utc_stamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &tm);
  return text;
}

std::string directory_of(const std::string& file) {
  const auto slash = file.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return file.substr(0, slash);
}

bool sync_directory(const std::string& dir, std::string* error) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    if (error) *error = system_error("cannot open directory", dir, errno);
    return false;
  }
  const bool ok = ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok && error) *error = system_error("cannot fsync directory", dir, err);
  return ok;
}

bool ensure_directory(const std::string& dir, std::string* error) {
  if (::mkdir(dir.c_str(), 0700) == 0) return sync_directory(directory_of(dir), error);
  if (errno == EEXIST) {
    struct stat st {};
    if (::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return true;
    if (error) *error = "not a directory: " + dir;
    return false;
  }
  if (error) *error = system_error("cannot create directory", dir, errno);
  return false;
}

bool replace_file(const std::string& file, const std::string& content, std::string* error) {
  const std::string tmp = file + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (error) *error = system_error("cannot create", tmp, errno);
    return false;
  }
  int err = 0;
  if (!write_all(fd, content, &err)) {
    ::close(fd);
    ::unlink(tmp.c_str());
    if (error) *error = system_error("cannot write", tmp, err);
    return false;
  }
  if (::fsync(fd) != 0) {
    err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    if (error) *error = system_error("cannot fsync", tmp, err);
    return false;
  }
  if (::close(fd) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    if (error) *error = system_error("cannot close", tmp, err);
    return false;
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    if (error) *error = system_error("cannot rename " + tmp + " to", file, err);
    return false;
  }
  return sync_directory(directory_of(file), error);
}

ReadStatus read_file(const std::string& file, std::string* content, std::string* error) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return ReadStatus::kMissing;
    if (error) *error = system_error("cannot open", file, errno);
    return ReadStatus::kFailed;
  }
  content->clear();
  std::array<char, 65536> buf;
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      if (error) *error = system_error("cannot read", file, errno);
      ::close(fd);
      return ReadStatus::kFailed;
    }
    if (n == 0) break;
    content->append(buf.data(), static_cast<size_t>(n));
  }
  ::close(fd);
  return ReadStatus::kOk;
}

// CRC-32 (IEEE 802.3, reflected, as zlib's): Boost.CRC's crc_32_type. Continuing from an
// earlier checksum starts from its remainder ~crc, which Boost takes unreflected for a
// reflected CRC: bit-reversed.
std::uint32_t crc32(std::string_view data, std::uint32_t crc) {
  std::uint32_t remainder = ~crc, unreflected = 0;
  for (int i = 0; i < 32; ++i, remainder >>= 1) unreflected = (unreflected << 1) | (remainder & 1u);
  boost::crc_32_type c(unreflected);
  c.process_bytes(data.data(), data.size());
  return c.checksum();
}

}  // namespace catenary::alarm::durable
