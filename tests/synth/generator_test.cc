#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "catenary/model/tension.h"
#include "synth_test_support.h"

namespace catenary::synth {
namespace {

using test::decode_ok;
using test::on_topic;

std::string concat(const GenerateResult& r) {
  std::string out;
  for (const auto& rec : r.records) out += std::to_string(rec.receive_time_s) + rec.topic + rec.payload + "\n";
  return out;
}

TEST(Generator, TheSameScenarioGivesTheSameRecords) {
  const Scenario s = test::read(test::small_scenario());
  EXPECT_EQ(concat(generate(s)), concat(generate(s)));
}

TEST(Generator, AnotherSeedGivesAnotherLog) {
  Scenario s = test::read(test::small_scenario());
  const std::string a = concat(generate(s));
  s.seed = 8;
  EXPECT_NE(a, concat(generate(s)));
}

TEST(Generator, RecordsAreInTimeOrderWithTheGatewayLatency) {
  const Scenario s = test::read(test::small_scenario());
  const GenerateResult r = generate(s);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(std::is_sorted(r.records.begin(), r.records.end(),
                             [](const auto& a, const auto& b) { return a.receive_time_s < b.receive_time_s; }));
  for (const auto* rec : on_topic(r, "/in/sheave/4/deflection")) {
    const auto b = decode_ok(rec->payload);
    ASSERT_EQ(b.values.size(), 50u);  // 500 Hz, 0.1 s
    EXPECT_DOUBLE_EQ(b.dt_s, 0.002);
    const double latency = rec->receive_time_s - (b.t0_s + 0.1);
    EXPECT_GE(latency, 0.005 - 2e-6);
    EXPECT_LE(latency, 0.030 + 2e-6);
  }
  EXPECT_EQ(on_topic(r, "/in/winder/payload").size(), 2u);  // once per trip
  EXPECT_EQ(decode_ok(on_topic(r, "/in/equalizer/1/pressure").front()->payload).values.size(), 10u);
  EXPECT_EQ(decode_ok(on_topic(r, "/in/winder/speed").front()->payload).values.size(), 2u);
  EXPECT_FALSE(on_topic(r, "/in/winder/position").empty());
  EXPECT_FALSE(on_topic(r, "/in/drum/deflection").empty());
}

// theta(t) = s(t)/R from the synthesized speed samples (speed linear between samples, so
// s is integrated exactly by the trapezoid rule between the 20 Hz samples and by a quadratic
// inside an interval).
struct SpeedTrack {
  std::vector<double> t, c, s;
  double travel_at(double time) const {
    if (time <= t.front()) return 0;
    auto it = std::upper_bound(t.begin(), t.end(), time);
    const size_t i = static_cast<size_t>(it - t.begin()) - 1;
    if (i + 1 >= t.size()) return s.back() + c.back() * (time - t.back());
    const double h = t[i + 1] - t[i], tau = time - t[i];
    return s[i] + c[i] * tau + (c[i + 1] - c[i]) * tau * tau / (2 * h);
  }
};

SpeedTrack speed_track(const GenerateResult& r) {
  SpeedTrack track;
  for (const auto* rec : on_topic(r, "/in/winder/speed")) {
    const auto b = decode_ok(rec->payload);
    for (size_t i = 0; i < b.values.size(); ++i) {
      track.t.push_back(b.t0_s + static_cast<double>(i) * b.dt_s);
      track.c.push_back(*b.values[i]);
    }
  }
  track.s.assign(track.t.size(), 0);
  for (size_t i = 1; i < track.t.size(); ++i)
    track.s[i] = track.s[i - 1] + 0.5 * (track.c[i] + track.c[i - 1]) * (track.t[i] - track.t[i - 1]);
  return track;
}

// The scenario's a_2 of sheave 4 (4.53 mm) recovered by least squares from the synthesized
// samples against theta from the synthesized speed. With sigma = 0.05 mm white noise and
// about 26000 samples the amplitude's standard error is sigma sqrt(2/N) = 4e-4 mm (1e-4 of
// a_2); the speed's 6-decimal rounding and the 20 Hz reconstruction of theta add less
// than 1e-3 rad. 2 % is therefore a loose bound that still catches a wrong angle (theta from
// time instead of travel, wrong R, wrong order) or a wrong amplitude unit.
TEST(Generator, SheaveDeflectionFitRecoversTheSecondHarmonic) {
  constexpr double kTolerance = 0.02;
  const Scenario s = test::read(test::small_scenario());
  const GenerateResult r = generate(s);
  ASSERT_TRUE(r.ok);
  const SpeedTrack track = speed_track(r);
  const double R = s.hoist.parameters.wheel_radius_m;
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(5, 5);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(5);
  long n = 0;
  for (const auto* rec : on_topic(r, "/in/sheave/4/deflection")) {
    const auto b = decode_ok(rec->payload);
    for (size_t i = 0; i < b.values.size(); ++i) {
      const double theta = track.travel_at(b.t0_s + static_cast<double>(i) * b.dt_s) / R;
      Eigen::VectorXd row(5);
      row << 1, std::sin(theta), std::cos(theta), std::sin(2 * theta), std::cos(2 * theta);
      ata += row * row.transpose();
      atb += row * *b.values[i];
      ++n;
    }
  }
  ASSERT_GT(n, 20000);
  const Eigen::VectorXd x = ata.ldlt().solve(atb);
  const double a1 = std::hypot(x(1), x(2)), a2 = std::hypot(x(3), x(4));
  EXPECT_NEAR(a2, 4.53, kTolerance * 4.53);
  EXPECT_NEAR(a1, 4.781, kTolerance * 4.781);
  EXPECT_NEAR(std::atan2(x(4), x(3)) * 180 / std::numbers::pi, 120, 2.0);
}

// Sum_k p_k area / n = P_A because sum_k b_k / n = 1; the mean of four noises of 0.02 MPa has
// sigma 0.01 MPa, so the worst of ~5000 instants stays within 5 sigma.
TEST(Generator, PressuresTimesAreaAreTheModelTensions) {
  constexpr double kNoiseMpa = 0.02;
  const Scenario s = test::read(test::small_scenario());
  const GenerateResult r = generate(s);
  std::map<long, std::vector<double>> by_sample;  // sample index -> p_1..p_4
  std::map<long, double> time_of;
  for (int k = 1; k <= 4; ++k) {
    for (const auto* rec : on_topic(r, "/in/equalizer/" + std::to_string(k) + "/pressure")) {
      const auto b = decode_ok(rec->payload);
      for (size_t i = 0; i < b.values.size(); ++i) {
        const double t = b.t0_s + static_cast<double>(i) * b.dt_s - s.start_epoch_s;
        const long key = std::lround(t * 50);
        by_sample[key].push_back(*b.values[i]);
        time_of[key] = t;
      }
    }
  }
  const auto& h = s.hoist.parameters;
  double max_err = 0, sum_sq = 0;
  std::vector<double> ratio_1;
  for (const auto& [key, p] : by_sample) {
    ASSERT_EQ(p.size(), 4u);
    const Kinematics km = kinematics_at(s, r.plan, time_of[key]);
    const double pa_mpa =
        model::mean_rope_tension_n(h, km.payload_kg, h.hanging_length_at_top_m + km.depth_m, -km.accel_m_per_s2) /
        s.equalizer.area_m2 / 1e6;
    const double mean = (p[0] + p[1] + p[2] + p[3]) / 4;
    max_err = std::max(max_err, std::abs(mean - pa_mpa));
    sum_sq += (mean - pa_mpa) * (mean - pa_mpa);
    ratio_1.push_back(p[0] / pa_mpa);
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(by_sample.size()));
  EXPECT_NEAR(rms, kNoiseMpa / 2, 0.2 * kNoiseMpa / 2);
  EXPECT_LT(max_err, 5 * kNoiseMpa / 2);
  // b_1 = 1.31 fluctuating by 0.03 (then normalised): its ratio stays in that band.
  for (double b : ratio_1) EXPECT_NEAR(b, 1.31 / (4.01 / 4), 0.03 + 5 * kNoiseMpa / 6.4 + 0.01);
}

TEST(Generator, ADriftMovesEachTripsSharesByItsStep) {
  // Four short trips without fluctuation: trip i's pressures give b_k = (b_k0 + i d_k) / mean.
  nlohmann::json doc = test::small_scenario();
  doc["trips"] = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) doc["trips"].push_back({{"distance_m", 60}, {"cruise_speed_m_per_s", 3}});
  doc["equalizer"] = {{"imbalance", {1.0, 1.0, 1.0, 1.0}}, {"drift_per_trip", {0.01, 0.01, -0.03, 0.01}},
                      {"fluctuation_components", 0}, {"noise_mpa", 0}};
  const Scenario s = test::read(doc);
  const GenerateResult r = generate(s);
  ASSERT_TRUE(r.ok) << r.message;
  std::map<int, std::vector<double>> ratio;  // trip -> p_3 / mean p over its samples
  std::map<long, std::vector<double>> by_sample;
  std::map<long, double> time_of;
  for (int k = 1; k <= 4; ++k) {
    for (const auto* rec : on_topic(r, "/in/equalizer/" + std::to_string(k) + "/pressure")) {
      const auto b = decode_ok(rec->payload);
      for (size_t i = 0; i < b.values.size(); ++i) {
        const double t = b.t0_s + static_cast<double>(i) * b.dt_s - s.start_epoch_s;
        by_sample[std::lround(t * 50)].push_back(*b.values[i]);
        time_of[std::lround(t * 50)] = t;
      }
    }
  }
  for (const auto& [key, p] : by_sample) {
    const int trip = kinematics_at(s, r.plan, time_of[key]).trip;
    if (trip < 0) continue;
    ratio[trip].push_back(p[2] / ((p[0] + p[1] + p[2] + p[3]) / 4));
  }
  ASSERT_EQ(ratio.size(), 4u);
  // The shares sum to 4 at every trip (the drift does): b_3 = 1 - 0.03 i exactly, no noise.
  for (const auto& [trip, rs] : ratio)
    for (double b : rs) EXPECT_NEAR(b, 1 - 0.03 * trip, 1e-6) << "trip " << trip;
}

TEST(Generator, ADriftThatLeavesTheRangeIsRefused) {
  nlohmann::json doc = test::small_scenario();
  doc["equalizer"] = {{"imbalance", {1.0, 1.0, 1.0, 1.0}}, {"drift_per_trip", {0.0, 0.0, -0.2, 0.0, 0.1}}};
  json::Problems p;
  EXPECT_FALSE(read_scenario(doc, "", p));
  EXPECT_NE(p.text().find("/equalizer/drift_per_trip: expected one d_k per rope (4), found 5"), std::string::npos) << p.text();
  doc["trips"] = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) doc["trips"].push_back({{"distance_m", 60}, {"cruise_speed_m_per_s", 3}});
  doc["equalizer"]["drift_per_trip"] = {0.0, 0.0, -0.19, 0.0};
  json::Problems q;
  EXPECT_FALSE(read_scenario(doc, "", q));
  EXPECT_NE(q.text().find("/equalizer/drift_per_trip/2: b_k0 + (trips - 1) x d_k = 0.050000 at the last trip"),
            std::string::npos) << q.text();
}

