// The estimate payloads are written as text directly (detail::JsonWriter), not built as an
// nlohmann::json and dumped. What they write must be what the library would: each payload is
// checked against the library's dump of its own parse (members sorted, numbers in the
// library's digits, strings escaped alike), and its fields against the values given.
#include "catenary/wire/estimate_payloads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <nlohmann/json.hpp>

#include "catenary/wire/detail/json_writer.h"

namespace catenary::wire {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string library_text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

// The text is the library's own text of the value it holds.
json canonical(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << text;
  EXPECT_EQ(text, library_text(j));
  return j;
}

TEST(JsonWriter, NumbersAreTheLibrarysDigits) {
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 0.1, 1e-4, 1.5e-5, 123456789.0, 1e15, 1e16, 1e21, 1e-300,
                                4.9e-324, std::numeric_limits<double>::max(), 1765650000.105144, 9.47, 60.0,
                                2.0 / 3.0, -273.15};
  std::mt19937_64 random(12);
  for (int i = 0; i < 2000; ++i) {
    std::uint64_t bits = random();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
    values.push_back(std::ldexp(double(random() % 1000000), int(random() % 80) - 60));
  }
  for (double v : values) {
    detail::JsonWriter w;
    w.number(v);
    EXPECT_EQ(w.take(), library_text(json(v))) << v;
  }
  for (double v : {kNaN, std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    detail::JsonWriter w;
    w.number(v);
    EXPECT_EQ(w.take(), "null");
  }
}

TEST(JsonWriter, NestingAndStringsAreTheLibrarysText) {
  detail::JsonWriter w;
  w.object();
  w.key("a").array().integer(-3).count(18446744073709551615ULL).boolean(true).null().string("").end();
  w.key("b").object().end();
  w.key("c").array().end();
  w.key("d").string("quote \" backslash \\ tab \t nul \x01 caf\xc3\xa9 bad \xff");
  w.key("e").array().object().key("x").number(1.0).end().object().key("y").number(kNaN).end().end();
  w.end();
  const json j = canonical(w.take());
  EXPECT_EQ(j["a"].size(), 5u);
  EXPECT_EQ(j["a"][1], 18446744073709551615ULL);
  EXPECT_TRUE(j["e"][1]["y"].is_null());
}

TEST(EstimatePayloads, AreTheLibrarysOwnTextOfTheirValues) {
  // Valid, with values.
  estimate::HarmonicEstimate h;
  h.valid = true;
  h.angle_source = estimate::RotationSource::kSpeed;
  h.sample_count = 10000;
  h.turns = 12.5;
  h.rotation_hz = 0.67;
  h.residual_rms_mm = 0.012;
  h.harmonics = {{1, 0.5, 0.1}, {2, 4.53, -3.0}};
  h.deflection = {true, "", 4.6, 10000};
  const std::string groove_text = groove_json(h, 1765650000.5, 5.0);
  // Counts and orders as integers, measures as doubles (the library writes 5.0, not 5): the
  // parse below would read either as the same number.
  for (const char* piece : {"\"samples\":10000,", "\"n\":2,", "\"limit_mm\":5.0,", "\"turns\":12.5,"})
    EXPECT_NE(groove_text.find(piece), std::string::npos) << piece << " in " << groove_text;
  json g = canonical(groove_text);
  EXPECT_EQ(g["harmonics"][1]["n"], 2);
  EXPECT_DOUBLE_EQ(g["harmonics"][1]["amplitude_mm"].get<double>(), 4.53);
  EXPECT_DOUBLE_EQ(g["harmonics"][1]["phase_deg"].get<double>(), -3.0 * 180 / M_PI);
  EXPECT_EQ(g["samples"], 10000);
  EXPECT_EQ(g["deflection_amplitude_mm"], 4.6);
  EXPECT_EQ(g["limit_mm"], 5.0);
  EXPECT_EQ(g["valid"], true);
  // Not valid: NaN and no deflection are null, a reason that is not UTF-8 is replaced.
  estimate::HarmonicEstimate bad;
  bad.reason = "fewer than 64 samples \xff \"x\"";
  bad.rotation_hz = kNaN;
  g = canonical(groove_json(bad, 1765650000.5, 5.0));
  EXPECT_TRUE(g["rotation_hz"].is_null());
  EXPECT_TRUE(g["deflection_amplitude_mm"].is_null());
  EXPECT_TRUE(g["harmonics"].empty());

  estimate::TensionEstimate t;
  t.valid = true;
  t.tension_n = {1.0e5, 0.9e5, 1.1e5};
  t.imbalance = {1.0, 0.9, 1.1};
  t.imbalance_min = {0.98, 0.88, 1.08};
  t.imbalance_max = {1.02, 0.92, kNaN};
  estimate::LoadStateEstimate load;
  estimate::EqualisationEstimate eq;
  eq.cylinders.resize(2);
  eq.cylinders[1].decidable = true;
  eq.cylinders[1].stopped_equalising = true;
  const std::string tension_text = tension_json(t, load, eq);
  for (const char* piece : {"\"rope\":3,", "\"cylinder\":2,", "\"tension_n\":100000.0}"})
    EXPECT_NE(tension_text.find(piece), std::string::npos) << piece << " in " << tension_text;
  json ten = canonical(tension_text);
  ASSERT_EQ(ten["ropes"].size(), 3u);
  EXPECT_EQ(ten["ropes"][2]["rope"], 3);
  EXPECT_TRUE(ten["ropes"][2]["imbalance_max"].is_null());
  EXPECT_EQ(ten["ropes"][1]["tension_n"], 0.9e5);
  EXPECT_TRUE(ten["load"].is_null());
  EXPECT_EQ(ten["cylinders"][1]["cylinder"], 2);
  EXPECT_EQ(ten["cylinders"][1]["stopped_equalising"], true);
  load.valid = true;
  load.load = model::Load::kFull;
  EXPECT_EQ(canonical(tension_json(t, load, eq))["load"], "full");

  estimate::RotationState r;
  r.speed_m_per_s = 9.47;
  r.reason = "line\nbreak";
  OperatingStateView view{"cruising", "speed", "", nullptr};
  json rot = canonical(rotation_json(r, true, view));
  EXPECT_TRUE(rot["fallback"].is_null());
  EXPECT_TRUE(rot["degraded"].is_null());
  EXPECT_EQ(rot["state"], "cruising");
  EXPECT_EQ(rot["reason"], "line\nbreak");
  estimate::FallbackEstimate f;
  f.valid = false;
  f.reason = "no tension yet";
  view.degraded = "no speed stream";
  view.fallback = &f;
  rot = canonical(rotation_json(r, false, view));
  EXPECT_EQ(rot["fallback"]["reason"], "no tension yet");
  EXPECT_TRUE(rot["fallback"]["state"].is_null());
  EXPECT_TRUE(rot["fallback"]["speed_m_per_s"].is_null());
  EXPECT_EQ(rot["degraded"], "no speed stream");

  estimate::Trip trip;
  trip.cruise_start_t_s = 10.0;
  trip.degraded = "speed gap";
  json tr = canonical(trip_json(trip, std::nullopt));
  EXPECT_EQ(tr["cruise_start_t"], 10.0);
  EXPECT_TRUE(tr["cruise_end_t"].is_null());
  EXPECT_TRUE(tr["direction"].is_null());
  EXPECT_TRUE(tr["load"].is_null());
  EXPECT_EQ(tr["degraded"], "speed gap");
  trip.direction = model::TripDirection::kAscending;
  EXPECT_EQ(canonical(trip_json(trip, model::Load::kEmpty))["load"], "empty");

  json tv = canonical(transverse_json(1.5, false, 3.0, 20));
  EXPECT_TRUE(tv["amplitude_mm"].is_null());
  EXPECT_EQ(canonical(transverse_json(1.5, true, 3.0, 20))["amplitude_mm"], 3.0);

  estimate::ModalState modal;
  modal.valid = true;
  estimate::CatenaryModalState cat;
  cat.tension_n = 1e5;
  cat.natural_hz = {1.33, 2.66, kNaN};
  estimate::ModeMatch m;
  m.pair.mode = 1;
  m.pair.harmonic = 2;
  m.pair.natural_hz = 1.33;
  m.pair.relative_margin = -0.004;
  m.sheave_amplitude_mm = 4.53;
  cat.modes = {m};
  const std::string modal_text = modal_json(modal, cat, 2.0);
  for (const char* piece : {"\"harmonic\":2,", "\"mode\":1,", "\"t\":2.0,"})
    EXPECT_NE(modal_text.find(piece), std::string::npos) << piece << " in " << modal_text;
  json mo = canonical(modal_text);
  EXPECT_TRUE(mo["f_hz"][2].is_null());
  EXPECT_EQ(mo["modes"][0]["harmonic"], 2);
  EXPECT_DOUBLE_EQ(mo["modes"][0]["margin_pct"].get<double>(), -0.4);
  EXPECT_TRUE(mo["modes"][0]["drum_amplitude_mm"].is_null());

  ingest::IngestCounters c;
  c.messages = 7;
  // Every rejection counted: the object's members come sorted whatever the enum's order.
  for (size_t i = 0; i < ingest::kRejectionCount; ++i) c.rejected[i] = i + 1;
  const std::string health_text = health_json(c, {{"sheave-1-deflection", "stale"}}, 3.0, 4, 5, {2, "sheave 1: off rate"});
  for (const char* piece : {"\"messages\":7,", "\"predictions_applied\":4,", "\"t\":3.0,"})
    EXPECT_NE(health_text.find(piece), std::string::npos) << piece << " in " << health_text;
  json he = canonical(health_text);
  EXPECT_EQ(he["rejected"].size(), ingest::kRejectionCount);
  EXPECT_EQ(he["problems"][0]["problem"], "stale");
  EXPECT_EQ(he["last_refusal"], "sheave 1: off rate");
  EXPECT_EQ(he["refused_samples"], 2);
}

}  // namespace
}  // namespace catenary::wire
