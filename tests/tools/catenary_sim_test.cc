// catenary-sim end to end: runs the built binary, checks its exit code, stdout (JSON) and
// stderr, and the files it writes. The paper's numbers come from tests/data/paper_tables.json.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Args = std::vector<std::string>;

// Fig. 9(b) is read off a figure; the exact formula puts f1 0.9 % above it (docs/model.md).
constexpr double kFig9Tolerance = 0.02;
// CSV values are written with 9 significant digits.
constexpr double kCsvRelativeTolerance = 1e-7;

const std::string kHoist = std::string(CATENARY_SOURCE_DIR) + "/config/hoists/yaoqiao.json";

struct SimRun {
  int exit_code = -1;
  std::string out, err;
  nlohmann::json json() const {
    auto j = nlohmann::json::parse(out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << "stdout is not JSON:\n" << out;
    return j;
  }
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh directory per test for the files the tool writes.
fs::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::path(CATENARY_BINARY_DIR) / "tests" / "tools" / "scratch" /
                 (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs catenary-sim with `args` (no shell), stdout and stderr captured through files.
SimRun run_sim(const std::vector<std::string>& args) {
  static int counter = 0;
  const fs::path dir = fs::path(CATENARY_BINARY_DIR) / "tests" / "tools" / "scratch";
  fs::create_directories(dir);
  const std::string base = (dir / ("run-" + std::to_string(::getpid()) + "-" + std::to_string(counter++))).string();
  const std::string out_file = base + ".out", err_file = base + ".err";

  std::vector<std::string> argv_s{CATENARY_SIM_PATH};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  SimRun r;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    ADD_FAILURE() << "cannot start " << argv[0];
    return r;
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(out_file);
  r.err = read_file(err_file);
  fs::remove(out_file);
  fs::remove(err_file);
  return r;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p, std::string* header) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  if (!std::getline(in, *header)) return rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

const nlohmann::json& paper() {
  static const nlohmann::json tables = [] {
    std::ifstream in(std::string(CATENARY_SOURCE_DIR) + "/tests/data/paper_tables.json");
    return nlohmann::json::parse(in);
  }();
  return tables;
}

// The paper's catenary 4# case (section 4.1, Table 2): 2nd harmonic of 4.53 mm on the head
// sheave, 0.18 mm on the drum.
std::vector<std::string> catenary4_trip(double b) {
  const auto& t2 = paper()["table2_measured_groove_deflection"];
  const double sheave = t2["head_sheave"]["second_harmonic_amp_mm"][3];
  const double drum = t2["drum"]["second_harmonic_amp_mm"];
  std::ostringstream s, d, bs;
  s << "2:" << sheave;
  d << "2:" << drum;
  bs << b;
  return {"--hoist", kHoist, "--b", bs.str(), "--sheave-harmonic", s.str(), "--drum-harmonic", d.str()};
}

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// ---- modes ---------------------------------------------------------------------------------

TEST(CatenarySimModes, FirstFrequencyMatchesThePapersFig9b) {
  const auto& fig9 = paper()["fig9_catenary4_natural_frequency"];
  for (size_t i = 0; i < fig9["b"].size(); ++i) {
    const double b = fig9["b"][i], f1_paper = fig9["f1_hz"][i];
    std::ostringstream bs;
    bs << b;
    const SimRun r = run_sim({"modes", "--hoist", kHoist, "--b", bs.str(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = r.json();
    EXPECT_NEAR(j["f_hz"][0].get<double>() / f1_paper, 1.0, kFig9Tolerance) << "b = " << b;
    EXPECT_GT(j["tension_n"].get<double>(), 0);
  }
}

TEST(CatenarySimModes, ExactFrequenciesAreMultiplesOfTheFirstAndGalerkinAgrees) {
  const SimRun r = run_sim({"modes", "--hoist", kHoist, "--b", "0.895", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  ASSERT_EQ(j["f_hz"].size(), 5u);
  ASSERT_EQ(j["f_galerkin_hz"].size(), 5u);
  // Every harmonic up to the first at or above f5.
  const auto& harmonics = j["harmonics_hz"];
  ASSERT_GE(harmonics.size(), 2u);
  EXPECT_GE(harmonics.back().get<double>(), j["f_hz"][4].get<double>());
  EXPECT_LT(harmonics[harmonics.size() - 2].get<double>(), j["f_hz"][4].get<double>());
  const double f1 = j["f_hz"][0];
  for (int n = 1; n <= 5; ++n) {
    EXPECT_NEAR(j["f_hz"][n - 1].get<double>(), n * f1, 1e-12 * n * f1) << "mode " << n;
    // docs/model.md check 1: Galerkin N = 16 within 0.01 % of the exact value.
    EXPECT_NEAR(j["f_galerkin_hz"][n - 1].get<double>() / j["f_hz"][n - 1].get<double>(), 1.0, 1e-4);
  }
  const double rot = j["rotation_hz"];
  EXPECT_NEAR(rot, paper()["operating_point"]["sheave_rotation_hz"].get<double>(), 0.005);
  EXPECT_NEAR(j["harmonics_hz"][1].get<double>(), 2 * rot, 1e-12);
  ASSERT_EQ(j["nearest"].size(), 5u);
  EXPECT_EQ(j["nearest"][0]["harmonic"], 2);  // f1 sits next to the 2nd harmonic
  EXPECT_EQ(j["closest"]["mode"], 1);
}

// At b = 0.86, mode 3 (4.056 Hz) sits 0.9 % above the 6th harmonic (4.019 Hz): that is its
// nearest, not the 5th at 21 % (the harmonics used to stop at 5).
TEST(CatenarySimModes, EveryModeIsPairedWithItsNearestHarmonicOfAnyOrder) {
  const SimRun r = run_sim({"modes", "--hoist", kHoist, "--b", "0.86", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  const double rot = j["rotation_hz"];
  for (int n = 1; n <= 5; ++n) {
    const auto& p = j["nearest"][n - 1];
    const double f = j["f_hz"][n - 1];
    EXPECT_EQ(p["harmonic"].get<int>(), int(std::lround(f / rot))) << "mode " << n;
    EXPECT_LE(std::abs(p["relative_margin"].get<double>()), 0.5 * rot / p["harmonic_hz"].get<double>() + 1e-12);
  }
  EXPECT_EQ(j["nearest"][2]["harmonic"], 6);
  EXPECT_NEAR(j["nearest"][2]["relative_margin"].get<double>(), 0.009, 0.002);
}

TEST(CatenarySimModes, HumanOutputIsATableWithUnits) {
  const SimRun r = run_sim({"modes", "--hoist", kHoist, "--b", "0.86"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("f exact (Hz)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("margin (%)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("halfway along the standard trip"), std::string::npos) << r.out;
}

// ---- trip ----------------------------------------------------------------------------------

TEST(CatenarySimTrip, Catenary4ResonatesNearTheSecondHarmonicAndTheCsvMatchesTheSummary) {
  const fs::path csv = scratch_dir() / "trip.csv";
  const SimRun r = run_sim(Args{"trip"} + catenary4_trip(0.9) + Args{"--csv", csv.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  const double max_amp = j["max_amp_mm"];
  EXPECT_GT(max_amp, 0);
  // The resonance is at the 1.34 Hz excitation or at f1 ~ 1.38 Hz.
  ASSERT_TRUE(j["dominant_hz"].is_number()) << j.dump();
  EXPECT_GT(j["dominant_hz"].get<double>(), 1.33);
  EXPECT_LT(j["dominant_hz"].get<double>(), 1.39);
  EXPECT_GT(j["t_max_s"].get<double>(), 0);
  EXPECT_GT(j["min_tension_n"].get<double>(), 0);
  EXPECT_GE(j["max_tension_n"].get<double>(), j["min_tension_n"].get<double>());
  EXPECT_GT(j["f1_hz"].get<double>(), 1.3);
  ASSERT_TRUE(j["solver"].is_object());

  std::string header;
  const auto rows = read_csv(csv, &header);
  EXPECT_EQ(header, "t_s,c_m_per_s,P_n,e1_mm,e2_mm,y_mm");
  EXPECT_EQ(long(rows.size()), j["steps"].get<long>() + 1);
  double max_y = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 6u);
    max_y = std::max(max_y, std::abs(std::stod(row[5])));
  }
  EXPECT_NEAR(max_y / max_amp, 1.0, kCsvRelativeTolerance);
}

TEST(CatenarySimTrip, HumanOutputNamesTheQuantitiesWithUnits) {
  const SimRun r = run_sim(Args{"trip"} + catenary4_trip(0.9));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("max |y|"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dominant frequency"), std::string::npos) << r.out;
}

TEST(CatenarySimTrip, MeasuredSpeedSeriesAndDecimatedCsv) {
  const fs::path dir = scratch_dir();
  // 5 s ramp to 9.47 m/s, 20 s cruise, 5 s ramp down: 30 s, ~ 237 m of travel.
  {
    std::ofstream s(dir / "speed.csv");
    s << "t_s,speed_m_per_s\n# a comment\n0,0\n5,9.47\n25,9.47\n30,0\n";
  }
  const fs::path csv = dir / "trip.csv";
  const SimRun r = run_sim(Args{"trip"} + catenary4_trip(0.9) +
                        Args{"--speed-csv", (dir / "speed.csv").string(), "--csv",
                                                 csv.string(), "--csv-every", "10", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["steps"], 30000);
  ASSERT_TRUE(j["dominant_hz"].is_number());
  std::string header;
  EXPECT_EQ(read_csv(csv, &header).size(), 3001u);  // steps 0, 10, ..., 30000
}

// A speed above the critical speed sqrt(P/rho) makes the travelling string unstable: the run
// is reported as failed (exit 1), not as a huge amplitude.
TEST(CatenarySimTrip, SupercriticalSpeedIsARunFailure) {
  const fs::path dir = scratch_dir();
  std::ofstream(dir / "fast.csv") << "0,150\n3,150\n";
  const SimRun r = run_sim(Args{"trip"} + catenary4_trip(0.9) +
                           Args{"--speed-csv", (dir / "fast.csv").string(), "--json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("critical speed"), std::string::npos) << r.err;
  EXPECT_EQ(r.json()["ok"], false);
}

// ---- usage and input errors ----------------------------------------------------------------

void expect_usage_error(const std::vector<std::string>& args, const std::vector<std::string>& named) {
  const SimRun r = run_sim(args);
  EXPECT_EQ(r.exit_code, 2) << "stdout:\n" << r.out << "stderr:\n" << r.err;
  EXPECT_FALSE(r.err.empty());
  for (const auto& n : named) EXPECT_NE(r.err.find(n), std::string::npos) << "stderr lacks '" << n << "':\n" << r.err;
}

TEST(CatenarySimUsage, UnknownOptionExits2) {
  expect_usage_error({"modes", "--hoist", kHoist, "--b", "0.9", "--bogus"}, {"--bogus", "--help"});
}

TEST(CatenarySimUsage, MissingSubcommandExits2) { expect_usage_error({}, {"subcommand"}); }

TEST(CatenarySimUsage, BadHarmonicSpecExits2NamingOptionAndValue) {
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--sheave-harmonic", "2:x"},
                     {"--sheave-harmonic", "2:x"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--drum-harmonic", "0:1"}, {"--drum-harmonic", "0:1"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--drum-harmonic", "2:-1"}, {"--drum-harmonic", "2:-1"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--sheave-harmonic", "2:1:nan"},
                     {"--sheave-harmonic", "2:1:nan"});
}

TEST(CatenarySimUsage, MissingHoistExits2) {
  expect_usage_error({"modes", "--b", "0.9"}, {"--hoist"});
  expect_usage_error({"trip", "--b", "0.9"}, {"--hoist"});
}

TEST(CatenarySimUsage, NonPositiveBExits2) {
  expect_usage_error({"modes", "--hoist", kHoist, "--b", "0"}, {"--b"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "-0.5"}, {"--b"});
  expect_usage_error({"modes", "--hoist", kHoist, "--b", "inf"}, {"--b"});
  expect_usage_error({"modes", "--hoist", kHoist, "--b", "nan"}, {"--b", "finite"});
}

TEST(CatenarySimUsage, HelpExits0) {
  for (const char* sub : {"modes", "trip", "sweep", "curve", "envelope"}) {
    const SimRun r = run_sim({sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("--hoist"), std::string::npos) << r.out;
  }
}

TEST(CatenarySimUsage, BadSettingsExit2BeforeAnyRun) {
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--dt", "0"}, {"--dt"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--dt", "1e-7"}, {"--dt", "limit"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--damping", "1"}, {"--damping", "[0, 1)", "'1'"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--damping", "nan"}, {"--damping", "'nan'"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--dt", "-1"}, {"--dt", "> 0", "'-1'"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--position", "1.5"}, {"--position"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--load", "half"}, {"--load"});
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--csv", "/nonexistent-dir/x.csv"},
                     {"--csv", "/nonexistent-dir/x.csv"});
}

TEST(CatenarySimInput, HoistFileWithAWrongKeyExits2NamingTheKeyPath) {
  auto doc = nlohmann::json::parse(read_file(kHoist));
  doc["geometry"]["wheel_radius_mm"] = doc["geometry"]["wheel_radius_m"];
  doc["geometry"].erase("wheel_radius_m");
  doc["masses"]["payload_kg"] = "heavy";
  const fs::path file = scratch_dir() / "bad-hoist.json";
  std::ofstream(file) << doc.dump(2);
  for (const char* sub : {"modes", "trip"}) {
    const SimRun r = run_sim({sub, "--hoist", file.string(), "--b", "0.9"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(r.out.empty()) << r.out;  // no run started
    EXPECT_NE(r.err.find("/geometry/wheel_radius_mm"), std::string::npos) << r.err;  // the unknown key
    EXPECT_NE(r.err.find("/geometry/wheel_radius_m:"), std::string::npos) << r.err;  // now missing
    EXPECT_NE(r.err.find("/masses/payload_kg"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("\"heavy\""), std::string::npos) << r.err;                 // what was found
  }
}

TEST(CatenarySimInput, MissingOrMalformedFilesExit2NamingTheFile) {
  const fs::path dir = scratch_dir();
  expect_usage_error({"modes", "--hoist", (dir / "none.json").string(), "--b", "0.9"}, {"none.json"});
  std::ofstream(dir / "broken.json") << "{\"geometry\": ";
  expect_usage_error({"modes", "--hoist", (dir / "broken.json").string(), "--b", "0.9"}, {"broken.json"});
  std::ofstream(dir / "speed.csv") << "t_s,speed_m_per_s\n0,0\n1,fast\n";
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--speed-csv", (dir / "speed.csv").string()},
                     {"speed.csv:3"});
  std::ofstream(dir / "backwards.csv") << "0,0\n2,1\n1,0\n";
  expect_usage_error({"trip", "--hoist", kHoist, "--b", "0.9", "--speed-csv", (dir / "backwards.csv").string()},
                     {"backwards.csv"});
}

// ---- sweep ---------------------------------------------------------------------------------

// b = 0.86, 0.895, ..., 1.0 (Fig. 9(b)'s range) for the catenary 4# excitation.
std::vector<std::string> paper_sweep(const fs::path& csv) {
  std::vector<std::string> trip = catenary4_trip(0.9);
  trip.erase(trip.begin() + 2, trip.begin() + 4);  // the sweep sets b
  return Args{"sweep", "--b-from", "0.86", "--b-to", "1.0", "--b-step", "0.035", "--csv",
                                  csv.string()} +
         trip;
}

TEST(CatenarySimSweep, PaperRangeGivesFiveRowsRisingF1AndAPlot) {
  const fs::path dir = scratch_dir();
  const fs::path csv = dir / "sweep.csv", png = dir / "sweep.png";
  const SimRun r = run_sim(paper_sweep(csv) + Args{"--plot", png.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["points"].size(), 5u);
  std::string header;
  const auto rows = read_csv(csv, &header);
  EXPECT_EQ(header, "b,max_amp_mm,t_max_s,dominant_hz,f1_hz,f2_hz");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_NEAR(std::stod(rows.front()[0]), 0.86, 1e-12);
  EXPECT_NEAR(std::stod(rows.back()[0]), 1.0, 1e-12);
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 6u);
    EXPECT_GT(std::stod(rows[i][1]), 0);
    EXPECT_NEAR(std::stod(rows[i][5]), 2 * std::stod(rows[i][4]), 1e-8);
    if (i) {
      EXPECT_GT(std::stod(rows[i][4]), std::stod(rows[i - 1][4]));
    }
  }
  const std::string image = read_file(png);
  ASSERT_GT(image.size(), 1000u);
  EXPECT_EQ(image.substr(1, 3), "PNG");
}

TEST(CatenarySimSweep, ResultDoesNotDependOnTheThreadCount) {
  const fs::path dir = scratch_dir();
  const SimRun one = run_sim(paper_sweep(dir / "one.csv") + Args{"--threads", "1"});
  const SimRun two = run_sim(paper_sweep(dir / "two.csv") + Args{"--threads", "2"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string a = read_file(dir / "one.csv");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, read_file(dir / "two.csv"));
}

TEST(CatenarySimSweep, SvgPlot) {
  const fs::path dir = scratch_dir();
  const SimRun r = run_sim(paper_sweep(dir / "s.csv") + Args{"--plot", (dir / "s.svg").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_file(dir / "s.svg").find("<svg"), std::string::npos);
}

TEST(CatenarySimSweep, BadRangeOrPlotNameExits2BeforeAnyRun) {
  const fs::path dir = scratch_dir();
  expect_usage_error({"sweep", "--hoist", kHoist, "--b-from", "1.0", "--b-to", "0.9", "--b-step", "0.01", "--csv",
                      (dir / "x.csv").string()},
                     {"--b-to"});
  expect_usage_error({"sweep", "--hoist", kHoist, "--b-from", "0.9", "--b-to", "1.0", "--b-step", "0", "--csv",
                      (dir / "x.csv").string()},
                     {"--b-step"});
  expect_usage_error({"sweep", "--hoist", kHoist, "--b-from", "0.9", "--b-to", "1.0", "--b-step", "0.05", "--csv",
                      (dir / "x.csv").string(), "--plot", (dir / "x.gif").string()},
                     {"--plot", ".png"});
  expect_usage_error({"sweep", "--hoist", kHoist, "--b-from", "0.9", "--b-to", "1.0", "--b-step", "0.05"},
                     {"--csv"});
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
}

// ---- curve ---------------------------------------------------------------------------------

const std::string kSecondHoist = std::string(CATENARY_SOURCE_DIR) + "/tests/data/hoists/invented-six-rope.json";

std::vector<std::string> catenary4_curve(const std::string& from, const std::string& to, const std::string& step) {
  std::vector<std::string> trip = catenary4_trip(0.9);
  trip.erase(trip.begin() + 2, trip.begin() + 4);  // the curve sets b
  return Args{"curve", "--b-from", from, "--b-to", to, "--b-step", step} + trip;
}

// --json: one object per b with exactly b, max_amp_mm and f1_hz; the CSV the same numbers;
// f1 rising with b; a PNG when asked.
TEST(CatenarySimCurve, JsonPointsHaveExactlyTheirThreeKeysAndTheCsvAgrees) {
  const fs::path dir = scratch_dir();
  const SimRun r = run_sim(catenary4_curve("0.8", "1.2", "0.01") +
                           Args{"--json", "--csv", (dir / "c.csv").string(), "--plot", (dir / "c.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  ASSERT_EQ(j["points"].size(), 41u);
  std::string header;
  const auto rows = read_csv(dir / "c.csv", &header);
  EXPECT_EQ(header, "b,max_amp_mm,f1_hz");
  ASSERT_EQ(rows.size(), 41u);
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& p = j["points"][i];
    ASSERT_EQ(p.size(), 3u) << p.dump();
    for (const char* key : {"b", "max_amp_mm", "f1_hz"}) EXPECT_TRUE(p.contains(key)) << key;
    EXPECT_NEAR(std::stod(rows[i][1]) / p["max_amp_mm"].get<double>(), 1.0, kCsvRelativeTolerance);
    if (i) {
      EXPECT_GT(p["f1_hz"].get<double>(), j["points"][i - 1]["f1_hz"].get<double>());
    }
  }
  EXPECT_EQ(read_file(dir / "c.png").substr(1, 3), "PNG");
}

// The curve's fast trip against the sweep's Newmark trip at the same b: within the fast
// trip's 2 % (tests/model/fast_trip_test.cc); with --method newmark, the very same numbers.
TEST(CatenarySimCurve, AgreesWithTheNewmarkSweep) {
  const fs::path dir = scratch_dir();
  const SimRun sweep = run_sim(paper_sweep(dir / "s.csv") + Args{"--json"});
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  const SimRun fast = run_sim(catenary4_curve("0.86", "1.0", "0.035") + Args{"--json"});
  const SimRun newmark = run_sim(catenary4_curve("0.86", "1.0", "0.035") + Args{"--json", "--method", "newmark"});
  ASSERT_EQ(fast.exit_code, 0) << fast.err;
  ASSERT_EQ(newmark.exit_code, 0) << newmark.err;
  const auto s = sweep.json()["points"], f = fast.json()["points"], n = newmark.json()["points"];
  ASSERT_EQ(f.size(), s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(f[i]["max_amp_mm"].get<double>() / s[i]["max_amp_mm"].get<double>(), 1.0, 0.02);
    EXPECT_NEAR(n[i]["max_amp_mm"].get<double>() / s[i]["max_amp_mm"].get<double>(), 1.0, 1e-12);
    EXPECT_NEAR(f[i]["f1_hz"].get<double>(), s[i]["f1_hz"].get<double>(), 1e-9);
  }
}

// The invented hoist resonates on its 1st harmonic: the curve's largest point has f1 = f_rot.
TEST(CatenarySimCurve, SecondHoistPeaksWhereF1MeetsTheFirstHarmonic) {
  const SimRun r = run_sim({"curve", "--hoist", kSecondHoist, "--b-from", "0.95", "--b-to", "1.2", "--b-step", "0.005",
                            "--sheave-harmonic", "1:2.0", "--sheave-harmonic", "3:0.8", "--drum-harmonic", "1:0.3", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  double top = 0, f1 = 0;
  for (const auto& p : j["points"])
    if (p["max_amp_mm"].get<double>() > top) top = p["max_amp_mm"], f1 = p["f1_hz"];
  EXPECT_NEAR(f1 / j["rotation_hz"].get<double>(), 1.0, 0.01);
}

TEST(CatenarySimCurve, BadArgumentsExit2NamingThem) {
  expect_usage_error(catenary4_curve("1.0", "0.9", "0.01"), {"--b-to"});
  expect_usage_error(catenary4_curve("0.9", "1.0", "0"), {"--b-step"});
  expect_usage_error(catenary4_curve("0.9", "1.0", "0.01") + Args{"--speed", "-3"}, {"--speed"});
  expect_usage_error(catenary4_curve("0.9", "1.0", "0.01") + Args{"--method", "euler"}, {"--method"});
  expect_usage_error(catenary4_curve("0.9", "1.0", "0.01") + Args{"--sheave-harmonic", "2@2:1"}, {"--sheave-harmonic", "envelope"});
}

// ---- envelope ------------------------------------------------------------------------------

std::vector<std::string> paper_envelope() {
  const auto& t2 = paper()["table2_measured_groove_deflection"];
  Args a{"envelope", "--hoist", kHoist, "--creep-speed", "7", "--speed-step", "0.5", "--band-points", "3",
         "--advisory-b-from", "0.8", "--advisory-b-to", "1.2", "--advisory-b-step", "0.05"};
  for (int k = 0; k < 4; ++k) {
    std::ostringstream s;
    s << (k + 1) << "@2:" << t2["head_sheave"]["second_harmonic_amp_mm"][size_t(k)].get<double>();
    a.push_back("--sheave-harmonic");
    a.push_back(s.str());
  }
  return a + Args{"--drum-harmonic", "2:0.18", "--band", "2:0.88:0.94", "--band", "3:0.87:0.93", "--band", "4:0.86:0.92"};
}

// Rows for every speed (the maximum included) and both loads, pairs as shares of the clear
// spacing, the safe speeds exactly those within limits for both loads.
TEST(CatenarySimEnvelope, RowsPairsAndSafeSpeedsAreConsistent) {
  const fs::path dir = scratch_dir();
  const SimRun r = run_sim(paper_envelope() + Args{"--json", "--plot", (dir / "e.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  const auto& rows = j["rows"];
  ASSERT_EQ(rows.size(), 12u);  // 7, 7.5, ..., 9.47: 6 speeds x 2 loads
  EXPECT_DOUBLE_EQ(rows.back()["speed_m_per_s"].get<double>(), 9.47);
  const double spacing = j["clear_spacing_mm"];
  for (const auto& row : rows) {
    ASSERT_EQ(row["max_amp_mm"].size(), 4u);
    ASSERT_EQ(row["pair_pct"].size(), 3u);
    bool within = true;
    for (size_t k = 0; k < 3; ++k) {
      const double sum = row["max_amp_mm"][k].get<double>() + row["max_amp_mm"][k + 1].get<double>();
      EXPECT_NEAR(row["pair_pct"][k].get<double>(), 100 * sum / spacing, 1e-9);
      within &= row["pair_pct"][k].get<double>() < 60;
    }
    for (const auto& a : row["max_amp_mm"]) within &= a.get<double>() < 40;
    EXPECT_EQ(row["within_limits"].get<bool>(), within);
  }
  for (size_t i = 0; i < rows.size(); i += 2) {
    const double c = rows[i]["speed_m_per_s"];
    bool listed = false;
    for (const auto& s : j["safe_speeds_m_per_s"]) listed |= c >= s[0].get<double>() - 1e-12 && c <= s[1].get<double>() + 1e-12;
    EXPECT_EQ(listed, rows[i]["within_limits"].get<bool>() && rows[i + 1]["within_limits"].get<bool>()) << c;
  }
  EXPECT_EQ(j["safe_b"].size(), 4u);
  EXPECT_EQ(read_file(dir / "e.png").substr(1, 3), "PNG");
}

// Six ropes from the invented hoist's file: six amplitudes and five pairs a row.
TEST(CatenarySimEnvelope, SecondHoistHasSixRopesAndFivePairs) {
  const SimRun r = run_sim({"envelope", "--hoist", kSecondHoist, "--creep-speed", "11", "--speed-step", "1",
                            "--sheave-harmonic", "1:2.0", "--drum-harmonic", "1:0.3", "--band", "6:1.02:1.1",
                            "--band-points", "3", "--advisory-b-step", "0.1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  for (const auto& row : j["rows"]) {
    EXPECT_EQ(row["max_amp_mm"].size(), 6u);
    EXPECT_EQ(row["pair_pct"].size(), 5u);
  }
}

TEST(CatenarySimEnvelope, BadBandsAndSpeedsExit2NamingThem) {
  expect_usage_error({"envelope", "--hoist", kHoist, "--band", "5:0.9:1.0"}, {"--band", "1..4"});
  expect_usage_error({"envelope", "--hoist", kHoist, "--band", "2:1.0:0.9"}, {"--band", "B_MAX"});
  expect_usage_error({"envelope", "--hoist", kHoist, "--band", "2:x:0.9"}, {"--band", "'x'"});
  expect_usage_error({"envelope", "--hoist", kHoist, "--max-speed", "0.3"}, {"--max-speed", "--creep-speed"});
  expect_usage_error({"envelope", "--hoist", kHoist, "--collision-warning", "0"}, {"--collision-warning"});
  expect_usage_error({"envelope", "--hoist", kHoist, "--sheave-harmonic", "9@2:1"}, {"--sheave-harmonic", "4 ropes"});
}

}  // namespace
