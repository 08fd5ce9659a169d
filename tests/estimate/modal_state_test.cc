// The paper's diagnosis (section 4.2) out of the live estimators: catenary 4# at b4 = 0.86
// has f1 = 1.334 Hz on the 1.34 Hz 2nd harmonic of head sheave 4#, which carries 4.53 mm.
#include "catenary/estimate/modal_state.h"

#include <gtest/gtest.h>

#include "catenary/estimate/amplitude_spectrum.h"
#include "trip_pressures.h"

namespace catenary::estimate {
namespace {

// Empty conveyance at cruise (9.47 m/s), the low ropes of the fault case: b4 = 0.86 with the
// rest of the load on rope 1 (sum b = 4).
const std::vector<double> kImbalance{1.25, 0.95, 0.94, 0.86};
// Table 2: sheave 4#'s 2nd harmonic 4.53 mm (its deflection 7.75 mm, the rest in the other
// harmonics); the drum's 0.18 mm.
const std::vector<Harmonic> kSheave4{{1, 2.2, 0.5}, {2, 4.53, -0.7}, {3, 1.3, 1.9}};
const std::vector<Harmonic> kDrum{{1, 0.3, 0.1}, {2, 0.18, 2.2}};

struct Live {
  RotationTracker rotation = testing::paper_tracker();
  TensionEstimator tension{TensionOptions{std::vector<CylinderConfig>(4, {testing::kPaperAreaM2, 0}),
                                          2.0, 60, 0.1, 2.0}};
  std::vector<HarmonicEstimator> sheaves = std::vector<HarmonicEstimator>(4);
  HarmonicEstimator drum;
};

// 22 s of the paper's case at cruise; the sheaves other than 4# see only noise.
void feed_paper_case(Live& live, bool with_speed) {
  const auto profile = model::SpeedProfile::constant(testing::kPaperCruiseMPerS, 100);
  testing::feed(with_speed ? &live.rotation : nullptr, live.sheaves[3], profile, kSheave4, 22, 0.3, 11);
  for (std::size_t k = 0; k < 3; ++k) testing::feed(nullptr, live.sheaves[k], profile, {}, 22, 0.3, unsigned(k));
  testing::feed(nullptr, live.drum, profile, kDrum, 22, 0.3, 12);
  // Cruise pressures of the trip (its 15 .. 37 s), 50 Hz, 0.01 MPa noise.
  const auto p = testing::trip_pressures(kImbalance, 37, 50, 0.01, 13);
  for (std::size_t i = 0; i < p.t_s.size(); ++i) {
    if (p.t_s[i] < 15) continue;
    for (std::size_t k = 0; k < 4; ++k)
      live.tension.push_pressure(k, p.t_s[i] - 15, 0.0, std::span(&p.p_mpa[i][k], 1));
  }
}

void expect_paper_diagnosis(const ModalState& m) {
  ASSERT_TRUE(m.valid) << m.reason;
  ASSERT_EQ(m.catenaries.size(), 4u);
  const auto& fig9 = testing::paper_tables()["fig9_catenary4_natural_frequency"];
  const CatenaryModalState& c4 = m.catenaries[3];
  const ModeMatch& first = c4.modes[0];
  // The exact formula gives 1.352 Hz, 0.9 % above the paper's 1.334 (model.md): 2 %.
  EXPECT_NEAR(first.pair.natural_hz / double(fig9["f1_hz"][0]), 1.0, 0.02);
  EXPECT_EQ(first.pair.harmonic, 2);
  EXPECT_LT(std::abs(first.pair.relative_margin), 0.015);
  EXPECT_EQ(c4.modes[1].pair.harmonic, 4);  // f2 on the 4th harmonic
  EXPECT_EQ(c4.closest, 0u);
  ASSERT_TRUE(first.sheave_amplitude_mm);
  EXPECT_NEAR(*first.sheave_amplitude_mm / 4.53, 1.0, 0.02);
  ASSERT_TRUE(first.drum_amplitude_mm);
  EXPECT_NEAR(*first.drum_amplitude_mm, 0.18, 0.02);  // 4.5 sigma_CRB = 0.019 mm
  // Catenary 1# (b = 1.25) is well clear of any harmonic: its f1 ~ 1.63 Hz.
  EXPECT_GT(std::abs(m.catenaries[0].modes[0].pair.relative_margin), 0.1);
}

TEST(ModalState, PaperFaultCaseComesOutOfTheLiveEstimators) {
  Live live;
  feed_paper_case(live, true);
  const TensionEstimate t = live.tension.estimate();
  ASSERT_TRUE(t.valid) << t.reason;
  EXPECT_NEAR(t.imbalance[3], 0.86, 0.002);
  std::vector<HarmonicEstimate> sheaves;
  for (auto& s : live.sheaves) sheaves.push_back(s.estimate(live.rotation));
  const HarmonicEstimate drum = live.drum.estimate(live.rotation);
  const RotationState r = live.rotation.state();
  const ModalState m = modal_state(testing::paper_hoist(), t, r.speed_m_per_s, r.rotation_hz,
                                   r.source, sheaves, &drum);
  EXPECT_EQ(m.rotation_source, RotationSource::kSpeed);
  expect_paper_diagnosis(m);
}

// No speed stream: f_rot from sheave 4#'s spectrum, |c| = 2 pi R f_rot, same diagnosis,
// marked as coming from the spectrum.
TEST(ModalState, PaperFaultCaseWithoutSpeedUsesTheDeflectionSpectrum) {
  Live live;
  feed_paper_case(live, false);
  std::vector<double> e;
  for (const auto& s : live.sheaves[3].window().samples()) e.push_back(s.value);
  SpectrumAnalyzer analyzer;
  const auto spectrum = analyzer.amplitude(e, 1 / testing::kDeflectionRateHz, 4, nullptr);
  ASSERT_TRUE(spectrum);
  const SpectrumRotation rot = rotation_from_spectrum(*spectrum, {.min_hz = 0.1, .max_hz = 1.5});
  ASSERT_TRUE(rot.valid) << rot.reason;
  std::vector<HarmonicEstimate> sheaves;
  for (const auto& s : live.sheaves) sheaves.push_back(s.estimate_at_rotation_hz(rot.rotation_hz));
  const HarmonicEstimate drum = live.drum.estimate_at_rotation_hz(rot.rotation_hz);
  const double speed = 2 * std::numbers::pi * testing::kPaperRadiusM * rot.rotation_hz;
  const ModalState m = modal_state(testing::paper_hoist(), live.tension.estimate(), speed,
                                   rot.rotation_hz, RotationSource::kSpectrum, sheaves, &drum);
  EXPECT_EQ(m.rotation_source, RotationSource::kSpectrum);
  expect_paper_diagnosis(m);
}

TEST(ModalState, NoTensionOrNoRotationGivesAReason) {
  TensionEstimate none;
  none.reason = "no pressure yet";
  EXPECT_FALSE(modal_state(testing::paper_hoist(), none, 9.47, 0.67, RotationSource::kSpeed, {}, nullptr).valid);
  TensionEstimate t;
  t.valid = true;
  t.tension_n = {129.5e3, 129.5e3};
  const ModalState stopped = modal_state(testing::paper_hoist(), t, 0.0, 0.0, RotationSource::kSpeed, {}, nullptr);
  EXPECT_FALSE(stopped.valid);
  EXPECT_EQ(stopped.catenaries.size(), 2u);  // frequencies still there, no harmonics
  EXPECT_FALSE(stopped.reason.empty());
}

}  // namespace
}  // namespace catenary::estimate
