// catenary-web's parts without a server: the resonance map and the amplitude curve against
// physics and the paper, users and sessions, the live store, the `web` configuration section.
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../model/paper.h"
#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/tension.h"
#include "catenary/config/daemon_config.h"
#include "catenary/web/amplitude_curve.h"
#include "catenary/web/auth.h"
#include "catenary/web/live_store.h"
#include "catenary/web/page_views.h"
#include "catenary/web/resonance_view.h"
#include "catenary/web/web_config.h"

namespace catenary::web {
namespace {

using nlohmann::json;
const std::string kSource = CATENARY_SOURCE_DIR;

// A second hoist: 6 ropes, a longer span, a smaller wheel, lighter ropes. Its tail ropes
// balance the main ropes (n1 rho = n2 rho_w, as on the paper's hoist within 0.3 %), so the
// tension does not change along the trip.
model::HoistParameters other_hoist() {
  model::HoistParameters h = testing::paper_hoist();
  h.main_rope_count = 6;
  h.tail_rope_count = 3;
  h.tail_rope_density_kg_per_m = 10.2;
  h.catenary_length_m = 48.0;
  h.wheel_radius_m = 2.0;
  h.main_rope_density_kg_per_m = 5.1;
  h.hoisting_height_m = 820;
  return h;
}

// ---------- the resonance map ----------

// Fig. 9(b): f1 of catenary 4# at b = 0.86, 0.895, 1.0 is 1.334, 1.36, 1.47 Hz (empty, at
// cruise, mid-trip). The exact travelling-string formula puts f1 up to 0.9 % above the
// paper's values (docs/model.md), hence 1.5 %.
TEST(ResonanceView, FirstFrequencyFollowsThePapersFigure9b) {
  const auto h = testing::paper_hoist();
  const auto trip = testing::paper_trip();
  ResonanceInput in;
  in.hoist = h;
  in.mean_tension_n = model::mean_rope_tension_n(h, 0, 335, 0);
  in.speed_m_per_s = trip.cruise_speed_m_per_s;
  in.rotation_hz = model::rotation_frequency_hz(in.speed_m_per_s, h.wheel_radius_m);
  in.harmonic_orders = {2, 4};
  const auto& fig = testing::paper_tables()["fig9_catenary4_natural_frequency"];
  for (size_t i = 0; i < fig["b"].size(); ++i) {
    in.b_now = in.b_min = in.b_max = fig["b"][i].get<double>();
    const ResonanceView v = resonance_view(in);
    ASSERT_TRUE(v.valid);
    EXPECT_NEAR(v.f1_now_hz / fig["f1_hz"][i].get<double>(), 1.0, 0.015) << "b = " << in.b_now;
  }
  // The crossing f1 = 2 f_rot the page marks is the paper's b = 0.86: f ~ sqrt(b P_A) near
  // there, so the 1.5 % of f is 3 % of b.
  in.b_now = in.b_min = 0.8;
  in.b_max = 1.0;
  const ResonanceView v = resonance_view(in);
  bool found = false;
  for (const Crossing& c : v.crossings) {
    if (c.mode != 1 || c.order != 2) continue;
    found = true;
    EXPECT_NEAR(c.b, 0.86, 0.03 * 0.86);
  }
  EXPECT_TRUE(found);
}

// Exact properties of the travelling string on another hoist: f2 = 2 f1 for every b, a
// string at rest has f1 = sqrt(P/rho) / 2L, and at each marked crossing f_n(b) = m f_rot.
TEST(ResonanceView, CurvesAndCrossingsAreExactOnASecondHoist) {
  const auto h = other_hoist();
  ResonanceInput in;
  in.hoist = h;
  in.mean_tension_n = 61000;
  in.speed_m_per_s = 7.3;
  in.rotation_hz = model::rotation_frequency_hz(7.3, h.wheel_radius_m);
  in.harmonic_orders = {1, 2, 3, 2};
  in.b_now = 0.97;
  in.b_min = 0.93;
  in.b_max = 1.04;
  in.points = 41;
  const ResonanceView v = resonance_view(in);
  ASSERT_TRUE(v.valid);
  ASSERT_EQ(v.b.size(), 41u);
  EXPECT_LE(v.range.lo, 0.83 + 1e-12);  // the band widened by 0.1 on each side
  EXPECT_GE(v.range.hi, 1.14 - 1e-12);
  for (size_t i = 0; i < v.b.size(); ++i) EXPECT_NEAR(v.f2_hz[i], 2 * v.f1_hz[i], 1e-12 * v.f2_hz[i]);
  EXPECT_EQ(v.excitation.size(), 3u);  // orders 1, 2, 3 once each
  for (const Crossing& c : v.crossings) {
    const double f = model::exact_natural_frequency_hz(c.mode, c.b * in.mean_tension_n, in.speed_m_per_s,
                                                       h.main_rope_density_kg_per_m, h.catenary_length_m);
    EXPECT_NEAR(f, c.order * in.rotation_hz, 1e-9 * f);
    EXPECT_GE(c.b, v.range.lo);
    EXPECT_LE(c.b, v.range.hi);
  }
  in.speed_m_per_s = 0;
  const ResonanceView rest = resonance_view(in);
  EXPECT_NEAR(rest.f1_now_hz,
              std::sqrt(0.97 * in.mean_tension_n / h.main_rope_density_kg_per_m) / (2 * h.catenary_length_m), 1e-12);
}

// The range stays above the critical b (c^2 = b P_A / rho, f1 = 0) where the model ends.
TEST(ResonanceView, RangeStaysAboveTheCriticalImbalance) {
  auto h = other_hoist();
  ResonanceInput in;
  in.hoist = h;
  in.speed_m_per_s = 12;
  in.mean_tension_n = 1.1 * h.main_rope_density_kg_per_m * 144;  // critical b = 1/1.1 = 0.909
  in.b_now = in.b_min = 0.95;
  in.b_max = 1.0;
  const ResonanceView v = resonance_view(in);
  ASSERT_TRUE(v.valid);
  EXPECT_NEAR(v.range.lo, 1.02 / 1.1, 1e-12);
  for (double f : v.f1_hz) EXPECT_GT(f, 0);
  in.mean_tension_n = 0;
  EXPECT_FALSE(resonance_view(in).valid);
}

// ---------- the amplitude curve ----------

AmplitudeCurveInput short_trip_input(const model::HoistParameters& h) {
  AmplitudeCurveInput in;
  in.hoist = h;
  in.trip = testing::paper_trip();  // 670 m: about 58 s at cruise, where the resonance builds up
  // 4 modes and 2 ms keep the test fast; f1 and f2 (below 3 Hz) are resolved the same.
  in.settings.mode_count = 4;
  in.settings.time_step_s = 2e-3;
  return in;
}

// No groove excitation and a string at rest: y = 0 for all t (exact), at every b.
TEST(AmplitudeCurve, NoExcitationGivesZeroAmplitude) {
  AmplitudeCurveInput in = short_trip_input(testing::paper_hoist());
  in.b = {0.9, 1.0, 1.1};
  const AmplitudeCurve c = amplitude_curve(in);
  ASSERT_TRUE(c.ok) << c.message;
  ASSERT_EQ(c.points.size(), 3u);
  for (const auto& p : c.points) EXPECT_EQ(p.max_amplitude_mm, 0.0);
  EXPECT_EQ(c.runs, 3);
}

// With the 2nd sheave harmonic alone, the response over b peaks where f1 = 2 f_rot at cruise
// (the b that curve_b_values inserts), on the paper's hoist and on a second one. Both keep
// their tension along the trip (balanced tail ropes); on a hoist whose tension drifts the
// resonance moves through a range of b during the trip and the peak with it.
TEST(AmplitudeCurve, PeaksWhereFirstFrequencyMeetsTheHarmonic) {
  for (const auto& h : {testing::paper_hoist(), other_hoist()}) {
    AmplitudeCurveInput in = short_trip_input(h);
    in.sheave = {{2, 2e-3, 0.0}};
    const double p_a = model::cruise_mean_tension_n(in.hoist, in.trip, 0);
    const double f_rot = model::rotation_frequency_hz(in.trip.cruise_speed_m_per_s, h.wheel_radius_m);
    const double b_res = tension_for_frequency_n(1, 2 * f_rot, in.trip.cruise_speed_m_per_s,
                                                 h.main_rope_density_kg_per_m, h.catenary_length_m) / p_a;
    ASSERT_GT(b_res, 0.5);
    ASSERT_LT(b_res, 1.5);
    in.b = curve_b_values(in, b_res - 0.1, b_res + 0.14, 7);  // b_res between two even points
    ASSERT_EQ(in.b.size(), 8u);  // 7 even points and the resonant one
    const AmplitudeCurve c = amplitude_curve(in);
    ASSERT_TRUE(c.ok) << c.message;
    const AmplitudePoint* top = &c.points.front();
    for (const auto& p : c.points) if (p.max_amplitude_mm > top->max_amplitude_mm) top = &p;
    EXPECT_NEAR(top->b, b_res, 1e-9) << "L = " << h.catenary_length_m;
    EXPECT_NEAR(top->f1_hz, 2 * f_rot, 1e-9);
    // Off resonance the response is a fraction of the peak (undamped, 0.1 away in b).
    EXPECT_LT(c.points.front().max_amplitude_mm, 0.5 * top->max_amplitude_mm);
  }
}

// ---------- users and sessions ----------

TEST(Auth, HashesVerifyAndWrongPasswordsDoNot) {
  std::string error;
  const auto hash = hash_password("correct horse", &error);
  ASSERT_TRUE(hash) << error;
  EXPECT_EQ(hash->rfind("$y$", 0), 0u);
  EXPECT_EQ(check_password_hash(*hash), "");
  EXPECT_TRUE(verify_password(*hash, "correct horse"));
  EXPECT_FALSE(verify_password(*hash, "correct horsE"));
  EXPECT_FALSE(verify_password(*hash, ""));
  const auto again = hash_password("correct horse", &error);
  EXPECT_NE(*again, *hash);  // a fresh salt each time
}

TEST(Auth, LegacyAndMalformedHashesAreRefused) {
  EXPECT_NE(check_password_hash("abJnggxhB/yWI"), "");                       // DES
  EXPECT_NE(check_password_hash("$1$saltsalt$qjXMvbEw8oaL.CzflDugX/"), "");  // MD5-crypt
  EXPECT_NE(check_password_hash(""), "");
  EXPECT_NE(check_password_hash("$zz$nothing"), "");
  EXPECT_FALSE(verify_password("$1$saltsalt$qjXMvbEw8oaL.CzflDugX/", "x"));
}

TEST(Auth, UsersFileProblemsNameTheLine) {
  std::string error;
  const std::string good = *hash_password("pw", &error);
  const auto ok = UserTable::parse("# operators\n\nanna:" + good + "\r\nbo.b-2:" + good + "\n", "users", &error);
  ASSERT_TRUE(ok) << error;
  EXPECT_EQ(ok->size(), 2u);
  EXPECT_TRUE(ok->verify("anna", "pw"));
  EXPECT_FALSE(ok->verify("anna", "wrong"));
  EXPECT_FALSE(ok->verify("nobody", "pw"));
  const auto bad = UserTable::parse("anna:" + good + "\nno colon here\nbad name!:" + good +
                                        "\ncarl:$1$saltsalt$qjXMvbEw8oaL.CzflDugX/\nanna:" + good + "\n",
                                    "users", &error);
  EXPECT_FALSE(bad);
  EXPECT_NE(error.find("users:2: expected \"name:hash\""), std::string::npos) << error;
  EXPECT_NE(error.find("users:3: user name \"bad name!\""), std::string::npos) << error;
  EXPECT_NE(error.find("users:4: user \"carl\": a legacy hashing method"), std::string::npos) << error;
  EXPECT_NE(error.find("users:5: user \"anna\" is listed twice"), std::string::npos) << error;
}

TEST(Auth, SessionsLastTheirLifetimeAndNoLonger) {
  SessionTable table(3600, 3);
  const Session s = table.create("anna", 1000);
  EXPECT_EQ(s.id.size(), 64u);
  EXPECT_EQ(s.csrf_token.size(), 64u);
  EXPECT_NE(s.id, s.csrf_token);
  ASSERT_TRUE(table.find(s.id, 1000 + 3599.9));
  EXPECT_EQ(table.find(s.id, 1000 + 3599.9)->user, "anna");
  EXPECT_FALSE(table.find(s.id, 1000 + 3600));
  EXPECT_FALSE(table.find(s.id, 1000));  // removed once expired
  EXPECT_FALSE(table.find("", 1000));
  // At most 3: the one expiring first goes.
  const Session a = table.create("a", 2000), b = table.create("b", 2001), c = table.create("c", 2002);
  const Session d = table.create("d", 2003);
  EXPECT_FALSE(table.find(a.id, 2004));
  EXPECT_TRUE(table.find(b.id, 2004) && table.find(c.id, 2004) && table.find(d.id, 2004));
  std::set<std::string> tokens;
  for (int i = 0; i < 100; ++i) tokens.insert(random_token());
  EXPECT_EQ(tokens.size(), 100u);
  EXPECT_TRUE(same_secret("abc", "abc"));
  EXPECT_FALSE(same_secret("abc", "abd"));
  EXPECT_FALSE(same_secret("abc", "ab"));
}

// ---------- the live store ----------

TEST(LiveStore, KeepsWhatThePageUsesAndTrimsHistory) {
  LiveStore store("p/q", 10);
  store.on_message("p/q/sensor/sheave-1/deflection", R"({"t0":1,"dt":0.002,"v":[1]})", 1);
  store.on_message("other/alarm/x/y", R"({"state":"normal"})", 1);
  store.on_message("p/q/alarm/collision/catenary-3-4", "not json", 1);
  EXPECT_EQ(store.counters().ignored, 2u);
  EXPECT_EQ(store.counters().bad_json, 1u);
  EXPECT_EQ(store.sequence(), 0u);
  for (int i = 0; i <= 20; ++i) {
    json t = {{"t", 100.0 + i}, {"valid", true}, {"mean_tension_n", 50000},
              {"ropes", {{{"rope", 1}, {"imbalance", 1.0 + 0.001 * i}}, {{"rope", 2}, {"imbalance", 0.9}}}}};
    store.on_message("p/q/estimate/tension", t.dump(), 100.0 + i);
  }
  const auto b1 = store.series("b/rope-1");
  ASSERT_EQ(b1.size(), 11u);  // t = 110..120: 10 s back from the newest
  EXPECT_EQ(b1.front().t_s, 110.0);
  EXPECT_NEAR(b1.back().value, 1.02, 1e-12);
  // A replay starting again (older t) starts the series again.
  store.on_message("p/q/estimate/tension",
                   json({{"t", 50.0}, {"valid", true}, {"ropes", {{{"rope", 1}, {"imbalance", 0.8}}}}}).dump(), 121);
  EXPECT_EQ(store.series("b/rope-1").size(), 1u);
  const std::uint64_t seq = store.sequence();
  store.on_message("p/q/alarm/collision/catenary-3-4", R"({"state":"unack_active","active":true})", 122);
  const json changed = store.latest(seq);
  ASSERT_EQ(changed.size(), 1u);
  EXPECT_TRUE(changed.contains("alarm/collision/catenary-3-4"));
  EXPECT_EQ(store.alarms().size(), 1u);
  store.on_message("p/q/alarm/collision/catenary-3-4", "", 123);  // retained message cleared
  EXPECT_TRUE(store.alarms().empty());
}

TEST(LiveStore, ModalEstimatesArePairedWithTheTensionTheyCameFrom) {
  LiveStore store("p", 600);
  store.on_message("p/estimate/tension", R"({"t":1,"valid":true,"mean_tension_n":1000})", 1);
  store.on_message("p/estimate/modal/catenary-1", R"({"t":1,"valid":true})", 1);
  store.on_message("p/estimate/tension", R"({"t":2,"valid":true,"mean_tension_n":2000})", 2);
  ASSERT_TRUE(store.tension_paired_with("estimate/modal/catenary-1"));
  EXPECT_EQ((*store.tension_paired_with("estimate/modal/catenary-1"))["mean_tension_n"], 1000);
  EXPECT_EQ((*store.get("estimate/tension"))["mean_tension_n"], 2000);
}

TEST(LiveStore, WaitsForTheReplyToItsOwnCommand) {
  LiveStore store("p", 600);
  store.on_message("p/event/command", R"({"command":"alarm/ack","alarm":"a/b","ok":false,"reason":"old"})", 1);
  const std::uint64_t after = store.event_count();
  std::thread daemon([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    store.on_message("p/event/command", R"({"command":"alarm/ack","alarm":"other/x","ok":true})", 2);
    store.on_message("p/event/command", R"({"command":"alarm/ack","alarm":"a/b","ok":true,"by":"anna"})", 2);
  });
  const auto reply = store.wait_command_reply("alarm/ack", "a/b", after, std::chrono::seconds(5));
  daemon.join();
  ASSERT_TRUE(reply);
  EXPECT_EQ((*reply)["by"], "anna");
  EXPECT_FALSE(store.wait_command_reply("alarm/shelve", "a/b", after, std::chrono::milliseconds(20)));
}

// ---------- configuration ----------

json paper_config() {
  json c = json::parse(std::ifstream(kSource + "/config/catenaryd.json"));
  c["hoist_file"] = kSource + "/config/hoists/yaoqiao.json";
  return c;
}

TEST(WebConfig, CatenarydAcceptsTheWebSection) {
  json c = paper_config();
  c["web"] = {{"port", 9001}, {"anything", "is catenary-web's business"}};
  catenary::json::Problems problems;
  EXPECT_TRUE(config::read_daemon_config(c, kSource + "/config", problems)) << problems.text();
}

TEST(WebConfig, DefaultsAndValues) {
  catenary::json::Problems problems;
  const auto d = config::read_daemon_config(paper_config(), kSource + "/config", problems);
  ASSERT_TRUE(d) << problems.text();
  const auto none = read_web_options(nullptr, "/etc/catenaryd", d->monitor.hoist, problems);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->listen_address, "127.0.0.1");
  EXPECT_EQ(none->client_id, "catenary-web-yaoqiao-main");
  EXPECT_TRUE(none->users_file.empty());
  const json section = {{"port", 9001}, {"users_file", "web-users"}, {"session_lifetime_s", 600},
                        {"broker", {{"username", "web"}, {"password_file", "web-mqtt"}}}};
  const auto o = read_web_options(&section, "/etc/catenaryd", d->monitor.hoist, problems);
  ASSERT_TRUE(o) << problems.text();
  EXPECT_EQ(o->port, 9001);
  EXPECT_EQ(o->users_file, "/etc/catenaryd/web-users");
  EXPECT_EQ(o->broker_password_file, "/etc/catenaryd/web-mqtt");
  EXPECT_TRUE(o->broker_override);
}

TEST(WebConfig, ProblemsAreNamedByKeyPath) {
  catenary::json::Problems problems;
  const auto d = config::read_daemon_config(paper_config(), kSource + "/config", problems);
  ASSERT_TRUE(d);
  const json section = {{"port", 0}, {"push_interval_s", 5}, {"listen_adress", "0.0.0.0"},
                        {"broker", {{"password_file", "x"}}}, {"session_lifetime_s", "8h"}};
  EXPECT_FALSE(read_web_options(&section, "/", d->monitor.hoist, problems));
  const std::string text = problems.text("catenaryd.json");
  for (const char* what : {"catenaryd.json: /web/port:", "/web/push_interval_s:", "/web/listen_adress:",
                           "/web/broker/password_file: a password needs \"username\"", "/web/session_lifetime_s:"})
    EXPECT_NE(text.find(what), std::string::npos) << what << "\n" << text;
  const json not_object = 7;
  catenary::json::Problems p2;
  EXPECT_FALSE(read_web_options(&not_object, "/", d->monitor.hoist, p2));
  EXPECT_NE(p2.text().find("/web"), std::string::npos) << p2.text();
}

}  // namespace
}  // namespace catenary::web
