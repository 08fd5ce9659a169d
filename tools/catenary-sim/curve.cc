// catenary-sim curve: the resonance curve of one catenary (model/resonance_curve.h): for each
// b of a grid the largest predicted midspan amplitude over the trip and the exact f1 at
// cruise, by the fast trip (or Newmark, the reference), with a CSV and a gnuplot figure.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/resonance_curve.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "commands.h"
#include "options.h"
#include "output.h"
#include "plot.h"

namespace catenary::sim {

namespace {

constexpr long kMaxCurvePoints = 100'000;

struct CurveOptions {
  StudyOptions study;
  double b_from = 0, b_to = 0, b_step = 0;
  std::string csv, plot;
  bool json = false;
};

void write_csv(const std::string& file, const model::ResonanceCurve& c) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw InputError("--csv: cannot write " + file + ": " + std::strerror(errno));
  std::fputs("b,max_amp_mm,f1_hz\n", f);
  for (const auto& p : c.points)
    std::fprintf(f, "%s,%s,%s\n", general(p.imbalance).c_str(), general(p.max_amplitude_m * 1e3).c_str(),
                 general(p.f1_hz).c_str());
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) throw InputError("--csv: writing " + file + " failed");
}

void check_plot(const std::string& plot) {
  if (plot.empty()) return;
  if (plot_terminal(plot).empty())
    throw InputError("--plot " + plot + ": the file name must end in .png (pngcairo) or .svg (svg)");
  if (find_gnuplot().empty())
    throw InputError("--plot: gnuplot was not found on PATH (Debian: apt-get install gnuplot-nox), or leave out --plot");
  check_writable("--plot", plot);
}

