// --check-config's comparison of a configuration with the others beside it
// (tools/catenaryd/shared_identity.h): what two daemons on one box must not share.
#include "shared_identity.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "mosquitto_broker.h"
#include "text_file.h"

namespace catenary::tools {
namespace {

const std::string kSource = CATENARY_SOURCE_DIR;

// A configuration of the paper's hoist with the given identity, written to dir/name.
std::string write_config(const test::TempDir& dir, const std::string& name, const std::string& host,
                         const std::string& client_id, const std::string& prefix, const std::string& state_dir) {
  nlohmann::json c = nlohmann::json::parse(test::read_text(kSource + "/config/catenaryd.json"));
  c["hoist_file"] = kSource + "/config/hoists/yaoqiao.json";
  c["broker"]["host"] = host;
  c["broker"]["client_id"] = client_id;
  c["topic_prefix"] = prefix;
  c["state_dir"] = state_dir;
  const std::string file = dir.file(name);
  std::ofstream(file) << c.dump(2);
  return file;
}

config::DaemonConfig load(const std::string& file) {
  std::string error;
  auto c = config::load_daemon_config(file, &error);
  EXPECT_TRUE(c) << error;
  return c ? *c : config::DaemonConfig{};
}

bool has(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines)
    if (l.find(part) != std::string::npos) return true;
  return false;
}

TEST(SharedIdentity, TheBundledConfigurationsShareNothing) {
  for (const char* name : {"catenaryd.json", "north.json"}) {
    const std::string file = kSource + "/config/" + name;
    EXPECT_TRUE(shared_identity_warnings(file, load(file)).empty()) << name;
  }
}

TEST(SharedIdentity, EachSharedIdentityIsNamedWithTheOtherFile) {
  test::TempDir dir("catenary-shared-identity");
  const std::string a = write_config(dir, "a.json", "broker.site", "catenaryd-a", "catenary/s/a", "/var/lib/catenaryd-a");
  // The same client id on the same broker, another prefix and state directory.
  const std::string b = write_config(dir, "b.json", "broker.site", "catenaryd-a", "catenary/s/b", "/var/lib/catenaryd-b");
  // The same prefix and (spelt otherwise) the same state directory, another client id.
  write_config(dir, "c.json", "broker.site", "catenaryd-c", "catenary/s/a", "/var/lib/./catenaryd-a/");
  // The same client id on another broker: no collision.
  write_config(dir, "d.json", "broker.elsewhere", "catenaryd-a", "catenary/s/d", "/var/lib/catenaryd-d");
  // Not a configuration: left out.
  std::ofstream(dir.file("e.json")) << "{ not json";
  const auto warnings = shared_identity_warnings(a, load(a));
  ASSERT_EQ(warnings.size(), 3u) << ::testing::PrintToString(warnings);
  EXPECT_EQ(warnings[0], a + ": warning: /broker/client_id \"catenaryd-a\" is also " + b +
                             "'s (both on broker.site:1883): the broker keeps one session per client id");
  EXPECT_TRUE(has(warnings, "/topic_prefix \"catenary/s/a\" is also " + dir.file("c.json") + "'s"));
  EXPECT_TRUE(has(warnings, "/state_dir \"/var/lib/catenaryd-a\" is also " + dir.file("c.json") + "'s"));
  EXPECT_FALSE(has(warnings, "d.json")) << ::testing::PrintToString(warnings);
  EXPECT_FALSE(has(warnings, "e.json"));
}

TEST(SharedIdentity, AFileAloneOrBesideItselfSharesNothing) {
  test::TempDir dir("catenary-shared-identity");
  const std::string a = write_config(dir, "a.json", "broker.site", "catenaryd-a", "catenary/s/a", "/var/lib/catenaryd-a");
  EXPECT_TRUE(shared_identity_warnings(a, load(a)).empty());
  // Reached through another spelling of its directory: still itself.
  const std::string again = dir.path() + "/./a.json";
  EXPECT_TRUE(shared_identity_warnings(again, load(again)).empty());
}

}  // namespace
}  // namespace catenary::tools
