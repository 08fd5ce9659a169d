// catenary-sim modes: natural frequencies of one catenary at cruise against the excitation
// harmonics m f_rot (the paper's Fig. 9(b) for one b).
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/tension.h"
#include "commands.h"
#include "options.h"
#include "output.h"

namespace catenary::sim {

namespace {

constexpr int kModeCount = 5;      // f_1..f_5; the harmonics m f_rot up to the first above f_5

struct ModesOptions {
  std::string hoist_file;
  double b = 0;
  std::string load;
  double speed_m_per_s = 0;
  bool speed_given = false;  // --speed on the command line
  int galerkin_modes = 16;
  bool json = false;
};

nlohmann::json pair_json(const model::ResonancePair& p) {
  return {{"mode", p.mode},
          {"f_hz", p.natural_hz},
          {"harmonic", p.harmonic},
          {"harmonic_hz", p.excitation_hz},
          {"relative_margin", p.relative_margin}};
}

int run_modes(const ModesOptions& o) {
  const config::HoistDescription hoist = load_hoist(o.hoist_file);
  const model::HoistParameters& h = hoist.parameters;
  const model::Load load = parse_load(o.load, hoist.standard_load);
  const double payload = model::payload_kg(h, load);
  const double speed = o.speed_given ? o.speed_m_per_s : hoist.standard_trip.cruise_speed_m_per_s;
  const CruisePoint cp = cruise_point(hoist, payload, o.b, speed, kModeCount);
  if (!(cp.tension_n > 0))
    throw InputError("--b " + general(o.b) + ": the rope tension at cruise is not positive");
  if (speed >= cp.critical_speed_m_per_s)
    throw InputError("--speed " + general(speed) + " m/s: at or beyond this catenary's critical speed sqrt(P/rho) = " +
                     fixed(cp.critical_speed_m_per_s, 1) + " m/s, where the travelling string has no natural frequencies");
  const std::vector<double> galerkin = model::galerkin_natural_frequencies_hz(
      o.galerkin_modes, std::min(kModeCount, o.galerkin_modes), cp.tension_n, speed,
      h.main_rope_density_kg_per_m, h.catenary_length_m);
  // Every harmonic up to the highest mode shown, so that each mode's nearest is among them.
  const int max_harmonic = harmonics_up_to(cp.f_hz.back(), cp.rotation_hz);
  const model::ResonanceMap map = model::resonance_map(cp.f_hz, cp.rotation_hz, max_harmonic);
  std::vector<double> harmonics;
  for (int m = 1; m <= max_harmonic; ++m) harmonics.push_back(m * cp.rotation_hz);
  const std::string speed_source = o.speed_given ? "--speed" : "standard trip cruise";

  if (o.json) {
    nlohmann::json j = {
        {"command", "modes"},
        {"hoist_file", o.hoist_file},
        {"hoist_name", hoist.name},
        {"b", o.b},
        {"load", load_name(load)},
        {"payload_kg", payload},
        {"speed_m_per_s", speed},
        {"speed_source", speed_source},
        {"hanging_length_m", cp.hanging_length_m},
        {"tension_n", cp.tension_n},
        {"tension_note", "b * P_A at cruise (a = 0) with the hanging length halfway along the standard trip"},
        {"critical_speed_m_per_s", cp.critical_speed_m_per_s},
        {"f_hz", cp.f_hz},
        {"f_galerkin_hz", galerkin},
        {"galerkin_modes", o.galerkin_modes},
        {"rotation_hz", cp.rotation_hz},
        {"harmonics_hz", harmonics},
    };
    nlohmann::json nearest = nlohmann::json::array();
    for (const auto& p : map.nearest_per_mode) nearest.push_back(pair_json(p));
    j["nearest"] = nearest;
    j["closest"] = map.pairs.empty() ? nlohmann::json(nullptr) : pair_json(map.pairs.front());
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }

  std::cout << "Natural frequencies of one catenary at cruise\n"
            << "  hoist        " << (hoist.name.empty() ? o.hoist_file : hoist.name) << " (" << o.hoist_file << ")\n"
            << "  b            " << o.b << "\n"
            << "  load         " << load_name(load) << " (payload " << fixed(payload, 0) << " kg)\n"
            << "  speed        " << fixed(speed, 3) << " m/s (" << speed_source << ")\n"
            << "  tension      " << fixed(cp.tension_n / 1e3, 2) << " kN per rope: b * P_A at cruise (a = 0), "
            << "hanging length " << fixed(cp.hanging_length_m, 1) << " m (halfway along the standard trip)\n"
            << "  critical     " << fixed(cp.critical_speed_m_per_s, 1) << " m/s (sqrt(P/rho))\n"
            << "  rotation     " << fixed(cp.rotation_hz, 4) << " Hz (c / (2 pi R), R = " << fixed(h.wheel_radius_m, 3)
            << " m)\n\n";

  Table harm({"m", "m f_rot (Hz)"});
  for (int m = 1; m <= max_harmonic; ++m) harm.add({std::to_string(m), fixed(harmonics[size_t(m - 1)], 4)});
  std::cout << "Excitation harmonics\n";
  harm.print(std::cout);
  std::cout << '\n';

  Table modes({"mode", "f exact (Hz)", "f Galerkin N=" + std::to_string(o.galerkin_modes) + " (Hz)",
               "nearest m", "m f_rot (Hz)", "margin (%)"});
  for (int n = 1; n <= kModeCount; ++n) {
    std::vector<std::string> row{std::to_string(n), fixed(cp.f_hz[size_t(n - 1)], 4),
                                 size_t(n) <= galerkin.size() ? fixed(galerkin[size_t(n - 1)], 4) : "-"};
    if (size_t(n) <= map.nearest_per_mode.size()) {
      const auto& p = map.nearest_per_mode[size_t(n - 1)];
      row.insert(row.end(), {std::to_string(p.harmonic), fixed(p.excitation_hz, 4), percent(p.relative_margin)});
    } else {
      row.insert(row.end(), {"-", "-", "-"});
    }
    modes.add(row);
  }
  std::cout << "Natural frequencies and the nearest harmonic (margin = (f_n - m f_rot) / (m f_rot))\n";
  modes.print(std::cout);
  if (!map.pairs.empty()) {
    const auto& p = map.pairs.front();
    std::cout << "\nClosest: mode " << p.mode << " (" << fixed(p.natural_hz, 4) << " Hz) and harmonic " << p.harmonic
              << " (" << fixed(p.excitation_hz, 4) << " Hz), margin " << percent(p.relative_margin) << " %\n";
  }
  return kExitOk;
}

}  // namespace

Command add_modes_command(CLI::App& parent) {
  auto o = std::make_shared<ModesOptions>();
  CLI::App* app = parent.add_subcommand(
      "modes", "Natural frequencies f1..f5 of one catenary at cruise, every excitation harmonic up to f5 and "
               "the nearest pairs with their margins");
  app->add_option("--hoist", o->hoist_file, "Hoist description file (config/hoists/*.json)")
      ->required()->type_name("FILE");
  app->add_option("--b", o->b, "Tension imbalance coefficient b of the rope: P = b P_A")
      ->required()->check(finite_positive())->type_name("B");
  app->add_option("--load", o->load, "Conveyance load (default: the hoist file's standard load)")
      ->check(CLI::IsMember({"empty", "full"}));
  CLI::Option* speed = app->add_option("--speed", o->speed_m_per_s, "Rope speed, m/s (default: the standard trip's cruise speed)")
      ->check(finite_non_negative())->type_name("M_PER_S");
  app->add_option("--modes", o->galerkin_modes, "Galerkin mode count N for f_galerkin_hz")
      ->capture_default_str()->check(CLI::Range(1, 256));
  app->add_flag("--json", o->json, "One JSON object on stdout");
  return {app, [o, speed] {
            o->speed_given = speed->count() > 0;
            return run_modes(*o);
          }};
}

}  // namespace catenary::sim
