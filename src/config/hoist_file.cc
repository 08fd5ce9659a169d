#include "catenary/config/hoist_file.h"

namespace catenary::config {

using json::ObjectReader;
using json::Range;

std::optional<HoistDescription> read_hoist(const nlohmann::json& doc, json::Problems& problems) {
  const size_t before = problems.list().size();
  HoistDescription d;
  model::HoistParameters& p = d.parameters;
  ObjectReader top(doc, "", problems);
  d.name = top.string("name", false).value_or("");
  d.site = top.string("site").value_or("");
  d.hoist = top.string("hoist").value_or("");
  p.gravity_m_per_s2 = top.number_or("gravity_m_per_s2", 9.81, Range::between(9.7, 9.9));

  ObjectReader geo = top.object("geometry");
  p.hoisting_height_m = geo.number("hoisting_height_m", Range::positive()).value_or(0);
  p.wheel_radius_m = geo.number("wheel_radius_m", Range::positive()).value_or(0);
  p.catenary_length_m = geo.number("catenary_length_m", Range::positive()).value_or(0);
  d.clear_spacing_m = geo.number("clear_spacing_mm", Range::positive()).value_or(0) * 1e-3;
  geo.finish();

  ObjectReader masses = top.object("masses");
  p.sheave_equivalent_mass_kg = masses.number("sheave_equivalent_kg", Range::non_negative()).value_or(0);
  p.payload_mass_kg = masses.number("payload_kg", Range::non_negative()).value_or(0);
  p.container_mass_kg = masses.number("container_kg", Range::positive()).value_or(0);
  p.attached_mass_kg = masses.number("attached_parts_kg", Range::non_negative()).value_or(0);
  masses.finish();

  ObjectReader ropes = top.object("ropes");
  ObjectReader main_ropes = ropes.object("main");
  p.main_rope_count = main_ropes.integer("count", 1, 16).value_or(0);
  p.main_rope_density_kg_per_m = main_ropes.number("density_kg_per_m", Range::positive()).value_or(0);
  main_ropes.finish();
  ObjectReader tail = ropes.object("tail");
  p.tail_rope_count = tail.integer("count", 0, 16).value_or(0);
  p.tail_rope_density_kg_per_m = tail.number("density_kg_per_m", Range::non_negative()).value_or(0);
  tail.finish();
  p.hanging_length_at_top_m = ropes.number_or("hanging_length_at_top_m", 0.0, Range::non_negative());
  ropes.finish();

  ObjectReader limits = top.object("limits");
  d.groove_deflection_limit_m = limits.number("groove_deflection_mm", Range::positive()).value_or(0) * 1e-3;
  limits.finish();

  ObjectReader trip = top.object("standard_trip");
  model::TripProfile& t = d.standard_trip;
  t.distance_m = trip.number("distance_m", Range::positive()).value_or(0);
  t.cruise_speed_m_per_s = trip.number("cruise_speed_m_per_s", Range::positive()).value_or(0);
  t.acceleration_m_per_s2 = trip.number("acceleration_m_per_s2", {0, 5, true, false}).value_or(0);
  t.deceleration_m_per_s2 = trip.number("deceleration_m_per_s2", {0, 5, true, false}).value_or(0);
  if (auto dir = trip.choice("direction", {"descending", "ascending"}, false))
    t.direction = *dir == "ascending" ? model::TripDirection::kAscending : model::TripDirection::kDescending;
  if (auto load = trip.choice("load", {"empty", "full"}, false))
    d.standard_load = *load == "full" ? model::Load::kFull : model::Load::kEmpty;
  trip.finish();
  top.finish();

  // Relations between keys, checked once each key is valid on its own.
  if (problems.list().size() == before) {
    if (p.hanging_length_at_top_m + t.distance_m > p.hoisting_height_m * (1 + 1e-9)) {
      problems.add("/standard_trip/distance_m",
                   "the trip (" + std::to_string(t.distance_m) + " m from a hanging length of " +
                       std::to_string(p.hanging_length_at_top_m) +
                       " m) runs past the hoisting height /geometry/hoisting_height_m (" +
                       std::to_string(p.hoisting_height_m) + " m)");
    }
  }
  if (problems.list().size() != before) return std::nullopt;
  return d;
}

std::optional<HoistDescription> load_hoist_file(const std::string& file, std::string* error) {
  json::Problems problems;
  std::optional<HoistDescription> d;
  if (auto doc = json::parse_file(file, problems)) d = read_hoist(*doc, problems);
  if (!d && error) *error = problems.text(file);
  return d;
}

}  // namespace catenary::config
