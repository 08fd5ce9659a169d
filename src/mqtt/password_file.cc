#include "catenary/mqtt/password_file.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace catenary::mqtt {

std::optional<std::string> read_password_file(const std::string& file, std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<std::string> {
    if (error) *error = "password file " + file + ": " + what;
    return std::nullopt;
  };
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail(std::string("cannot open: ") + std::strerror(errno ? errno : ENOENT));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return fail("read error");
  std::string text = buffer.str();
  if (!text.empty() && text.back() == '\n') text.pop_back();
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (text.empty()) return fail("is empty (expected the password on one line)");
  if (text.find('\n') != std::string::npos)
    return fail("holds more than one line (expected only the password)");
  if (text.find('\0') != std::string::npos) return fail("holds a NUL byte");
  return text;
}

std::optional<std::string> credential_path(const std::string& name, std::string* error) {
  const char* dir = std::getenv("CREDENTIALS_DIRECTORY");
  if (dir == nullptr || *dir == '\0') {
    if (error)
      *error = "credential " + name +
               ": CREDENTIALS_DIRECTORY is not set (the unit needs LoadCredential=" + name +
               ":/path)";
    return std::nullopt;
  }
  return std::string(dir) + "/" + name;
}

}  // namespace catenary::mqtt
