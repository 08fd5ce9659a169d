#include "node_tool.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "child_process.h"
#include "text_file.h"

namespace catenary::sparkplug::testing {

namespace fs = std::filesystem;

namespace {

// node from CATENARY_NODE, else the first executable `node` on PATH.
std::string node_path() {
  if (const char* env = std::getenv("CATENARY_NODE"); env && *env) return env;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "node";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

fs::path work_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::path(CATENARY_BINARY_DIR) / "sparkplug-test-tmp" /
                 (std::string(info ? info->test_suite_name() : "none") + "." + (info ? info->name() : "none") +
                  "." + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

bool run_tool(const std::string& command, const fs::path& in, const fs::path& out, std::string* error) {
  const fs::path log = in.string() + ".log";
  const int status = test::run_bounded({node_path(), CATENARY_SPB_TOOL, command, in.string(), out.string()},
                                       test::ChildProcess::Output{log.string(), "", true},
                                       std::chrono::seconds(60));
  if (status != 0) {
    *error = "spb.js " + command + " exited with " + std::to_string(status) + ": " + test::read_text(log.string());
    return false;
  }
  return true;
}

void remove_files(std::initializer_list<fs::path> files) {
  std::error_code ec;
  for (const fs::path& f : files) fs::remove(f, ec);
}

}  // namespace

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

std::string node_tool_missing() {
  if (node_path().empty()) return "node is not installed (Debian package nodejs, or set CATENARY_NODE)";
  const fs::path module = fs::path(CATENARY_SPB_TOOL).parent_path() / "node_modules" / "sparkplug-payload";
  if (!fs::exists(module / "package.json"))
    return "the npm package sparkplug-payload is not installed in tests/sparkplug (run tools/setup-node-tools)";
  return "";
}

std::optional<nlohmann::json> node_decode(const std::string& bytes, std::string* error) {
  static int n = 0;
  const fs::path dir = work_dir();
  const fs::path in = dir / ("decode-" + std::to_string(++n) + ".bin");
  const fs::path out = dir / ("decode-" + std::to_string(n) + ".json");
  if (!test::write_text(in.string(), bytes)) return *error = "cannot write " + in.string(), std::nullopt;
  if (!run_tool("decode", in, out, error)) return std::nullopt;  // files kept to look at
  auto doc = nlohmann::json::parse(test::read_text(out.string()), nullptr, false);
  remove_files({in, out, in.string() + ".log"});
  if (doc.is_discarded()) return *error = "spb.js decode wrote no JSON", std::nullopt;
  return doc;
}

std::optional<std::vector<nlohmann::json>> node_decode_many(const std::vector<std::string>& payloads,
                                                            std::string* error) {
  static int n = 0;
  const fs::path dir = work_dir();
  const fs::path in = dir / ("decode-many-" + std::to_string(++n) + ".json");
  const fs::path out = dir / ("decode-many-" + std::to_string(n) + ".out.json");
  nlohmann::json hex = nlohmann::json::array();
  static const char* digits = "0123456789abcdef";
  for (const std::string& p : payloads) {
    std::string h;
    for (unsigned char c : p) h += {digits[c >> 4], digits[c & 15]};
    hex.push_back(h);
  }
  if (!test::write_text(in.string(), hex.dump())) return *error = "cannot write " + in.string(), std::nullopt;
  if (!run_tool("decode-many", in, out, error)) return std::nullopt;  // files kept to look at
  auto doc = nlohmann::json::parse(test::read_text(out.string()), nullptr, false);
  remove_files({in, out, in.string() + ".log"});
  if (!doc.is_array() || doc.size() != payloads.size()) return *error = "spb.js decode-many wrote no such array", std::nullopt;
  return doc.get<std::vector<nlohmann::json>>();
}

std::optional<std::string> node_encode(const nlohmann::json& description, std::string* error) {
  static int n = 0;
  const fs::path dir = work_dir();
  const fs::path in = dir / ("encode-" + std::to_string(++n) + ".json");
  const fs::path out = dir / ("encode-" + std::to_string(n) + ".bin");
  if (!test::write_text(in.string(), description.dump())) return *error = "cannot write " + in.string(), std::nullopt;
  if (!run_tool("encode", in, out, error)) return std::nullopt;  // files kept to look at
  std::string bytes = test::read_text(out.string());
  remove_files({in, out, in.string() + ".log"});
  return bytes;
}

}  // namespace catenary::sparkplug::testing
