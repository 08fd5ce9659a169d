#include "shared_identity.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

namespace catenary::tools {

namespace {

namespace fs = std::filesystem;

// The same file, through another spelling of its path or a link.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

// A directory's path without "." and ".." steps or a trailing '/'.
std::string normal(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.has_relative_path() && !p.has_filename()) p = p.parent_path();
  return p.string();
}

}  // namespace

std::vector<std::string> shared_identity_warnings(const std::string& file, const config::DaemonConfig& config) {
  std::vector<std::string> warnings;
  const fs::path self(file);
  std::error_code ec;
  std::vector<fs::path> others;
  for (const auto& entry : fs::directory_iterator(self.parent_path().empty() ? fs::path(".") : self.parent_path(), ec)) {
    std::error_code type_ec;
    if (entry.path().extension() != ".json" || !entry.is_regular_file(type_ec) || same_file(entry.path(), self)) continue;
    others.push_back(entry.path());
  }
  std::sort(others.begin(), others.end());
  for (const fs::path& path : others) {
    std::string error;
    const auto other = config::load_daemon_config(path.string(), &error);
    if (!other) continue;
    const std::string head = file + ": warning: ";
    const std::string whose = " is also " + path.string() + "'s";
    if (other->broker.client_id == config.broker.client_id && other->broker.host == config.broker.host &&
        other->broker.port == config.broker.port)
      warnings.push_back(head + "/broker/client_id \"" + config.broker.client_id + "\"" + whose + " (both on " +
                         config.broker.host + ":" + std::to_string(config.broker.port) +
                         "): the broker keeps one session per client id");
    if (other->monitor.topic_prefix == config.monitor.topic_prefix)
      warnings.push_back(head + "/topic_prefix \"" + config.monitor.topic_prefix + "\"" + whose +
                         ": their topics, alarm states and event ids would mix");
    if (normal(other->state_dir) == normal(config.state_dir))
      warnings.push_back(head + "/state_dir \"" + config.state_dir + "\"" + whose +
                         ": both would write the same alarm states and outbox");
  }
  return warnings;
}

}  // namespace catenary::tools
