// catenary-sim envelope: the speed envelope of a hoist and its advisory
// (model/speed_envelope.h): for every cruise speed and both loads the worst amplitude of each
// catenary over its b band and of each adjacent pair against the clear spacing; the cruise
// speeds within the warnings and each rope's safe b at one speed.
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "catenary/model/speed_envelope.h"
#include "commands.h"
#include "options.h"
#include "output.h"
#include "plot.h"

namespace catenary::sim {

namespace {

struct EnvelopeOptions {
  StudyOptions study;
  std::vector<std::string> bands;      // "K:B_MIN:B_MAX"
  double creep_speed = 0.5, max_speed = 0, speed_step = 0.1;
  double collision_warning_pct = 60, amplitude_warning_mm = 40;
  int band_points = 7;
  double advisory_speed = 0, advisory_b_from = 0.7, advisory_b_to = 1.3, advisory_b_step = 0.01;
  std::string csv, plot;
  bool json = false;
};

// "K:B_MIN:B_MAX" with K a rope of the hoist and 0 < B_MIN <= B_MAX finite.
void parse_band(const std::string& spec, int ropes, std::vector<model::EnvelopeCatenary>& cats) {
  const std::string where = "--band '" + spec + "': ";
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t i = 0; i <= spec.size(); ++i)
    if (i == spec.size() || spec[i] == ':') parts.push_back(spec.substr(start, i - start)), start = i + 1;
  if (parts.size() != 3) throw InputError(where + "expected K:B_MIN:B_MAX (e.g. 4:0.86:0.92)");
  int k = 0;
  const auto [end, ec] = std::from_chars(parts[0].data(), parts[0].data() + parts[0].size(), k);
  if (parts[0].empty() || ec != std::errc() || end != parts[0].data() + parts[0].size() || k < 1 || k > ropes)
    throw InputError(where + "the rope K must be an integer 1.." + std::to_string(ropes) + ", found '" + parts[0] + "'");
  double b[2];
  for (int i = 0; i < 2; ++i) {
    char* stop = nullptr;
    b[i] = std::strtod(parts[size_t(i + 1)].c_str(), &stop);
    if (parts[size_t(i + 1)].empty() || *stop != '\0' || !std::isfinite(b[i]) || !(b[i] > 0))
      throw InputError(where + "the band's b must be finite numbers > 0, found '" + parts[size_t(i + 1)] + "'");
  }
  if (b[1] < b[0]) throw InputError(where + "B_MAX " + general(b[1]) + " is below B_MIN " + general(b[0]));
  cats[size_t(k - 1)].imbalance_min = b[0];
  cats[size_t(k - 1)].imbalance_max = b[1];
}

std::string ranges_text(const std::vector<std::pair<double, double>>& r, int decimals, const char* unit) {
  if (r.empty()) return "none";
  std::string out;
  for (const auto& [a, b] : r) {
    if (!out.empty()) out += ", ";
    out += a == b ? fixed(a, decimals) : fixed(a, decimals) + ".." + fixed(b, decimals);
  }
  return out + unit;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

int run_envelope(const EnvelopeOptions& o) {
  if (!o.plot.empty()) {
    if (plot_terminal(o.plot).empty())
      throw InputError("--plot " + o.plot + ": the file name must end in .png (pngcairo) or .svg (svg)");
    if (find_gnuplot().empty())
      throw InputError("--plot: gnuplot was not found on PATH (Debian: apt-get install gnuplot-nox), or leave out --plot");
    check_writable("--plot", o.plot);
  }
  if (!o.csv.empty()) check_writable("--csv", o.csv);
  const StudySetup s = prepare_study(o.study, true);
  const model::HoistParameters& h = s.hoist.parameters;
  const int ropes = s.hoist.rope_count();

  model::EnvelopeRequest r;
  r.hoist = h;
  r.clear_spacing_m = s.hoist.clear_spacing_m;
  r.distance_m = s.trip.distance_m;
  r.acceleration_m_per_s2 = s.trip.acceleration_m_per_s2;
  r.deceleration_m_per_s2 = s.trip.deceleration_m_per_s2;
  r.direction = s.trip.direction;
  r.creep_speed_m_per_s = o.creep_speed;
  r.max_speed_m_per_s = o.max_speed > 0 ? o.max_speed : s.trip.cruise_speed_m_per_s;
  if (r.max_speed_m_per_s < r.creep_speed_m_per_s)
    throw InputError("--max-speed " + general(r.max_speed_m_per_s) + " m/s is below --creep-speed " + general(o.creep_speed));
  if ((r.max_speed_m_per_s - r.creep_speed_m_per_s) / o.speed_step > 10000)
    throw InputError("--speed-step " + general(o.speed_step) + ": more than 10000 speeds");
  r.speed_step_m_per_s = o.speed_step;
  r.drum = s.drum;
  r.catenaries.resize(size_t(ropes));
  for (int k = 1; k <= ropes; ++k) {
    auto& c = r.catenaries[size_t(k - 1)];
    c.catenary = k;
    std::vector<model::Harmonic> sheave = s.sheave;
    for (const auto& [rope, hm] : s.sheave_of_rope)
      if (rope == k) sheave.push_back(hm);
    c.sheave = model::GrooveExcitation(std::move(sheave));
  }
  for (const auto& b : o.bands) parse_band(b, ropes, r.catenaries);
  r.collision_warning_fraction = o.collision_warning_pct / 100;
  r.amplitude_warning_m = o.amplitude_warning_mm * 1e-3;
  r.band_points = o.band_points;
  r.advisory_speed_m_per_s = o.advisory_speed;
  r.advisory_b_from = o.advisory_b_from;
  r.advisory_b_to = o.advisory_b_to;
  r.advisory_b_step = o.advisory_b_step;
  if (r.advisory_b_to < r.advisory_b_from)
    throw InputError("--advisory-b-to " + general(r.advisory_b_to) + " is below --advisory-b-from " + general(r.advisory_b_from));
  r.settings = s.settings;
  r.evaluation = s.evaluation;
  if (const std::string why = r.validate(); !why.empty()) throw InputError(why);

  const model::SpeedEnvelope e = model::speed_envelope(r);
  if (!e.ok) {
    std::cerr << "catenary-sim envelope: the run failed: " << e.message << '\n';
    if (o.json) std::cout << nlohmann::json{{"command", "envelope"}, {"ok", false}, {"message", e.message}}.dump(2) << '\n';
    return kExitRunFailed;
  }
  const double spacing_mm = s.hoist.clear_spacing_m * 1e3;
  const std::string name = s.hoist.name.empty() ? o.study.hoist_file : s.hoist.name;
  std::string excitation = "drum e1: " + harmonics_text(s.drum.harmonics()) + "; sheave e2: " + harmonics_text(s.sheave);
  for (const auto& [rope, hm] : s.sheave_of_rope) excitation += "; " + std::to_string(rope) + "#: " + harmonics_text({hm});
  const std::string settings = settings_text(s.settings, s.evaluation);
  std::vector<std::pair<double, double>> safe;
  for (const auto& x : e.safe_speeds) safe.push_back({x.from_m_per_s, x.to_m_per_s});

  if (!o.csv.empty()) {
    std::FILE* f = std::fopen(o.csv.c_str(), "w");
    if (!f) throw InputError("--csv: cannot write " + o.csv + ": " + std::strerror(errno));
    std::fputs("speed_m_per_s,load", f);
    for (const auto& c : r.catenaries) std::fprintf(f, ",max_amp_mm_%d", c.catenary);
    for (size_t k = 0; k + 1 < r.catenaries.size(); ++k)
      std::fprintf(f, ",pair_pct_%d_%d", r.catenaries[k].catenary, r.catenaries[k + 1].catenary);
    std::fputs(",within_limits\n", f);
    for (const auto& row : e.rows) {
      std::fprintf(f, "%s,%s", general(row.speed_m_per_s).c_str(), load_name(row.load));
      for (double a : row.catenary_max_m) std::fprintf(f, ",%s", std::isfinite(a) ? general(a * 1e3).c_str() : "");
      for (double p : row.pair_sum_m) std::fprintf(f, ",%s", std::isfinite(p) ? general(p * 1e3 / spacing_mm * 100).c_str() : "");
      std::fprintf(f, ",%d\n", row.within_limits ? 1 : 0);
    }
    const bool failed = std::ferror(f) != 0;
    if (std::fclose(f) != 0 || failed) throw InputError("--csv: writing " + o.csv + " failed");
  }

  std::string plot_error;
  if (!o.plot.empty()) {
    EnvelopePlotData d;
    d.title = name + ": speed envelope (" + std::to_string(e.speeds_m_per_s.size()) + " speeds, empty and full)";
    d.notes = {excitation, settings + "; bands: " + [&] {
                 std::string b;
                 for (const auto& c : r.catenaries)
                   b += (b.empty() ? "" : ", ") + std::to_string(c.catenary) + "# " + fixed(c.imbalance_min, 3) + ".." +
                        fixed(c.imbalance_max, 3);
                 return b;
               }()};
    d.speeds = e.speeds_m_per_s;
    const size_t n = r.catenaries.size();
    d.empty_mm.assign(n, {});
    d.full_mm.assign(n, {});
    d.pair_empty_pct.assign(n ? n - 1 : 0, {});
    d.pair_full_pct.assign(n ? n - 1 : 0, {});
    for (const auto& c : r.catenaries) d.catenaries.push_back(c.catenary);
    for (const auto& row : e.rows) {
      auto& amp = row.load == model::Load::kEmpty ? d.empty_mm : d.full_mm;
      auto& pair = row.load == model::Load::kEmpty ? d.pair_empty_pct : d.pair_full_pct;
      for (size_t k = 0; k < n; ++k) amp[k].push_back(row.catenary_max_m[k] * 1e3);
      for (size_t k = 0; k + 1 < n; ++k) pair[k].push_back(row.pair_sum_m[k] * 1e3 / spacing_mm * 100);
    }
    d.amplitude_warning_mm = o.amplitude_warning_mm;
    d.collision_warning_pct = o.collision_warning_pct;
    d.safe_speeds = safe;
    plot_error = plot_envelope(o.plot, d);
    if (!plot_error.empty()) std::cerr << "catenary-sim envelope: --plot: " << plot_error << '\n';
  }

  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : e.rows) {
      nlohmann::json amp = nlohmann::json::array(), worst = nlohmann::json::array(), pair = nlohmann::json::array();
      for (size_t k = 0; k < row.catenary_max_m.size(); ++k) {
        amp.push_back(number_or_null(row.catenary_max_m[k] * 1e3));
        worst.push_back(row.worst_imbalance[k]);
      }
      for (double p : row.pair_sum_m) pair.push_back(number_or_null(p * 1e3 / spacing_mm * 100));
      rows.push_back({{"speed_m_per_s", row.speed_m_per_s},
                      {"load", load_name(row.load)},
                      {"max_amp_mm", amp},
                      {"b_at_max", worst},
                      {"pair_pct", pair},
                      {"within_limits", row.within_limits}});
    }
    nlohmann::json safe_b = nlohmann::json::array();
    for (const auto& si : e.safe_imbalance) {
      nlohmann::json ranges = nlohmann::json::array();
      for (const auto& [a, b] : si.ranges) ranges.push_back({a, b});
      safe_b.push_back({{"catenary", si.catenary}, {"ranges", ranges}});
    }
    nlohmann::json safe_json = nlohmann::json::array();
    for (const auto& [a, b] : safe) safe_json.push_back({a, b});
    nlohmann::json bands = nlohmann::json::array();
    for (const auto& c : r.catenaries) bands.push_back({{"catenary", c.catenary}, {"b", {c.imbalance_min, c.imbalance_max}}});
    nlohmann::json j = {{"command", "envelope"},
                        {"ok", plot_error.empty()},
                        {"hoist_file", o.study.hoist_file},
                        {"hoist_name", s.hoist.name},
                        {"clear_spacing_mm", spacing_mm},
                        {"collision_warning_pct", o.collision_warning_pct},
                        {"amplitude_warning_mm", o.amplitude_warning_mm},
                        {"bands", bands},
                        {"excitation", excitation},
                        {"settings", {{"modes", s.settings.mode_count},
                                      {"damping", s.settings.damping_ratio},
                                      {"position_x_over_l", s.settings.output_position},
                                      {"method", o.study.method},
                                      {"band_points", o.band_points}}},
                        {"rows", rows},
                        {"safe_speeds_m_per_s", safe_json},
                        {"advisory_speed_m_per_s", e.advisory_speed_m_per_s},
                        {"safe_b", safe_b},
                        {"trips", e.trips},
                        {"plot", o.plot.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.plot)}};
    if (!plot_error.empty()) j["message"] = plot_error;
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << "Speed envelope (" << e.speeds_m_per_s.size() << " cruise speeds x empty, full; " << e.trips << " trips)\n"
              << "  hoist       " << name << ", clear spacing " << fixed(spacing_mm, 0) << " mm\n"
              << "  limits      pairs under " << general(o.collision_warning_pct) << " % of the clear spacing, "
              << "each catenary under " << general(o.amplitude_warning_mm) << " mm\n"
              << "  excitation  " << excitation << '\n'
              << "  model       " << settings << "\n\n";
    Table t({"speed (m/s)", "empty max (mm)", "empty pair (%)", "full max (mm)", "full pair (%)", "within limits"});
    for (size_t i = 0; i < e.speeds_m_per_s.size(); ++i) {
      std::vector<std::string> cells{fixed(e.speeds_m_per_s[i], 2)};
      bool within = true;
      for (const auto* row : {&e.rows[2 * i], &e.rows[2 * i + 1]}) {
        const double amp = *std::max_element(row->catenary_max_m.begin(), row->catenary_max_m.end());
        const double pair = row->pair_sum_m.empty() ? 0 : *std::max_element(row->pair_sum_m.begin(), row->pair_sum_m.end());
        cells.push_back(std::isfinite(amp) ? fixed(amp * 1e3, 1) : "critical");
        cells.push_back(std::isfinite(pair) ? fixed(pair * 1e3 / spacing_mm * 100, 1) : "-");
        within = within && row->within_limits;
      }
      cells.push_back(within ? "yes" : "no");
      t.add(cells);
    }
    t.print(std::cout);
    std::cout << "\nSafe cruise speeds: " << ranges_text(safe, 2, " m/s") << '\n'
              << "At " << fixed(e.advisory_speed_m_per_s, 2) << " m/s the safe b per rope (both loads, with the worst of "
              << "its neighbours):\n";
    for (const auto& si : e.safe_imbalance)
      std::cout << "  " << si.catenary << "#  " << ranges_text(si.ranges, 3, "") << '\n';
    if (!o.csv.empty()) std::cout << "CSV written to " << o.csv << '\n';
    if (!o.plot.empty() && plot_error.empty()) std::cout << "Plot written to " << o.plot << '\n';
  }
  return plot_error.empty() ? kExitOk : kExitRunFailed;
}

}  // namespace

