#include "catenary/daemon/broker_options.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "catenary/mqtt/password_file.h"

#ifndef CATENARY_VERSION
#define CATENARY_VERSION "unknown"
#endif

namespace catenary::daemon {

mqtt::Options client_options(const config::BrokerConfig& b) {
  mqtt::Options o;
  o.host = b.host;
  o.port = b.port;
  o.client_id = b.client_id;
  o.keepalive_s = b.keepalive_s;
  o.read_interval_ms = b.read_interval_ms;
  o.username = b.username;
  o.session_expiry_s = b.session_expiry_s;
  o.backoff.min_s = b.reconnect_min_s;
  o.backoff.max_s = b.reconnect_max_s;
  o.max_payload_bytes = b.max_payload_bytes;
  o.tls.enabled = b.tls.enabled;
  o.tls.ca_file = b.tls.ca_file;
  o.tls.ca_dir = b.tls.ca_dir;
  o.tls.cert_file = b.tls.cert_file;
  o.tls.key_file = b.tls.key_file;
  o.tls.insecure_skip_verify = b.tls.insecure_skip_verify;
  return o;
}

std::string offline_status_payload() {
  return std::string(R"({"state":"offline","version":")") + CATENARY_VERSION + "\"}";
}

std::string online_status_payload(double since_s) {
  return std::string(R"({"state":"online","version":")") + CATENARY_VERSION +
         "\",\"since\":" + std::to_string(static_cast<long long>(std::floor(since_s))) + "}";
}

std::string secret_file_problem(const std::string& path, const std::string& what) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) return {};
  // Read or write by group or others: anyone in that group (or on the box) could take the
  // broker credentials or the key, or replace them.
  const mode_t open_bits = S_IRGRP | S_IWGRP | S_IROTH | S_IWOTH;
  if ((st.st_mode & open_bits) == 0) return {};
  char mode[8];
  std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
  return what + " " + path + " is readable or writable by group or others (mode " + mode +
         "): refused. Fix: chmod 600 " + path + " (owned by the user catenaryd runs as), or pass it with "
         "systemd's LoadCredential= (docs/daemon.md)";
}

bool load_password(mqtt::Options& o, const std::string& password_file, std::string* error) {
  auto open_file = [&](const std::string& path) {
    const std::string why = secret_file_problem(path, "password file");
    if (!why.empty() && error) *error = why;
    return !why.empty();
  };
  if (!password_file.empty()) {
    if (open_file(password_file)) return false;
    auto p = mqtt::read_password_file(password_file, error);
    if (!p) return false;
    o.password = *p;
  } else if (!o.username.empty() && std::getenv("CREDENTIALS_DIRECTORY")) {
    std::string why;
    if (auto path = mqtt::credential_path("mqtt-password", &why); path && std::filesystem::exists(*path)) {
      if (open_file(*path)) return false;
      auto p = mqtt::read_password_file(*path, error);
      if (!p) return false;
      o.password = *p;
    }
  }
  return true;
}

bool complete_client_options(mqtt::Options& o, const config::BrokerConfig& b, const std::string& status_topic,
                             const std::vector<std::string>& subscriptions, double now_s, std::string* error,
                             const std::string& command_filter) {
  if (!load_password(o, b.password_file, error)) return false;
  if (!o.tls.key_file.empty()) {
    if (std::string why = secret_file_problem(o.tls.key_file, "TLS key file"); !why.empty()) {
      if (error) *error = why;
      return false;
    }
  }
  o.will = mqtt::Will{status_topic, offline_status_payload(), 1, true, 0};
  o.online_payload = online_status_payload(now_s);
  o.subscriptions.clear();
  for (const auto& f : subscriptions)
    o.subscriptions.push_back({f, 1, !command_filter.empty() && f == command_filter ? mqtt::RetainHandling::kDoNotSend
                                                                                    : mqtt::RetainHandling::kSendOnSubscribe});
  // Operators' commands end the main loop's wait for its next tick at once (Daemon::run).
  o.urgent_filters.clear();
  if (!command_filter.empty()) o.urgent_filters.push_back(command_filter);
  return true;
}

bool check_client_options(const mqtt::Options& options, json::Problems& problems) {
  std::string lines;
  if (options.validate(&lines)) return true;
  // "tls.ca_file: ..." -> /broker/tls/ca_file; "backoff.min_s" -> /broker/reconnect_min_s;
  // "password" -> /broker/password_file; others keep their name.
  std::istringstream in(lines);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto colon = line.find(": ");
    std::string field = colon == std::string::npos ? std::string() : line.substr(0, colon);
    const std::string what = colon == std::string::npos ? line : line.substr(colon + 2);
    if (field == "backoff.min_s") field = "reconnect_min_s";
    else if (field == "backoff.max_s") field = "reconnect_max_s";
    else if (field == "password") field = "password_file";
    for (auto& c : field)
      if (c == '.') c = '/';
    problems.add(field.empty() ? "/broker" : "/broker/" + field, what);
  }
  return false;
}

}  // namespace catenary::daemon