int run_curve(const CurveOptions& o) {
  if (o.b_to < o.b_from) throw InputError("--b-to " + general(o.b_to) + " is below --b-from " + general(o.b_from));
  if ((o.b_to - o.b_from) / o.b_step + 1 > double(kMaxCurvePoints))
    throw InputError("--b-step " + general(o.b_step) + ": more than the limit of " + std::to_string(kMaxCurvePoints) + " points");
  check_plot(o.plot);
  if (!o.csv.empty()) check_writable("--csv", o.csv);
  const StudySetup s = prepare_study(o.study, false);
  const model::HoistParameters& h = s.hoist.parameters;

  model::CurveRequest r;
  r.hoist = h;
  r.trip = s.trip;
  r.payload_kg = model::payload_kg(h, s.load);
  r.drum = s.drum;
  r.sheave = model::GrooveExcitation(s.sheave);
  r.imbalances = model::imbalance_grid(o.b_from, o.b_to, o.b_step);
  r.settings = s.settings;
  r.evaluation = s.evaluation;
  const model::ResonanceCurve curve = model::resonance_curve(r);
  if (!curve.ok) {
    std::cerr << "catenary-sim curve: the run failed: " << curve.message << '\n';
    if (o.json) std::cout << nlohmann::json{{"command", "curve"}, {"ok", false}, {"message", curve.message}}.dump(2) << '\n';
    return kExitRunFailed;
  }
  if (!o.csv.empty()) write_csv(o.csv, curve);

  const double speed = model::top_speed_m_per_s(s.trip);
  const double rotation = model::rotation_frequency_hz(speed, h.wheel_radius_m);
  double f_top = 0;
  for (const auto& p : curve.points) f_top = std::max(f_top, p.f1_hz);
  std::vector<double> harmonics;
  for (int m = 1; m <= harmonics_up_to(f_top, rotation); ++m) harmonics.push_back(m * rotation);
  const double half_spacing_mm = 0.5 * s.hoist.clear_spacing_m * 1e3;
  const std::string name = s.hoist.name.empty() ? o.study.hoist_file : s.hoist.name;
  const std::string excitation =
      "sheave e2: " + harmonics_text(s.sheave) + "; drum e1: " + harmonics_text(s.drum.harmonics());
  const std::string settings = settings_text(s.settings, s.evaluation);

  std::string plot_error;
  if (!o.plot.empty()) {
    SweepPlotData d;
    d.title = name + ", " + load_name(s.load) + ", cruise " + fixed(speed, 2) + " m/s: resonance curve";
    d.notes = {excitation, settings};
    for (const auto& p : curve.points) {
      d.b.push_back(p.imbalance);
      d.max_amp_mm.push_back(p.max_amplitude_m * 1e3);
      d.f1_hz.push_back(p.f1_hz);
    }
    d.half_spacing_mm = half_spacing_mm;
    d.harmonics_hz = harmonics;
    plot_error = plot_sweep(o.plot, d);
    if (!plot_error.empty()) std::cerr << "catenary-sim curve: --plot: " << plot_error << '\n';
  }

  if (o.json) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& p : curve.points)
      points.push_back({{"b", p.imbalance}, {"max_amp_mm", p.max_amplitude_m * 1e3}, {"f1_hz", p.f1_hz}});
    nlohmann::json j = {{"command", "curve"},
                        {"ok", plot_error.empty()},
                        {"hoist_file", o.study.hoist_file},
                        {"hoist_name", s.hoist.name},
                        {"load", load_name(s.load)},
                        {"payload_kg", r.payload_kg},
                        {"speed_m_per_s", speed},
                        {"speed_source", s.speed_source},
                        {"rotation_hz", rotation},
                        {"harmonics_hz", harmonics},
                        {"half_clear_spacing_mm", half_spacing_mm},
                        {"excitation", excitation},
                        {"settings", {{"modes", s.settings.mode_count},
                                      {"damping", s.settings.damping_ratio},
                                      {"position_x_over_l", s.settings.output_position},
                                      {"method", o.study.method}}},
                        {"csv", o.csv.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.csv)},
                        {"plot", o.plot.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.plot)},
                        {"points", points}};
    if (!plot_error.empty()) j["message"] = plot_error;
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << "Resonance curve of one catenary (" << curve.points.size() << " values of b)\n"
              << "  hoist       " << name << '\n'
              << "  load        " << load_name(s.load) << ", cruise " << fixed(speed, 3) << " m/s (" << s.speed_source
              << "), rotation " << fixed(rotation, 4) << " Hz\n"
              << "  excitation  " << excitation << '\n'
              << "  model       " << settings << "\n\n";
    Table t({"b", "max amp (mm)", "f1 (Hz)"});
    for (const auto& p : curve.points) t.add({fixed(p.imbalance, 4), fixed(p.max_amplitude_m * 1e3, 2), fixed(p.f1_hz, 4)});
    t.print(std::cout);
    const auto top = std::max_element(curve.points.begin(), curve.points.end(),
                                      [](const auto& a, const auto& b) { return a.max_amplitude_m < b.max_amplitude_m; });
    std::cout << "\nLargest: " << fixed(top->max_amplitude_m * 1e3, 2) << " mm at b = " << fixed(top->imbalance, 4)
              << " (f1 = " << fixed(top->f1_hz, 4) << " Hz)\n";
    if (!o.csv.empty()) std::cout << "CSV written to " << o.csv << '\n';
    if (!o.plot.empty() && plot_error.empty()) std::cout << "Plot written to " << o.plot << '\n';
  }
  return plot_error.empty() ? kExitOk : kExitRunFailed;
}

}  // namespace

Command add_curve_command(CLI::App& parent) {
  auto o = std::make_shared<CurveOptions>();
  CLI::App* app = parent.add_subcommand(
      "curve", "Resonance curve of one catenary: the largest amplitude over the trip and f1 at cruise for each b of a "
               "grid (fast trip)");
  add_study_options(*app, o->study, true);
  app->add_option("--b-from", o->b_from, "First b")->required()->check(finite_positive())->type_name("B0");
  app->add_option("--b-to", o->b_to, "Last b (included when on the grid)")->required()->check(finite_positive())->type_name("B1");
  app->add_option("--b-step", o->b_step, "Step of b")->required()->check(finite_positive())->type_name("DB");
  app->add_option("--csv", o->csv, "Write b,max_amp_mm,f1_hz to FILE")->type_name("FILE");
  app->add_option("--plot", o->plot, "Draw the figure with gnuplot into FILE (.png or .svg)")->type_name("FILE");
  app->add_flag("--json", o->json, "One JSON object on stdout");
  return {app, [o] { return run_curve(*o); }};
}

}  // namespace catenary::sim
