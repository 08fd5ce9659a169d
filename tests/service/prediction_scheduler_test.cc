#include "catenary/service/prediction_scheduler.h"

#include <gtest/gtest.h>

#include "hoist_configs.h"

namespace catenary::service {
namespace {

constexpr double kT0 = 1765650000.0;

// Records what is submitted; finishes a run only when told.
class RecordingPredictor final : public Predictor {
 public:
  void submit(PredictionRequest r) override {
    submitted.push_back(r);
    running = true;
  }
  std::optional<PredictionResult> take() override {
    if (!finished) return std::nullopt;
    auto r = std::move(finished);
    finished.reset();
    return r;
  }
  bool busy() const override { return running; }
  void finish() {
    running = false;
    PredictionResult r;
    r.sequence = submitted.back().sequence;
    r.t_s = submitted.back().t_s;
    r.ok = true;
    finished = r;
  }
  std::vector<PredictionRequest> submitted;
  std::optional<PredictionResult> finished;
  bool running = false;
};

Estimates valid_estimates(const config::MonitorConfig& c, double b_min, double b_max) {
  Estimates e;
  const size_t n = size_t(c.hoist.rope_count());
  e.tension.valid = true;
  e.tension.imbalance_min.assign(n, b_min);
  e.tension.imbalance_max.assign(n, b_max);
  e.sheaves.resize(n);
  for (auto& s : e.sheaves) {
    s.valid = true;
    s.harmonics = {{1, 0.5, 0.0}, {2, 4.53, 1.0}, {3, 0.01, 0.0}};
  }
  return e;
}

TEST(PredictionScheduler, RequestCarriesEveryRopesBandAndThePresentHarmonics) {
  const config::MonitorConfig c = testing::second_hoist_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  ASSERT_TRUE(s.schedule(valid_estimates(c, 0.93, 1.04), kT0));
  ASSERT_EQ(predictor.submitted.size(), 1u);
  const PredictionRequest& r = predictor.submitted[0];
  EXPECT_EQ(r.sequence, 1u);
  ASSERT_EQ(r.catenaries.size(), 6u);
  for (int k = 1; k <= 6; ++k) {
    const auto& cat = r.catenaries[size_t(k - 1)];
    EXPECT_EQ(cat.catenary, k);
    EXPECT_EQ(cat.imbalance_min, 0.93);
    EXPECT_EQ(cat.imbalance_max, 1.04);
    // 0.01 mm is below min_harmonic_mm (0.05): left out; the others in metres.
    ASSERT_EQ(cat.sheave.size(), 2u);
    EXPECT_DOUBLE_EQ(cat.sheave[1].amplitude_m, 4.53e-3);
  }
  EXPECT_EQ(r.hoist.main_rope_count, 6);
  EXPECT_EQ(r.settings.mode_count, c.prediction.mode_count);
}

TEST(PredictionScheduler, RunsAfterTheIntervalOrEarlierWhenTheBandMoved) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  const auto& p = c.prediction;
  ASSERT_TRUE(s.schedule(valid_estimates(c, 0.95, 1.02), kT0));
  EXPECT_FALSE(s.schedule(valid_estimates(c, 0.80, 1.02), kT0 + 1));  // busy
  predictor.finish();
  const auto taken = s.take();
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken->sequence, 1u);
  const PredictionResult* latest = s.latest();
  EXPECT_EQ(latest ? latest->sequence : 0u, 1u);
  // The same state: not before the interval.
  EXPECT_FALSE(s.schedule(valid_estimates(c, 0.95, 1.02), kT0 + p.interval_s - 1));
  // A band edge moved by more than imbalance_change, but before min_interval_s: not yet.
  const double moved = 0.95 - 2 * p.imbalance_change;
  EXPECT_FALSE(s.schedule(valid_estimates(c, moved, 1.02), kT0 + p.min_interval_s / 2));
  // ... after it: at once.
  ASSERT_TRUE(s.schedule(valid_estimates(c, moved, 1.02), kT0 + p.min_interval_s + 1));
  ASSERT_EQ(predictor.submitted.size(), 2u);
  EXPECT_EQ(predictor.submitted[1].sequence, 2u);
  predictor.finish();
  s.take();
  // An unchanged state runs again after the interval.
  EXPECT_TRUE(s.schedule(valid_estimates(c, moved, 1.02), kT0 + p.min_interval_s + 1 + p.interval_s));
}

TEST(PredictionScheduler, NothingRunsWithoutAValidTensionOrGrooves) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  Estimates e = valid_estimates(c, 0.95, 1.02);
  e.tension.valid = false;
  EXPECT_FALSE(s.schedule(e, kT0));
  e = valid_estimates(c, 0.95, 1.02);
  e.sheaves[2].valid = false;
  EXPECT_FALSE(s.schedule(e, kT0));
  EXPECT_TRUE(predictor.submitted.empty());
  EXPECT_FALSE(s.last_submit_s());
}

}  // namespace
}  // namespace catenary::service
