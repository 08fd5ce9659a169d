// The bad-file corpus: every file in tests/data/bad_configs/ makes `catenaryd --check-config`
// exit 2 and name the key path or the syntax error's line and column; every file in
// tests/data/bad_scenarios/ makes catenary-synth exit 2 and write nothing; the bad hoist
// files in tests/data/bad_hoists/ are refused through both. Never a crash, never a hang:
// each run is bounded. Each directory's expect.txt lists every file with a piece of the
// message expected on stderr.
#include "faults_support.h"

namespace catenary::test::faults {
namespace {

constexpr const char* kSynth = CATENARY_SYNTH_BINARY;
constexpr auto kRunBound = 20s;

std::string data_dir(const std::string& name) { return std::string(CATENARY_SOURCE_DIR) + "/tests/data/" + name; }

// expect.txt: "<file>\t<expected text>" per line, '#' comments.
std::map<std::string, std::string> read_expectations(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::istringstream in(read_text(dir + "/expect.txt"));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    out[line.substr(0, tab)] = tab == std::string::npos ? "" : line.substr(tab + 1);
  }
  return out;
}

// Every .json file of the directory has an expectation and every expectation a file.
std::map<std::string, std::string> corpus(const std::string& dir) {
  auto expect = read_expectations(dir);
  std::set<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") files.insert(e.path().filename().string());
  for (const auto& f : files) EXPECT_TRUE(expect.count(f)) << dir << "/" << f << " has no line in expect.txt";
  for (const auto& [f, _] : expect) EXPECT_TRUE(files.count(f)) << dir << "/expect.txt names a missing " << f;
  return expect;
}

void expect_clean_refusal(int rc, const std::string& err, const std::string& expected, const std::string& what) {
  EXPECT_NE(rc, -2) << what << ": hung (killed after " << kRunBound.count() << " s)";
  EXPECT_NE(rc, -1) << what << ": killed by a signal (crash)\n" << err.substr(0, 2000);
  EXPECT_EQ(rc, 2) << what << "\n" << err.substr(0, 2000);
  EXPECT_EQ(err.find("terminate called"), std::string::npos) << what;
  EXPECT_FALSE(err.empty()) << what << ": no message";
  EXPECT_NE(err.find(expected), std::string::npos) << what << ": expected \"" << expected << "\" in\n"
                                                   << err.substr(0, 2000);
  EXPECT_LT(err.size(), 64u * 1024) << what << ": the message is huge";
}

class BadFiles : public ::testing::Test {
 protected:
  TempDir dir_{"catenary-bad-files"};
};

TEST_F(BadFiles, CheckConfigRefusesEveryBadConfigurationWithItsKeyPathOrPosition) {
  const std::string dir = data_dir("bad_configs");
  const auto files = corpus(dir);
  ASSERT_GE(files.size(), 30u);
  // One more generated here rather than stored: a file past the 1 MiB cap.
  const std::string big = dir_.file("over-1-MiB.json");
  write_text(big, "{\"hoist_file\": \"x\", \"pad\": \"" + std::string(1100 * 1024, 'x') + "\"}");
  std::vector<std::pair<std::string, std::string>> runs(files.begin(), files.end());
  runs.emplace_back(big, "larger than");
  for (const auto& [name, expected] : runs) {
    const std::string file = name.front() == '/' ? name : dir + "/" + name;
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_bounded({kDaemon, "--check-config", file}, dir_.file("out"), dir_.file("err"), kRunBound);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string err = read_text(dir_.file("err"));
    expect_clean_refusal(rc, err, expected, "catenaryd --check-config " + name);
    EXPECT_LT(s, 5.0) << name << " took " << s << " s";
    const auto first = err.substr(0, err.find('\n'));
    std::cout << "[ config   ] " << name << " (" << static_cast<int>(s * 1000) << " ms): " << first.substr(0, 140) << "\n";
    // The daemon itself refuses to run on it just as clearly, before touching the broker.
    if (name == "unknown-key--top.json" || name == "broken--truncated.json") {
      const int run_rc = run_bounded({kDaemon, "--config", file}, dir_.file("out"), dir_.file("err"), kRunBound);
      EXPECT_EQ(run_rc, 2) << read_text(dir_.file("err"));
    }
  }
}

TEST_F(BadFiles, SynthRefusesEveryBadScenarioAndWritesNothing) {
  const std::string dir = data_dir("bad_scenarios");
  const auto files = corpus(dir);
  ASSERT_GE(files.size(), 20u);
  for (const auto& [name, expected] : files) {
    const std::string out_dir = dir_.file("synth-" + name);
    std::filesystem::create_directories(out_dir);
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_bounded({kSynth, "--scenario", dir + "/" + name, "--out", out_dir + "/out.log"},
                               dir_.file("out"), dir_.file("err"), kRunBound);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string err = read_text(dir_.file("err"));
    expect_clean_refusal(rc, err, expected, "catenary-synth " + name);
    EXPECT_TRUE(std::filesystem::is_empty(out_dir)) << name << ": something was written";
    const auto first = err.substr(0, err.find('\n'));
    std::cout << "[ scenario ] " << name << " (" << static_cast<int>(s * 1000) << " ms): " << first.substr(0, 140) << "\n";
  }
}

TEST_F(BadFiles, BadHoistFilesAreRefusedByTheDaemonAndTheSynth) {
  const std::string dir = data_dir("bad_hoists");
  const auto files = corpus(dir);
  ASSERT_GE(files.size(), 2u);
  for (const auto& [name, expected] : files) {
    const std::string hoist = dir + "/" + name;
    const json config = {{"hoist_file", hoist},
                         {"broker", {{"host", "127.0.0.1"}, {"port", 1883}}},
                         {"state_dir", dir_.file("state")}};
    write_text(dir_.file("config.json"), config.dump());
    int rc = run_bounded({kDaemon, "--check-config", dir_.file("config.json")}, dir_.file("out"), dir_.file("err"),
                         kRunBound);
    std::string err = read_text(dir_.file("err"));
    expect_clean_refusal(rc, err, "/hoist_file", "catenaryd with hoist " + name);
    EXPECT_NE(err.find(expected), std::string::npos) << name << "\n" << err;
    std::cout << "[ hoist    ] " << name << ": " << err.substr(err.find('\n') + 1, 150) << "\n";

    const json scenario = {{"hoist_file", hoist}, {"trips", json::array({json::object()})}};
    write_text(dir_.file("scenario.json"), scenario.dump());
    const std::string out_dir = dir_.file("synth-" + name);
    std::filesystem::create_directories(out_dir);
    rc = run_bounded({kSynth, "--scenario", dir_.file("scenario.json"), "--out", out_dir + "/out.log"},
                     dir_.file("out"), dir_.file("err"), kRunBound);
    err = read_text(dir_.file("err"));
    expect_clean_refusal(rc, err, expected, "catenary-synth with hoist " + name);
    EXPECT_TRUE(std::filesystem::is_empty(out_dir)) << name;
  }
}

}  // namespace
}  // namespace catenary::test::faults
