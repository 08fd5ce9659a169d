#include "catenary/web/auth.h"

#include <crypt.h>
#include <sys/random.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

namespace catenary::web {

namespace {

// A valid hash for the dummy check of unknown users (of the password "-"), made once.
const std::string& dummy_hash() {
  static const std::string h = [] {
    std::string error;
    return hash_password("-", &error).value_or("");
  }();
  return h;
}

}  // namespace

std::optional<std::string> hash_password(const std::string& password, std::string* error) {
  char setting[CRYPT_GENSALT_OUTPUT_SIZE];
  // count 0: libxcrypt's default cost for yescrypt; rbytes null: it draws the salt itself.
  if (!crypt_gensalt_rn("$y$", 0, nullptr, 0, setting, sizeof setting)) {
    if (error) *error = std::string("crypt_gensalt: ") + std::strerror(errno);
    return std::nullopt;
  }
  auto data = std::make_unique<crypt_data>();
  const char* out = crypt_rn(password.c_str(), setting, data.get(), sizeof *data);
  if (!out || out[0] == '*') {
    if (error) *error = std::string("crypt: ") + std::strerror(errno);
    return std::nullopt;
  }
  return std::string(out);
}

std::string check_password_hash(const std::string& hash) {
  if (hash.empty() || hash[0] != '$') return "not a crypt(3) hash of a modern method (expected \"$y$...\", \"$6$...\", ...)";
  switch (crypt_checksalt(hash.c_str())) {
    case CRYPT_SALT_OK: return "";
    case CRYPT_SALT_METHOD_DISABLED: return "a hashing method this system has disabled";
    case CRYPT_SALT_METHOD_LEGACY: return "a legacy hashing method (DES, MD5, ...): hash it again with yescrypt";
    case CRYPT_SALT_TOO_CHEAP: return "too cheap a cost setting: hash it again";
    default: return "not a valid crypt(3) hash";
  }
}

bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

bool verify_password(const std::string& hash, const std::string& password) {
  auto data = std::make_unique<crypt_data>();
  const char* out = crypt_rn(password.c_str(), hash.c_str(), data.get(), sizeof *data);
  if (!out || out[0] == '*') return false;
  return same_secret(out, hash);
}

bool valid_user_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                    ch == '.' || ch == '_' || ch == '-' || ch == '@';
    if (!ok) return false;
  }
  return true;
}

std::optional<UserTable> UserTable::parse(std::string_view text, const std::string& source, std::string* error) {
  UserTable table;
  std::string problems;
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = source + ":" + std::to_string(number) + ": ";
    const size_t colon = line.find(':');
    if (colon == std::string::npos) {
      problems += where + "expected \"name:hash\", found no ':'\n";
      continue;
    }
    const std::string name = line.substr(0, colon);
    const std::string hash = line.substr(colon + 1);
    if (!valid_user_name(name)) {
      problems += where + "user name \"" + name + "\": expected 1..64 of A-Z a-z 0-9 . _ @ -\n";
      continue;
    }
    if (std::string why = check_password_hash(hash); !why.empty()) {
      problems += where + "user \"" + name + "\": " + why + "\n";
      continue;
    }
    if (!table.hashes_.emplace(name, hash).second) problems += where + "user \"" + name + "\" is listed twice\n";
  }
  if (!problems.empty()) {
    if (error) *error = problems.substr(0, problems.size() - 1);
    return std::nullopt;
  }
  return table;
}

std::optional<UserTable> UserTable::load(const std::string& file, std::string* error) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (error) *error = file + ": cannot be read: " + std::strerror(errno);
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().size() > (1u << 20)) {
    if (error) *error = file + ": larger than 1 MiB: not a users file";
    return std::nullopt;
  }
  return parse(text.str(), file, error);
}

bool UserTable::verify(const std::string& user, const std::string& password) const {
  const auto it = hashes_.find(user);
  if (it == hashes_.end()) {
    verify_password(dummy_hash(), password);
    return false;
  }
  return verify_password(it->second, password);
}

std::string random_token() {
  unsigned char bytes[32];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) std::abort();  // the kernel's random source is gone: nothing safe to hand out
    got += static_cast<size_t>(n);
  }
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : bytes) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

SessionTable::SessionTable(double lifetime_s, std::size_t max_sessions)
    : lifetime_s_(lifetime_s), max_sessions_(max_sessions) {}

Session SessionTable::create(const std::string& user, double now_s) {
  Session s{random_token(), random_token(), user, now_s, now_s + lifetime_s_};
  std::lock_guard lock(mu_);
  for (auto it = sessions_.begin(); it != sessions_.end();)
    it = it->second.expires_s <= now_s ? sessions_.erase(it) : std::next(it);
  while (sessions_.size() >= max_sessions_) {
    auto oldest = sessions_.begin();
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it)
      if (it->second.expires_s < oldest->second.expires_s) oldest = it;
    sessions_.erase(oldest);
  }
  sessions_[s.id] = s;
  return s;
}

std::optional<Session> SessionTable::find(const std::string& id, double now_s) {
  std::lock_guard lock(mu_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return std::nullopt;
  if (it->second.expires_s <= now_s) {
    sessions_.erase(it);
    return std::nullopt;
  }
  return it->second;
}

void SessionTable::remove(const std::string& id) {
  std::lock_guard lock(mu_);
  sessions_.erase(id);
}

std::size_t SessionTable::size() const {
  std::lock_guard lock(mu_);
  return sessions_.size();
}

}  // namespace catenary::web
