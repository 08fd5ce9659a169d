#include "catenary/alarm/installation.h"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "catenary/json/reader.h"
#include "durable_file.h"

namespace catenary::alarm {

namespace {

constexpr const char* kInstallationFormat = "catenaryd-installation";
constexpr int kInstallationVersion = 1;
constexpr std::size_t kInstallationIdBytes = 16;

bool fill_random_bytes(unsigned char* buf, std::size_t n) {
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::getrandom(buf + got, n - got, 0);
    if (r < 0) {
      if (errno == EINTR) continue;
      break;
    }
    got += static_cast<std::size_t>(r);
  }
  if (got == n) return true;
  const int fd = ::open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, buf + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  ::close(fd);
  return got == n;
}

bool valid_installation_id(const std::string& id) {
  if (id.size() != 2 * kInstallationIdBytes) return false;
  for (char c : id)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

std::string installation_file_text(const std::string& id, std::uint64_t run) {
  nlohmann::json j = {{"format", kInstallationFormat}, {"version", kInstallationVersion}, {"installation_id", id}, {"run", run}};
  return j.dump(1) + "\n";
}

enum class InstallationRead { kOk, kMissing, kUnreadable, kInvalid };

InstallationRead read_installation_file(const std::string& file, std::string* id, std::uint64_t* run, std::string* error) {
  std::string text;
  switch (durable::read_file(file, &text, error)) {
    case durable::ReadStatus::kMissing: return InstallationRead::kMissing;
    case durable::ReadStatus::kFailed: return InstallationRead::kUnreadable;
    case durable::ReadStatus::kOk: break;
  }
  std::string parse_error;
  const auto doc = json::parse_text(text, &parse_error);
  if (!doc) {
    *error = file + ": not valid JSON: " + parse_error;
    return InstallationRead::kInvalid;
  }
  if (!doc->is_object() || doc->value("format", "") != kInstallationFormat) {
    *error = file + ": not an installation file (expected \"format\": \"" + kInstallationFormat + "\")";
    return InstallationRead::kInvalid;
  }
  const auto i = doc->find("installation_id");
  if (i == doc->end() || !i->is_string() || !valid_installation_id(i->get<std::string>())) {
    *error = file + ": installation_id: expected 32 lower-case hex digits";
    return InstallationRead::kInvalid;
  }
  const auto r = doc->find("run");
  if (r == doc->end() || !r->is_number_unsigned() || r->get<std::uint64_t>() == 0) {
    *error = file + ": run: expected a whole number >= 1";
    return InstallationRead::kInvalid;
  }
  *id = i->get<std::string>();
  *run = r->get<std::uint64_t>();
  return InstallationRead::kOk;
}

}  // namespace

std::optional<std::string> random_installation_id(std::string* error) {
  std::array<unsigned char, kInstallationIdBytes> b{};
  if (!fill_random_bytes(b.data(), b.size())) {
    *error = "cannot obtain random bytes for the installation id (getrandom and /dev/urandom failed)";
    return std::nullopt;
  }
  std::string id;
  static constexpr char kHex[] = "0123456789abcdef";
  for (unsigned char c : b) {
    id += kHex[c >> 4];
    id += kHex[c & 0xf];
  }
  return id;
}

std::optional<Installation> start_installation(const std::string& dir, std::string* error) {
  const std::string file = dir + "/" + kInstallationFileName;
  Installation in;
  std::string id, why;
  std::uint64_t run = 0;
  const InstallationRead r = read_installation_file(file, &id, &run, &why);
  const auto fresh = [&]() -> bool {
    auto made = random_installation_id(error);
    if (!made) return false;
    in.id = *made;
    in.run = 1;
    in.created = true;
    return true;
  };
  switch (r) {
    case InstallationRead::kOk:
      in.id = id;
      in.run = run + 1;
      break;
    case InstallationRead::kMissing:
      if (!fresh()) return std::nullopt;
      break;
    case InstallationRead::kInvalid: {
      const std::string bad = file + ".bad";
      in.warnings.push_back(why + "; kept as " + bad + ", a new installation id is made");
      if (std::rename(file.c_str(), bad.c_str()) != 0)
        in.warnings.push_back(durable::system_error("cannot rename", file, errno));
      if (!fresh()) return std::nullopt;
      break;
    }
    case InstallationRead::kUnreadable:
      // Not corruption: the file stays for the next start to read; this run has an id nobody
      // else has, which cannot collide with any event published before or after.
      if (!fresh()) return std::nullopt;
      in.warnings.push_back(why + "; left as it is: this run uses an installation id of its own (" + in.id + ")");
      return in;
  }
  if (!durable::replace_file(file, installation_file_text(in.id, in.run), &why)) {
    // (id, run) is not on disk: the next start would use the same pair again.
    const std::string was = in.id + " run " + std::to_string(in.run);
    if (!fresh()) return std::nullopt;
    in.warnings.push_back(why + "; cannot keep " + was + ": this run uses an installation id of its own (" + in.id + ")");
    return in;
  }
  in.persisted = true;
  return in;
}

std::optional<Installation> read_installation(const std::string& dir, std::string* error) {
  const std::string file = dir + "/" + kInstallationFileName;
  Installation in;
  switch (read_installation_file(file, &in.id, &in.run, error)) {
    case InstallationRead::kOk: in.persisted = true; return in;
    case InstallationRead::kMissing: *error = file + ": no such file (made at the daemon's first start)"; return std::nullopt;
    case InstallationRead::kUnreadable:
    case InstallationRead::kInvalid: return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace catenary::alarm