nlohmann::json faulty_scenario() {
  nlohmann::json doc = test::small_scenario();
  doc["faults"] = {
      {{"type", "stop"}, {"channel", "sheave-2-deflection"}, {"start_s", 10}, {"end_s", 15}},
      {{"type", "stuck"}, {"channel", "cylinder-3-pressure"}, {"start_s", 5}, {"end_s", 20}},
      {{"type", "end_stop"}, {"channel", "cylinder-1-pressure"}, {"start_s", 2}, {"drift_per_s", 0}},
      {{"type", "malformed"}, {"channel", "sheave-1-deflection"}, {"start_s", 5}, {"end_s", 40}, {"fraction", 0.2}},
      {{"type", "duplicate"}, {"channel", "winder-speed"}, {"start_s", 5}, {"end_s", 40}, {"fraction", 0.3}},
      {{"type", "gap"}, {"channel", "drum-deflection"}, {"start_s", 20}, {"end_s", 20.5}},
      {{"type", "out_of_range"}, {"channel", "cylinder-2-pressure"}, {"start_s", 30}, {"end_s", 32}, {"value", 1e6}},
  };
  return doc;
}

double rel_t0(const Scenario& s, const ingest::SampleBlock& b) { return b.t0_s - s.start_epoch_s; }

TEST(GeneratorFaults, StopLeavesNoMessageInItsWindow) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  size_t outside = 0;
  for (const auto* rec : on_topic(r, "/in/sheave/2/deflection")) {
    const double t = rel_t0(s, decode_ok(rec->payload));
    EXPECT_FALSE(t >= 10 - 1e-9 && t < 15 - 1e-9) << t;
    ++outside;
  }
  EXPECT_EQ(outside, static_cast<size_t>(std::floor(r.plan.duration_s / 0.1 + 1e-9)) - 50);
}

