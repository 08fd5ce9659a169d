// History as one consumer of the pipeline's messages: trips written, the commissioning
// baseline, retention, the forecast published after each trip, the baseline command; and the
// report's command line on bad arguments and files.
#include "catenary/history/history.h"
#include "catenary/history/history_output.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "child_process.h"
#include "mosquitto_broker.h"
#include "text_file.h"

namespace catenary::history {
namespace {

using nlohmann::json;
using wire::Kind;

constexpr double kT0 = 1765650000.0;

HistoryOptions options(const std::string& file) {
  HistoryOptions o;
  o.file = file;
  o.hoist = {7.86, 43.74, 2.25, 10, 0.1};
  o.baseline_trips = 3;
  return o;
}

// One trip i of a 3-rope hoist: rope 2's b falls 0.01 per trip; a 1 mm 2nd harmonic on
// every sheave.
std::vector<wire::OutMessage> trip_messages(int i) {
  const double start = kT0 + 100.0 * i, end = start + 80;
  std::vector<wire::OutMessage> out;
  const std::vector<double> b{1 + 0.005 * i, 1 - 0.01 * i, 1 + 0.005 * i};
  json ropes = json::array();
  for (size_t k = 0; k < b.size(); ++k)
    ropes.push_back({{"rope", k + 1}, {"tension_n", b[k] * 129500}, {"imbalance", b[k]}, {"imbalance_min", b[k]},
                     {"imbalance_max", b[k]}});
  out.push_back({Kind::kEstimate, "estimate/tension",
                 json({{"t", start + 40}, {"valid", true}, {"mean_tension_n", 129500}, {"ropes", ropes}}).dump(), std::nullopt});
  for (int k = 1; k <= 3; ++k)
    out.push_back({Kind::kEstimate, "estimate/groove/sheave-" + std::to_string(k),
                   json({{"t", start + 40}, {"valid", true}, {"deflection_amplitude_mm", 1.2}, {"limit_mm", 2.0},
                         {"harmonics", {{{"n", 2}, {"amplitude_mm", 1.0}, {"phase_deg", 0}}}}}).dump(), std::nullopt});
  out.push_back({Kind::kTrip, "event/trip",
                 json({{"start_t", start}, {"end_t", end}, {"cruise_start_t", start + 12}, {"cruise_end_t", end - 12},
                       {"direction", "down"}, {"load", "empty"}, {"cruise_speed_m_per_s", 9.47}, {"source", "speed"}}).dump(),
                 std::nullopt});
  return out;
}

TEST(History, WritesEachTripMarksTheCommissioningBaselineAndPublishesTheForecast) {
  test::TempDir dir("history-service");
  std::string error;
  auto h = History::open(options(dir.file("h.db")), &error);
  ASSERT_TRUE(h) << error;
  std::vector<std::optional<double>> to_resonance;
  for (int i = 0; i < 8; ++i) {
    std::vector<wire::OutMessage> published;
    for (const auto& m : trip_messages(i))
      for (auto& p : h->on_output(m)) published.push_back(std::move(p));
    ASSERT_EQ(published.size(), 2u) << h->last_error();
    EXPECT_EQ(published[0].path, "estimate/forecast");
    EXPECT_EQ(published[0].kind, Kind::kEstimate);
    // The trips document, retained, for readers that cannot open the file: every trip so far
    // (up to 50), the newest last, the commissioning baseline, and the same forecast.
    EXPECT_EQ(published[1].path, "history/trips");
    EXPECT_EQ(published[1].kind, Kind::kHistory);
    EXPECT_TRUE(published[1].retain());
    const json doc = json::parse(published[1].payload);
    EXPECT_EQ(doc["available"], true);
    ASSERT_EQ(doc["trips"].size(), static_cast<size_t>(i + 1));
    EXPECT_EQ(doc["trips"].back()["id"], i + 1);
    EXPECT_EQ(doc["baseline"].size(), static_cast<size_t>(std::min(i + 1, 3)));
    const json f = json::parse(published[0].payload);
    EXPECT_EQ(doc["forecast"].is_null() ? json() : doc["forecast"]["ropes"], f["ropes"]);
    EXPECT_EQ(f["trip_id"], i + 1);
    ASSERT_EQ(f["ropes"].size(), 3u);
    const json& r2 = f["ropes"][1];
    EXPECT_EQ(r2["rope"], 2);
    to_resonance.push_back(r2["trips_to_resonance"].is_number() ? std::optional<double>(r2["trips_to_resonance"].get<double>())
                                                                 : std::nullopt);
  }
  EXPECT_EQ(h->counters().trips_written, 8u);
  // The first 3 trips are the baseline, and a later trip does not join it.
  const auto marks = h->store().baseline();
  ASSERT_EQ(marks.size(), 3u);
  EXPECT_EQ(marks.back().trip_id, 3);
  EXPECT_EQ(marks[0].source, "commissioning");
  // No forecast before min_trips (4), then one that shrinks by one trip per trip (a
  // noiseless line).
  EXPECT_FALSE(to_resonance[2]);
  ASSERT_TRUE(to_resonance[3]);
  for (size_t i = 4; i < to_resonance.size(); ++i) {
    ASSERT_TRUE(to_resonance[i]);
    EXPECT_NEAR(*to_resonance[i - 1] - *to_resonance[i], 1.0, 1e-9);
  }
  // The command moves the baseline; the commissioning is over.
  const wire::OutMessage reply = h->baseline_command(R"({"from_trip": 6, "to_trip": 7, "by": "engineer"})", kT0 + 900);
  EXPECT_EQ(reply.kind, Kind::kReply);
  EXPECT_EQ(json::parse(reply.payload)["trips"], json({6, 7}));
  for (const auto& m : trip_messages(8)) h->on_output(m);
  EXPECT_EQ(h->store().baseline().size(), 2u);
}

TEST(HistoryOutput, AnswersEachTripWithTheForecastAndServesOnlyTheBaselineCommand) {
  test::TempDir dir("history-output");
  std::string error;
  auto out = HistoryOutput::open(options(dir.file("h.db")), &error);
  ASSERT_TRUE(out) << error;
  EXPECT_EQ(out->name(), "history");
  std::vector<wire::OutMessage> more;
  for (int i = 0; i < 5; ++i) out->consume(trip_messages(i), kT0 + 100.0 * i, more);
  // Per trip one estimate/forecast and one history/trips document, nothing else.
  ASSERT_EQ(more.size(), 10u);
  for (size_t i = 0; i < more.size(); ++i) EXPECT_EQ(more[i].path, i % 2 == 0 ? "estimate/forecast" : "history/trips");
  EXPECT_EQ(json::parse(more[8].payload)["trip_id"], 5);
  // cmd/history/baseline is the output's; the pipeline's commands are not.
  more.clear();
  EXPECT_FALSE(out->command("alarm/ack", R"({"alarm": "imbalance/rope-1"})", kT0 + 600, more));
  EXPECT_TRUE(more.empty());
  ASSERT_TRUE(out->command("history/baseline", R"({"from_trip": 4, "to_trip": 5, "by": "J. Engineer"})", kT0 + 600, more));
  ASSERT_EQ(more.size(), 1u);
  EXPECT_EQ(more[0].kind, Kind::kReply);
  EXPECT_EQ(more[0].path, "event/command");
  const json ok = json::parse(more[0].payload);
  EXPECT_TRUE(ok["ok"].get<bool>()) << more[0].payload;
  EXPECT_EQ(ok["trips"], json({4, 5}));
  ASSERT_TRUE(out->command("history/baseline", R"({"from_trip": 40})", kT0 + 601, more));
  const json refused = json::parse(more.back().payload);
  EXPECT_FALSE(refused["ok"].get<bool>());
  EXPECT_EQ(out->history().store().baseline().size(), 2u) << "a refused command leaves the baseline";
}

TEST(History, BadOptionsAreNamed) {
  std::string error;
  HistoryOptions o = options("");
  EXPECT_FALSE(History::open(o, &error));
  EXPECT_EQ(error, "history file: missing");
  o = options("/tmp/x.db");
  o.retention.max_size_mib = -1;
  EXPECT_FALSE(History::open(o, &error));
  EXPECT_EQ(error, "retention max_size_mib: expected a size in MiB > 0");
  o = options("/tmp/x.db");
  o.hoist.catenary_length_m = 0;
  EXPECT_FALSE(History::open(o, &error));
  EXPECT_EQ(error, "forecast model: the catenary length must be > 0 m");
  o = options("/nonexistent-dir/h.db");
  EXPECT_FALSE(History::open(o, &error));
  EXPECT_EQ(error.rfind("/nonexistent-dir/h.db: cannot open", 0), 0u) << error;
}

TEST(Report, BadArgumentsAndFilesExitTwoWithAMessage) {
  test::TempDir dir("history-report");
  const std::string text = dir.file("notes.txt");
  ASSERT_TRUE(test::write_text(text, "not a database at all, just some words in a file\n"));
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{}, "--history is required"},
      {{"--history", dir.file("missing.db"), "--out", dir.file("r.html")}, dir.file("missing.db") + ": no such file"},
      {{"--history", text, "--out", dir.file("r.html")}, text + ": not an SQLite database"},
      {{"--history", text, "--out", dir.file("r.html"), "--from", "yesterday"}, "--from"},
      {{"--history", text, "--out", dir.file("r.html"), "--from", "20", "--to", "10"}, "--to is before --from"},
      {{"--history", text, "--out", "/nonexistent-dir/r.html"}, text + ": not an SQLite database"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv{CATENARY_REPORT_BINARY};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const std::string log = dir.file("report.log");
    const int rc = test::run_bounded(argv, test::ChildProcess::Output{log, "", true}, std::chrono::seconds(30));
    EXPECT_EQ(rc, 2) << c.message;
    EXPECT_NE(test::read_text(log).find(c.message), std::string::npos) << test::read_text(log);
  }
  // A good history with an output that cannot be written: exit 2, the output named.
  {
    std::string error;
    auto h = History::open(options(dir.file("good.db")), &error);
    ASSERT_TRUE(h) << error;
    for (int i = 0; i < 2; ++i)
      for (const auto& m : trip_messages(i)) h->on_output(m);
  }
  const std::string log = dir.file("report2.log");
  EXPECT_EQ(test::run_bounded({CATENARY_REPORT_BINARY, "--history", dir.file("good.db"), "--out", "/nonexistent-dir/r.html"},
                              test::ChildProcess::Output{log, "", true}, std::chrono::seconds(30)),
            2);
  EXPECT_NE(test::read_text(log).find("/nonexistent-dir/r.html"), std::string::npos) << test::read_text(log);
  // And a writable one: exit 0, one HTML file with inline SVG and no script or remote link.
  const std::string html_file = dir.file("r.html");
  EXPECT_EQ(test::run_bounded({CATENARY_REPORT_BINARY, "--history", dir.file("good.db"), "--out", html_file},
                              test::ChildProcess::Output{log, "", true}, std::chrono::seconds(30)),
            0)
      << test::read_text(log);
  const std::string html = test::read_text(html_file);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

}  // namespace
}  // namespace catenary::history