Command add_envelope_command(CLI::App& parent) {
  auto o = std::make_shared<EnvelopeOptions>();
  CLI::App* app = parent.add_subcommand(
      "envelope", "Speed envelope: every cruise speed, both loads, each rope's worst over its b band and each adjacent "
                  "pair against the clear spacing; the safe speeds and each rope's safe b");
  add_study_options(*app, o->study, false);
  app->add_option("--band", o->bands, "Rope K's imbalance band (default 1:1 for every rope); repeat per rope")
      ->type_name("K:B_MIN:B_MAX");
  app->add_option("--creep-speed", o->creep_speed, "Lowest cruise speed, m/s")->capture_default_str()
      ->check(finite_positive())->type_name("M_PER_S");
  app->add_option("--max-speed", o->max_speed, "Highest cruise speed, m/s (default: the standard trip's)")
      ->check(finite_positive())->type_name("M_PER_S");
  app->add_option("--speed-step", o->speed_step, "Step of the cruise speed, m/s")->capture_default_str()
      ->check(finite_positive())->type_name("M_PER_S");
  app->add_option("--collision-warning", o->collision_warning_pct,
                  "A pair's sum against this share of the clear spacing, % (the daemon's default warning)")
      ->capture_default_str()->check(number_in(0.1, 1000.0, "a share of the clear spacing in [0.1, 1000] %", "PCT"));
  app->add_option("--amplitude-warning", o->amplitude_warning_mm, "Each catenary against this amplitude, mm")
      ->capture_default_str()->check(finite_positive())->type_name("MM");
  app->add_option("--band-points", o->band_points, "b values across each band (plus its resonant ones)")
      ->capture_default_str()->check(CLI::Range(1, 41));
  app->add_option("--advisory-speed", o->advisory_speed,
                  "The speed of the per-rope safe b (default: the highest safe speed, else the maximum)")
      ->check(finite_positive())->type_name("M_PER_S");
  app->add_option("--advisory-b-from", o->advisory_b_from, "Lowest b of the advisory's grid")->capture_default_str()
      ->check(finite_positive())->type_name("B");
  app->add_option("--advisory-b-to", o->advisory_b_to, "Highest b of the advisory's grid")->capture_default_str()
      ->check(finite_positive())->type_name("B");
  app->add_option("--advisory-b-step", o->advisory_b_step, "Step of the advisory's grid")->capture_default_str()
      ->check(finite_positive())->type_name("DB");
  app->add_option("--csv", o->csv, "Write one row per speed and load to FILE")->type_name("FILE");
  app->add_option("--plot", o->plot, "Draw the figure with gnuplot into FILE (.png or .svg)")->type_name("FILE");
  app->add_flag("--json", o->json, "One JSON object on stdout");
  return {app, [o] { return run_envelope(*o); }};
}

}  // namespace catenary::sim