TEST(GeneratorFaults, StuckRepeatsTheLastValueExactly) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  std::vector<double> in_window;
  for (const auto* rec : on_topic(r, "/in/equalizer/3/pressure")) {
    const auto b = decode_ok(rec->payload);
    if (rel_t0(s, b) >= 5 - 1e-9 && rel_t0(s, b) < 20 - 1e-9)
      for (const auto& v : b.values) in_window.push_back(*v);
  }
  ASSERT_EQ(in_window.size(), 750u);  // 15 s at 50 Hz
  for (double v : in_window) EXPECT_EQ(v, in_window.front());
}

double range_of(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

TEST(GeneratorFaults, AnEndStopCylinderNoLongerFollowsTheCommonMovement) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  auto during_first_trip = [&](int k) {
    std::vector<double> out;
    for (const auto* rec : on_topic(r, "/in/equalizer/" + std::to_string(k) + "/pressure")) {
      const auto b = decode_ok(rec->payload);
      const double t = rel_t0(s, b);
      if (t >= r.plan.trips[0].start_s && t < r.plan.trips[0].end_s)
        for (const auto& v : b.values) out.push_back(*v);
    }
    return out;
  };
  const auto p1 = during_first_trip(1), p4 = during_first_trip(4);
  // Cylinder 4 follows the acceleration's +-0.3 MPa; cylinder 1 holds its value (noise only).
  EXPECT_GT(range_of(p4), 0.3);
  EXPECT_LT(range_of(p1), 8 * 0.02);
}

