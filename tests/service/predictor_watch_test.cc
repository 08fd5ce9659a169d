// daemon/predictor: a model run that lasts more than two prediction intervals is a hung
// worker. The decision (PredictorWatch, time as an argument), then a monitor whose predictor
// never finishes on purpose.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "catenary/config/daemon_config.h"
#include "catenary/service/monitor.h"
#include "catenary/service/predictor_watch.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"

namespace catenary::service {
namespace {

const std::string kSource = CATENARY_SOURCE_DIR;
constexpr double kT0 = 1765650000.0;

TEST(PredictorWatch, StuckOnlyOnceARunHasLastedLongerThanTheLimitAndNoLongerAfterItsResult) {
  PredictorWatch w;
  EXPECT_FALSE(w.check(kT0, 120).stuck);  // nothing submitted
  EXPECT_FALSE(w.check(kT0, 120).running_s);
  w.started(kT0);
  EXPECT_FALSE(w.check(kT0 + 120, 120).stuck);  // at the limit: not yet
  const PredictorVerdict late = w.check(kT0 + 120.5, 120);
  EXPECT_TRUE(late.stuck);
  EXPECT_DOUBLE_EQ(*late.running_s, 120.5);
  w.seen_busy(kT0 + 100);  // seen busy again: the run's start stays
  EXPECT_TRUE(w.check(kT0 + 121, 120).stuck);
  w.finished(kT0 + 130);
  const PredictorVerdict done = w.check(kT0 + 131, 120);
  EXPECT_FALSE(done.stuck);
  EXPECT_FALSE(done.running_s);
  EXPECT_DOUBLE_EQ(*done.last_run_s, 130);
  // The limit is the caller's: a longer interval after a reload moves it.
  w.started(kT0 + 200);
  EXPECT_FALSE(w.check(kT0 + 400, 240).stuck);
  EXPECT_TRUE(w.check(kT0 + 441, 240).stuck);
}

// A worker that takes requests and never answers until told to (a hung model run).
class HungPredictor final : public Predictor {
 public:
  void submit(PredictionRequest r) override { requests.push_back(std::move(r)); }
  std::optional<PredictionResult> take() override {
    if (!answer) return std::nullopt;
    std::optional<PredictionResult> out = std::move(answer);
    answer.reset();
    return out;
  }
  bool busy() const override { return requests.size() > answered; }
  void finish() {
    PredictionResult r;
    r.sequence = requests.back().sequence;
    r.t_s = requests.back().t_s;
    r.ok = true;
    answer = r;
    answered = requests.size();
  }
  std::vector<PredictionRequest> requests;
  std::optional<PredictionResult> answer;
  std::size_t answered = 0;
};

// The retained daemon/predictor states a batch published.
std::vector<nlohmann::json> predictor_states(const std::vector<wire::OutMessage>& out) {
  std::vector<nlohmann::json> s;
  for (const auto& m : out)
    if (m.path == "alarm/daemon/predictor") s.push_back(nlohmann::json::parse(m.payload));
  return s;
}

TEST(MonitorPredictor, AHungModelRunRaisesDaemonPredictorWithinTwoIntervalsAndItsResultClearsIt) {
  std::string error;
  auto dc = config::load_daemon_config(kSource + "/config/catenaryd.json", &error);
  ASSERT_TRUE(dc) << error;
  const config::MonitorConfig& c = dc->monitor;
  const double interval_s = c.prediction.interval_s, evaluation_s = c.estimation.publish_interval_s;
  HungPredictor predictor;
  Monitor m(c, predictor);
  std::vector<wire::OutMessage> out;

  // The repaired hoist's first trip until the first request goes out (valid tension and
  // harmonics: about half a minute in).
  auto s = synth::load_scenario_file(kSource + "/config/scenarios/repaired.json", &error);
  ASSERT_TRUE(s) << error;
  s->trips.resize(1);
  s->transverse.stream.enabled = false;
  const synth::GenerateResult g = synth::generate(*s);
  ASSERT_TRUE(g.ok) << g.message;
  double now = 0;
  for (const auto& r : g.records) {
    now = r.receive_time_s;
    m.tick(now, out);
    m.on_message(r.topic, r.payload, now, out);
    if (!predictor.requests.empty()) break;
  }
  ASSERT_EQ(predictor.requests.size(), 1u) << "no prediction was requested";
  const double submitted_s = predictor.requests[0].t_s;

  // Evaluations every 100 ms of clock (as the daemon's tick) until just before two intervals.
  auto run_until = [&](double t_s) {
    std::vector<nlohmann::json> states;
    for (; now < t_s; now += 0.1) {
      out.clear();
      m.tick(now, out);
      for (auto& j : predictor_states(out)) states.push_back(std::move(j));
    }
    return states;
  };
  for (const auto& st : run_until(submitted_s + 2 * interval_s - 0.05))
    EXPECT_FALSE(st.value("active", false)) << st.dump();
  // Raised after two intervals, at the latest one evaluation later.
  const auto raised = run_until(submitted_s + 2 * interval_s + evaluation_s + 0.1);
  ASSERT_FALSE(raised.empty());
  EXPECT_TRUE(raised.back().value("active", false)) << raised.back().dump();
  EXPECT_NE(raised.back().value("message", "").find("hung"), std::string::npos) << raised.back().dump();
  EXPECT_EQ(predictor.requests.size(), 1u);  // nothing queued behind the hung run

  // The run completes: cleared at the next evaluation.
  predictor.finish();
  const auto cleared = run_until(now + evaluation_s + 0.1);
  ASSERT_FALSE(cleared.empty());
  EXPECT_FALSE(cleared.back().value("active", true)) << cleared.back().dump();
}

}  // namespace
}  // namespace catenary::service
