// Secrets kept out of the configuration file: a password file or a systemd credential.
#pragma once

#include <optional>
#include <string>

namespace catenary::mqtt {

// Reads the password stored in `file`: the whole content with one trailing "\n" or "\r\n"
// removed. nullopt with `error` naming the file and the reason when it cannot be read, is
// empty, or holds more than one line or a NUL byte (a likely mistake: a whole config file).
std::optional<std::string> read_password_file(const std::string& file, std::string* error);

// The path of systemd credential `name` ($CREDENTIALS_DIRECTORY/name, LoadCredential= in the
// unit); nullopt with `error` when the service was not started with credentials.
std::optional<std::string> credential_path(const std::string& name, std::string* error);

}  // namespace catenary::mqtt