TEST(GeneratorFaults, MalformedPayloadsAreExactlyThoseTheDecoderRefuses) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  size_t malformed = 0;
  for (const auto& rec : r.records) {
    const bool ok = wire::decode_payload(rec.payload).ok();
    EXPECT_EQ(ok, !rec.malformed) << rec.topic << " " << rec.payload;
    if (rec.malformed) {
      ++malformed;
      EXPECT_EQ(rec.channel, (ingest::ChannelId{ingest::ChannelKind::kSheaveDeflection, 1}));
    }
  }
  // 350 blocks in the window, 20 % of them: well away from 0 and from all.
  EXPECT_GT(malformed, 40u);
  EXPECT_LT(malformed, 110u);
}

TEST(GeneratorFaults, DuplicatesRepeatTheirSeq) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  std::map<uint64_t, int> seen;
  size_t flagged = 0;
  for (const auto* rec : on_topic(r, "/in/winder/speed")) {
    const auto b = decode_ok(rec->payload);
    ++seen[*b.seq];
    if (rec->duplicate) {
      ++flagged;
      EXPECT_GE(rel_t0(s, b), 5 - 1e-9);
      EXPECT_LT(rel_t0(s, b), 40);
    }
  }
  size_t repeated = 0;
  for (const auto& [seq, n] : seen) {
    EXPECT_LE(n, 2);
    if (n == 2) ++repeated;
  }
  EXPECT_EQ(repeated, flagged);
  EXPECT_GT(flagged, 50u);  // 30 % of 350 blocks
}

TEST(GeneratorFaults, AGapIsASeqJump) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  std::vector<uint64_t> seqs;
  for (const auto* rec : on_topic(r, "/in/drum/deflection")) seqs.push_back(*decode_ok(rec->payload).seq);
  size_t jumps = 0;
  for (size_t i = 1; i < seqs.size(); ++i) {
    if (seqs[i] != seqs[i - 1] + 1) {
      ++jumps;
      EXPECT_EQ(seqs[i - 1], 199u);
      EXPECT_EQ(seqs[i], 205u);  // blocks 200..204 (20.0 .. 20.4 s) dropped
    }
  }
  EXPECT_EQ(jumps, 1u);
}

TEST(GeneratorFaults, OutOfRangeValuesReplaceTheSamples) {
  const Scenario s = test::read(faulty_scenario());
  const GenerateResult r = generate(s);
  size_t absurd = 0;
  for (const auto* rec : on_topic(r, "/in/equalizer/2/pressure")) {
    const auto b = decode_ok(rec->payload);
    const bool in = rel_t0(s, b) >= 30 - 1e-9 && rel_t0(s, b) < 32 - 1e-9;
    for (const auto& v : b.values) {
      EXPECT_EQ(*v == 1e6, in);
      absurd += *v == 1e6;
    }
  }
  EXPECT_EQ(absurd, 100u);
}

TEST(Generator, TransverseComesFromTheModelAtMidspan) {
  nlohmann::json doc = test::small_scenario();
  doc["transverse"] = {{"enabled", true}, {"modes", 8}, {"time_step_s", 0.002}};
  const Scenario s = test::read(doc);
  const GenerateResult r = generate(s);
  ASSERT_TRUE(r.ok) << r.message;
  const auto recs = on_topic(r, "/in/catenary/4/transverse");
  ASSERT_FALSE(recs.empty());
  double max_abs = 0;
  for (const auto* rec : recs) {
    const auto b = decode_ok(rec->payload);
    EXPECT_DOUBLE_EQ(b.dt_s, 0.04);
    for (const auto& v : b.values) max_abs = std::max(max_abs, std::abs(*v));
  }
  EXPECT_GT(max_abs, 1.0);    // the grooves drive it: at least a few mm
  EXPECT_LT(max_abs, 350.0);  // and it stays a physical displacement
}

}  // namespace
}  // namespace catenary::synth
