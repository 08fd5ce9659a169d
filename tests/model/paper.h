// The paper's hoist and results, read from tests/data/paper_tables.json (the paper's tables
// as data), so that tests assert against the paper rather than against earlier runs.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "catenary/model/hoist.h"

namespace catenary::testing {

inline const nlohmann::json& paper_tables() {
  static const nlohmann::json tables = [] {
    std::ifstream in(std::string(CATENARY_SOURCE_DIR) + "/tests/data/paper_tables.json");
    if (!in) throw std::runtime_error("tests/data/paper_tables.json not found");
    return nlohmann::json::parse(in);
  }();
  return tables;
}

// Table 3 of the paper.
inline model::HoistParameters paper_hoist() {
  const auto& t = paper_tables().at("table3_hoist_parameters");
  model::HoistParameters h;
  h.hoisting_height_m = t.at("h_m");
  h.wheel_radius_m = t.at("R_m");
  h.catenary_length_m = t.at("L_m");
  h.sheave_equivalent_mass_kg = t.at("m_er_kg");
  h.payload_mass_kg = t.at("m_m_kg");
  h.container_mass_kg = t.at("m_z_kg");
  h.attached_mass_kg = t.at("m_q_kg");
  h.main_rope_count = t.at("n1_main_ropes");
  h.tail_rope_count = t.at("n2_tail_ropes");
  h.main_rope_density_kg_per_m = t.at("rho_kg_per_m");
  h.tail_rope_density_kg_per_m = t.at("rho_w_kg_per_m");
  return h;
}

// The standard trip of the paper's hoist: 670 m at 9.47 m/s, 0.75 m/s^2 both ways, descending.
inline model::TripProfile paper_trip() {
  model::TripProfile trip;
  trip.distance_m = paper_tables().at("table3_hoist_parameters").at("h_m");
  trip.cruise_speed_m_per_s = paper_tables().at("operating_point").at("rope_speed_m_per_s_implied");
  trip.acceleration_m_per_s2 = 0.75;
  trip.deceleration_m_per_s2 = 0.75;
  return trip;
}

}  // namespace catenary::testing
