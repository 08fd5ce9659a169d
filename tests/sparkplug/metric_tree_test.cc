#include "catenary/sparkplug/metric_tree.h"

#include <gtest/gtest.h>

#include <set>

#include "catenary/wire/alarm_payloads.h"
#include "catenary/wire/topics.h"

namespace catenary::sparkplug {
namespace {

using nlohmann::json;

// The paper's hoist: 4 ropes, 5 harmonics, the drum; a second one: 6 ropes, 3 harmonics, no
// drum channel.
CatalogueSpec paper_spec() {
  CatalogueSpec s;
  s.rope_count = 4;
  s.harmonic_count = 5;
  s.alarms = {{alarm::collision_id(3), "%"}, {alarm::imbalance_id(2), "%"}, {alarm::sensor_id("winder-speed"), ""}};
  return s;
}
CatalogueSpec other_spec() {
  CatalogueSpec s;
  s.rope_count = 6;
  s.harmonic_count = 3;
  s.drum = false;
  s.alarms = {{alarm::resonance_id(6), "%"}};
  return s;
}

const MetricUpdate* find(const Catalogue& c, const MapResult& r, const std::string& name) {
  const auto i = c.index(name);
  if (!i) return nullptr;
  const MetricUpdate* last = nullptr;
  for (const auto& u : r.updates)
    if (u.index == *i) last = &u;
  return last;
}

double number_of(const Catalogue& c, const MapResult& r, const std::string& name) {
  const MetricUpdate* u = find(c, r, name);
  EXPECT_NE(u, nullptr) << name;
  if (!u) return std::nan("");
  const auto* d = std::get_if<double>(&u->value);
  EXPECT_NE(d, nullptr) << name << " is not a Double";
  return d ? *d : std::nan("");
}

wire::OutMessage message(wire::Kind kind, std::string path, const json& payload) {
  return {kind, std::move(path), payload.dump(), std::nullopt};
}

TEST(Catalogue, EveryMetricOfTheHoistIsThereWithAUniqueAliasFromTheConfigurationAlone) {
  for (const CatalogueSpec& spec : {paper_spec(), other_spec()}) {
    const Catalogue c = Catalogue::build(spec);
    const size_t grooves = size_t(spec.rope_count + (spec.drum ? 1 : 0));
    // 3 winder + 4 per rope + 3 per catenary + 2 per harmonic and groove + 10 per alarm + reply.
    EXPECT_EQ(c.size(), 3 + 7 * size_t(spec.rope_count) + 2 * grooves * size_t(spec.harmonic_count) +
                            10 * spec.alarms.size() + 1);
    std::set<std::string> names;
    for (size_t i = 0; i < c.size(); ++i) {
      EXPECT_EQ(c.metrics()[i].alias, i + 1);
      EXPECT_EQ(c.index_of_alias(i + 1), i);
      EXPECT_TRUE(names.insert(c.metrics()[i].name).second) << c.metrics()[i].name;
    }
  }
  const Catalogue c = Catalogue::build(other_spec());
  EXPECT_TRUE(c.index("rope/6/imbalance_max"));
  EXPECT_TRUE(c.index("sheave/6/harmonic/3/phase_deg"));
  EXPECT_FALSE(c.index("sheave/6/harmonic/4/phase_deg"));
  EXPECT_FALSE(c.index("drum/harmonic/1/amplitude_mm"));
  EXPECT_FALSE(c.index("rope/7/tension_n"));
  const auto& value = c.metrics()[*c.index("alarm/resonance/catenary-6/value")];
  EXPECT_EQ(value.unit, "%");
  EXPECT_EQ(c.metrics()[*c.index("alarm/resonance/catenary-6/event_id")].datatype, DataType::kUInt64);
  EXPECT_TRUE(c.metrics()[*c.index("alarm/resonance/catenary-6/shelve_s")].writable);
  EXPECT_FALSE(c.metrics()[*c.index("alarm/resonance/catenary-6/active")].writable);
  EXPECT_EQ(c.metrics()[*c.index("rope/1/tension_n")].unit, "N");
  EXPECT_FALSE(c.index_of_alias(0));
  EXPECT_FALSE(c.index_of_alias(c.size() + 1));
}

TEST(Catalogue, TheSpecComesFromTheAlarmRulesOfTheConfiguration) {
  alarm::AlarmRule deflection;
  deflection.id = alarm::sheave_deflection_id(5);
  deflection.unit = "mm";
  const std::vector<alarm::AlarmRule> rules = {deflection, alarm::boolean_rule(alarm::model_id(), alarm::Severity::kWarning, "")};
  const CatalogueSpec s = catalogue_spec(5, 4, false, rules, 0.2);
  EXPECT_EQ(s.rope_count, 5);
  EXPECT_EQ(s.harmonic_count, 4);
  EXPECT_FALSE(s.drum);
  EXPECT_EQ(s.resonance_min_excitation_mm, 0.2);
  ASSERT_EQ(s.alarms.size(), 2u);
  const Catalogue c = Catalogue::build(s);
  EXPECT_EQ(c.metrics()[*c.index("alarm/deflection/sheave-5/value")].unit, "mm");
  EXPECT_TRUE(c.index("alarm/model/prediction/ack"));
}

TEST(MetricMapper, TensionEstimatesGiveEachRopesTensionAndImbalanceBand) {
  const Catalogue c = Catalogue::build(other_spec());
  json ropes = json::array();
  for (int k = 1; k <= 6; ++k)
    ropes.push_back({{"rope", k}, {"tension_n", 100000.0 + k}, {"imbalance", 1.0 + 0.01 * k},
                     {"imbalance_min", 0.9}, {"imbalance_max", 1.1 + 0.01 * k}});
  const auto r = map_message(c, message(wire::Kind::kEstimate, "estimate/tension",
                                        {{"t", 1765650000.25}, {"valid", true}, {"ropes", ropes}}), 1.0);
  EXPECT_EQ(r.problem, "");
  EXPECT_EQ(r.updates.size(), 24u);
  EXPECT_EQ(number_of(c, r, "rope/6/tension_n"), 100006.0);
  EXPECT_EQ(number_of(c, r, "rope/6/imbalance"), 1.06);
  EXPECT_EQ(number_of(c, r, "rope/6/imbalance_max"), 1.1 + 0.06);
  EXPECT_EQ(find(c, r, "rope/1/imbalance_min")->timestamp_ms, 1765650000250u);
}

TEST(MetricMapper, AnInvalidEstimateMakesItsMetricsNull) {
  const Catalogue c = Catalogue::build(paper_spec());
  const json ropes = json::array({{{"rope", 1}, {"tension_n", 5.0}, {"imbalance", 1.0},
                                   {"imbalance_min", 1.0}, {"imbalance_max", 1.0}}});
  const auto r = map_message(c, message(wire::Kind::kEstimate, "estimate/tension",
                                        {{"t", 1765650000.0}, {"valid", false}, {"ropes", ropes}}), 1.0);
  ASSERT_NE(find(c, r, "rope/1/tension_n"), nullptr);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(find(c, r, "rope/1/tension_n")->value));
  const auto rot = map_message(c, message(wire::Kind::kEstimate, "estimate/rotation",
                                          {{"t", 1.0}, {"valid", false}, {"state", "unknown"},
                                           {"speed_m_per_s", 0.0}, {"rotation_hz", nullptr}}), 2.0);
  EXPECT_EQ(std::get<std::string>(find(c, rot, "winder/operating_state")->value), "unknown");
  EXPECT_TRUE(std::holds_alternative<std::monostate>(find(c, rot, "winder/speed_m_per_s")->value));
}

TEST(MetricMapper, GrooveHarmonicsMapPerSheaveAndDrumOrder) {
  const Catalogue c = Catalogue::build(paper_spec());
  json h = json::array();
  for (int n = 1; n <= 5; ++n) h.push_back({{"n", n}, {"amplitude_mm", 0.1 * n}, {"phase_deg", -10.0 * n}});
  const auto r = map_message(c, message(wire::Kind::kEstimate, "estimate/groove/sheave-3",
                                        {{"t", 10.0}, {"valid", true}, {"harmonics", h}}), 1.0);
  EXPECT_EQ(r.updates.size(), 10u);
  EXPECT_EQ(number_of(c, r, "sheave/3/harmonic/2/amplitude_mm"), 0.2);
  EXPECT_EQ(number_of(c, r, "sheave/3/harmonic/5/phase_deg"), -50.0);
  const auto d = map_message(c, message(wire::Kind::kEstimate, "estimate/groove/drum",
                                        {{"t", 10.0}, {"valid", true}, {"harmonics", h}}), 1.0);
  EXPECT_EQ(number_of(c, d, "drum/harmonic/1/amplitude_mm"), 0.1);
  // Invalid: every order is null, none is left with an old value.
  const auto bad = map_message(c, message(wire::Kind::kEstimate, "estimate/groove/sheave-1",
                                          {{"t", 10.0}, {"valid", false}, {"harmonics", json::array()}}), 1.0);
  EXPECT_EQ(bad.updates.size(), 10u);
  for (const auto& u : bad.updates) EXPECT_TRUE(std::holds_alternative<std::monostate>(u.value));
}

TEST(MetricMapper, ModalEstimatesGiveTheFirstFrequencyAndTheAlarmsMargin) {
  const Catalogue c = Catalogue::build(paper_spec());
  // Mode 2 has the smallest |margin| but nothing excites it: the margin is mode 1's.
  const json modes = json::array({
      {{"mode", 1}, {"f_hz", 3.1}, {"margin_pct", -4.5}, {"sheave_amplitude_mm", 0.8}, {"drum_amplitude_mm", nullptr}},
      {{"mode", 2}, {"f_hz", 6.2}, {"margin_pct", 0.5}, {"sheave_amplitude_mm", 0.01}, {"drum_amplitude_mm", 0.02}},
      {{"mode", 3}, {"f_hz", 9.3}, {"margin_pct", 7.0}, {"sheave_amplitude_mm", nullptr}, {"drum_amplitude_mm", 0.3}},
  });
  const auto r = map_message(c, message(wire::Kind::kEstimate, "estimate/modal/catenary-4",
                                        {{"t", 5.0}, {"valid", true}, {"f_hz", {3.1, 6.2, 9.3}}, {"modes", modes}}), 1.0);
  EXPECT_EQ(number_of(c, r, "catenary/4/f1_hz"), 3.1);
  EXPECT_EQ(number_of(c, r, "catenary/4/resonance_margin_pct"), 4.5);
  const auto p = map_message(c, message(wire::Kind::kPrediction, "prediction/catenary-2",
                                        {{"t", 6.0}, {"ok", true}, {"max_amplitude_mm", 187.5}}), 1.0);
  EXPECT_EQ(number_of(c, p, "catenary/2/predicted_max_mm"), 187.5);
  EXPECT_TRUE(map_message(c, message(wire::Kind::kPrediction, "prediction/collision/catenary-1-2",
                                     {{"t", 6.0}, {"sum_mm", 3.0}}), 1.0).updates.empty());
}

// The retained state exactly as the alarm adapter writes it (wire::state_payload).
TEST(MetricMapper, AnAlarmStateGivesItsSevenMetrics) {
  const Catalogue c = Catalogue::build(paper_spec());
  alarm::AlarmState s;
  s.id = alarm::collision_id(3);
  s.active = true;
  s.acked = false;
  s.severity = alarm::Severity::kAlarm;
  s.isa = alarm::IsaState::kUnackActive;
  s.value = 105.0;
  s.updated_s = 1765650100.5;
  s.last_event_id = 41;
  const wire::OutMessage m{wire::Kind::kAlarmState, wire::alarm_state_path(s.id), wire::state_payload(s), std::nullopt};
  const auto r = map_message(c, m, 1.0);
  EXPECT_EQ(r.problem, "");
  const std::string base = "alarm/collision/catenary-3-4/";
  EXPECT_EQ(std::get<bool>(find(c, r, base + "active")->value), true);
  EXPECT_EQ(std::get<bool>(find(c, r, base + "acked")->value), false);
  EXPECT_EQ(std::get<bool>(find(c, r, base + "shelved")->value), false);
  EXPECT_EQ(std::get<std::string>(find(c, r, base + "severity")->value), "alarm");
  EXPECT_EQ(std::get<std::string>(find(c, r, base + "state")->value), "unack_active");
  EXPECT_EQ(number_of(c, r, base + "value"), 105.0);
  EXPECT_EQ(std::get<std::uint64_t>(find(c, r, base + "event_id")->value), 41u);
  EXPECT_EQ(find(c, r, base + "active")->timestamp_ms, 1765650100500u);
  EXPECT_EQ(r.updates.size(), 7u);
  // An empty retained payload clears it.
  const auto cleared = map_message(c, {wire::Kind::kAlarmState, m.path, "", std::nullopt}, 2.0);
  EXPECT_EQ(cleared.updates.size(), 7u);
  for (const auto& u : cleared.updates) EXPECT_TRUE(std::holds_alternative<std::monostate>(u.value));
}

TEST(MetricMapper, BadMessagesAreNamedAndMapToNothing) {
  const Catalogue c = Catalogue::build(paper_spec());
  const auto unknown = map_message(c, {wire::Kind::kAlarmState, "alarm/amplitude/catenary-1", "{}", std::nullopt}, 1.0);
  EXPECT_EQ(unknown.problem, "alarm amplitude/catenary-1 is not in the catalogue of the birth (a configuration without it?)");
  EXPECT_TRUE(unknown.updates.empty());
  const auto bad = map_message(c, {wire::Kind::kEstimate, "estimate/tension", "{\"t\":", std::nullopt}, 1.0);
  EXPECT_EQ(bad.problem, "estimate on \"estimate/tension\": payload is not a JSON object");
  const auto path = map_message(c, {wire::Kind::kAlarmState, "alarms/x", "{}", std::nullopt}, 1.0);
  EXPECT_NE(path.problem.find("alarm state on \"alarms/x\""), std::string::npos);
  // Kinds that have no metric are no problem.
  for (wire::Kind k : {wire::Kind::kStatus, wire::Kind::kAlarmEvent, wire::Kind::kTrip}) {
    const auto r = map_message(c, {k, "event/alarm", "{}", 1}, 1.0);
    EXPECT_TRUE(r.updates.empty());
    EXPECT_EQ(r.problem, "");
  }
}

TEST(MetricMapper, CommandRepliesAreKeptAsTheLastReply) {
  const Catalogue c = Catalogue::build(paper_spec());
  const std::string reply = R"({"command":"alarm/ack","t":12.5,"ok":false,"reason":"not active"})";
  const auto r = map_message(c, {wire::Kind::kReply, "event/command", reply, std::nullopt}, 1.0);
  ASSERT_EQ(r.updates.size(), 1u);
  EXPECT_EQ(std::get<std::string>(r.updates[0].value), reply);
  EXPECT_EQ(r.updates[0].timestamp_ms, 12500u);
}

}  // namespace
}  // namespace catenary::sparkplug
