// Operators of the page: password hashes in crypt(3) form (libxcrypt: yescrypt, Debian's
// default for /etc/shadow), the users file that holds them, and the sessions of those who
// logged in. Times are passed in. Format and choices: docs/web.md, "Users and sessions".
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace catenary::web {

// A new yescrypt hash of `password` ("$y$..."), with a random salt; nullopt with `error`.
std::optional<std::string> hash_password(const std::string& password, std::string* error);

// Empty when `hash` is a crypt(3) hash of a method libxcrypt deems fit (yescrypt, bcrypt,
// SHA-512/256-crypt, scrypt...); otherwise why not (unknown, disabled, legacy like DES or
// MD5, or too cheap).
std::string check_password_hash(const std::string& hash);

// True when `password` hashes to `hash`; the comparison takes the same time wherever the
// strings differ.
bool verify_password(const std::string& hash, const std::string& password);

// Operator names: 1..64 of [A-Za-z0-9._@-] (the name goes into the command's "by").
bool valid_user_name(std::string_view name);

// The users file: one "name:hash" per line; blank lines and lines starting with '#' are
// ignored. Read at start (and on SIGHUP).
class UserTable {
 public:
  // nullopt with `error` naming `source`, the line and what is wrong.
  static std::optional<UserTable> parse(std::string_view text, const std::string& source, std::string* error);
  static std::optional<UserTable> load(const std::string& file, std::string* error);

  bool empty() const { return hashes_.empty(); }
  std::size_t size() const { return hashes_.size(); }
  // True when the user exists and the password is theirs. An unknown user costs a hash too,
  // so that the time taken does not tell which names exist.
  bool verify(const std::string& user, const std::string& password) const;

 private:
  std::map<std::string, std::string> hashes_;
};

struct Session {
  std::string id;          // the cookie's value: 256 random bits, hex
  std::string csrf_token;  // sent back in X-CSRF-Token with every POST: 256 random bits, hex
  std::string user;
  double created_s = 0;
  double expires_s = 0;
};

// 32 random bytes from the kernel (getrandom), as 64 hex digits.
std::string random_token();

// Constant-time comparison of two strings (the length is not secret).
bool same_secret(std::string_view a, std::string_view b);

// The sessions in memory (a restart logs everyone out). Thread-safe.
class SessionTable {
 public:
  explicit SessionTable(double lifetime_s, std::size_t max_sessions = 256);
  // A new session; when max_sessions are open the one expiring first is dropped.
  Session create(const std::string& user, double now_s);
  // The session `id` while it lasts; an expired one is removed.
  std::optional<Session> find(const std::string& id, double now_s);
  void remove(const std::string& id);
  std::size_t size() const;

 private:
  const double lifetime_s_;
  const std::size_t max_sessions_;
  mutable std::mutex mu_;
  std::map<std::string, Session> sessions_;
};

}  // namespace catenary::web
