// catenary-sim sweep: the trip over a range of imbalance coefficients b (the paper's Fig. 9
// and 10), spread over worker threads, with a CSV and an optional gnuplot figure.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "catenary/model/simulation.h"
#include "commands.h"
#include "options.h"
#include "output.h"
#include "plot.h"

namespace catenary::sim {

namespace {

constexpr long kMaxSweepPoints = 10'000;
// A b-to within this fraction of a step of the grid counts as on it (float accumulation).
constexpr double kGridTolerance = 1e-6;

struct SweepOptions {
  TripOptions trip;
  double b_from = 0, b_to = 0, b_step = 0;
  std::string csv, plot;
  int threads = 0;  // 0: std::thread::hardware_concurrency()
  bool json = false;
};

struct SweepPoint {
  double b = 0;
  bool ok = false;
  std::string message;
  double max_amp_mm = 0, t_max_s = 0;
  std::optional<double> dominant_hz;
  double f1_hz = 0, f2_hz = 0;
};


void write_csv(const std::string& file, const std::vector<SweepPoint>& points) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw InputError("--csv: cannot write " + file + ": " + std::strerror(errno));
  std::fputs("b,max_amp_mm,t_max_s,dominant_hz,f1_hz,f2_hz\n", f);
  for (const auto& p : points) {
    std::fprintf(f, "%s,%s,%s,%s,%s,%s\n", general(p.b).c_str(), general(p.max_amp_mm).c_str(),
                 general(p.t_max_s).c_str(), p.dominant_hz ? general(*p.dominant_hz).c_str() : "",
                 general(p.f1_hz).c_str(), general(p.f2_hz).c_str());
  }
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) throw InputError("--csv: writing " + file + " failed");
}

int run_sweep(const SweepOptions& o) {
  if (o.b_to < o.b_from)
    throw InputError("--b-to " + general(o.b_to) + " is below --b-from " + general(o.b_from));
  const double span_steps = (o.b_to - o.b_from) / o.b_step;
  if (span_steps + 1 > double(kMaxSweepPoints))
    throw InputError("--b-step " + general(o.b_step) + ": " + general(std::floor(span_steps) + 1) +
                     " points, more than the limit of " + std::to_string(kMaxSweepPoints));
  // b_i = b0 + i db, i = 0..count-1: computed, not accumulated; b-to included when on the grid.
  const long count = long(std::floor(span_steps + kGridTolerance)) + 1;
  if (!o.plot.empty()) {
    if (plot_terminal(o.plot).empty())
      throw InputError("--plot " + o.plot + ": the file name must end in .png (pngcairo) or .svg (svg)");
    if (find_gnuplot().empty())
      throw InputError("--plot: gnuplot was not found on PATH (Debian: apt-get install gnuplot-nox), "
                       "or leave out --plot");
    check_writable("--plot", o.plot);
  }
  const TripSetup setup = prepare_trip(o.trip);
  check_writable("--csv", o.csv);

  warn_if_time_step_coarse("sweep", setup, o.b_from + double(count - 1) * o.b_step);

  std::vector<SweepPoint> points(static_cast<size_t>(count));
  for (long i = 0; i < count; ++i) points[size_t(i)].b = o.b_from + double(i) * o.b_step;
  unsigned workers = o.threads > 0 ? unsigned(o.threads) : std::thread::hardware_concurrency();
  if (workers == 0) workers = 1;
  workers = std::min<unsigned>(workers, unsigned(count));

  // Each point is computed on its own from the same inputs into its own slot, so the results
  // do not depend on the number of threads or the order in which they finish.
  std::atomic<long> next{0};
  auto work = [&] {
    for (long i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
      SweepPoint& p = points[size_t(i)];
      try {
        model::CatenaryCase c = setup.base;
        c.imbalance = p.b;
        model::SimulationSettings st = setup.settings;
        st.record_series = false;
        const model::SimulationResult r = model::simulate_trip(c, st);
        const CruisePoint cp = cruise_point(setup.hoist, c.payload_kg, p.b, setup.cruise_speed_m_per_s, 2);
        p.f1_hz = cp.f_hz.at(0);
        p.f2_hz = cp.f_hz.at(1);
        const std::string why = r.ok ? critical_speed_problem(setup, r) : std::string();
        p.ok = r.ok && why.empty();
        p.message = r.ok ? why : r.message;
        p.max_amp_mm = r.max_abs_displacement_m * 1e3;
        p.t_max_s = r.time_of_max_s;
        p.dominant_hz = r.dominant_frequency_hz;
      } catch (const std::exception& e) {
        p.ok = false;
        p.message = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < workers; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();

  for (const auto& p : points) {
    if (!p.ok) {
      std::cerr << "catenary-sim sweep: the run at b = " << general(p.b) << " failed: " << p.message << '\n';
      if (o.json)
        std::cout << nlohmann::json{{"command", "sweep"}, {"ok", false}, {"b", p.b}, {"message", p.message}}.dump(2)
                  << '\n';
      return kExitRunFailed;
    }
  }
  write_csv(o.csv, points);

  const CruisePoint ref = cruise_point(setup.hoist, setup.base.payload_kg, 1.0, setup.cruise_speed_m_per_s, 1);
  // Every harmonic up to the highest f2 of the sweep.
  double f_top = 0;
  for (const auto& p : points) f_top = std::max(f_top, p.f2_hz);
  std::vector<double> harmonics;
  for (int m = 1; m <= harmonics_up_to(f_top, ref.rotation_hz); ++m) harmonics.push_back(m * ref.rotation_hz);
  const double half_spacing_mm = 0.5 * setup.hoist.clear_spacing_m * 1e3;

  std::string plot_error;
  if (!o.plot.empty()) {
    SweepPlotData d;
    d.title = (setup.hoist.name.empty() ? o.trip.hoist_file : setup.hoist.name) + ", " + setup.load_name;
    for (const auto& p : points) {
      d.b.push_back(p.b);
      d.max_amp_mm.push_back(p.max_amp_mm);
      d.f1_hz.push_back(p.f1_hz);
      d.f2_hz.push_back(p.f2_hz);
    }
    d.half_spacing_mm = half_spacing_mm;
    d.harmonics_hz = harmonics;
    d.notes = {"sheave e2: " + harmonics_text(setup.base.sheave.harmonics()) + "; drum e1: " +
                   harmonics_text(setup.base.drum.harmonics()),
               "Newmark trip, N = " + std::to_string(setup.settings.mode_count) + ", dt = " +
                   general(setup.settings.time_step_s) + " s, zeta = " + general(setup.settings.damping_ratio) +
                   ", y at x/L = " + general(setup.settings.output_position) + ", speed: " + setup.speed_source};
    plot_error = plot_sweep(o.plot, d);
    if (!plot_error.empty()) std::cerr << "catenary-sim sweep: --plot: " << plot_error << '\n';
  }

  if (o.json) {
    nlohmann::json j = {{"command", "sweep"},
                        {"ok", plot_error.empty()},
                        {"hoist_file", o.trip.hoist_file},
                        {"load", setup.load_name},
                        {"speed_source", setup.speed_source},
                        {"cruise_speed_m_per_s", setup.cruise_speed_m_per_s},
                        {"rotation_hz", ref.rotation_hz},
                        {"harmonics_hz", harmonics},
                        {"half_clear_spacing_mm", half_spacing_mm},
                        {"threads", workers},
                        {"csv", o.csv},
                        {"plot", o.plot.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.plot)}};
    if (!plot_error.empty()) j["message"] = plot_error;
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& p : points)
      arr.push_back({{"b", p.b},
                     {"max_amp_mm", p.max_amp_mm},
                     {"t_max_s", p.t_max_s},
                     {"dominant_hz", p.dominant_hz ? nlohmann::json(*p.dominant_hz) : nlohmann::json(nullptr)},
                     {"f1_hz", p.f1_hz},
                     {"f2_hz", p.f2_hz}});
    j["points"] = arr;
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << "Sweep of the imbalance coefficient b (" << count << " trips on " << workers << " threads)\n"
              << "  hoist      " << (setup.hoist.name.empty() ? o.trip.hoist_file : setup.hoist.name) << '\n'
              << "  load       " << setup.load_name << ", speed " << setup.speed_source << '\n'
              << "  excitation sheave e2 " << harmonics_text(setup.base.sheave.harmonics()) << "; drum e1 "
              << harmonics_text(setup.base.drum.harmonics()) << "\n"
              << "  model      N = " << setup.settings.mode_count << ", dt = " << general(setup.settings.time_step_s)
              << " s, zeta = " << general(setup.settings.damping_ratio) << "\n"
              << "  harmonics  m f_rot =";
    for (double h : harmonics) std::cout << ' ' << fixed(h, 3);
    std::cout << " Hz\n  collision  at " << fixed(half_spacing_mm, 0) << " mm (half the clear spacing)\n\n";
    Table t({"b", "max amp (mm)", "t of max (s)", "dominant (Hz)", "f1 (Hz)", "f2 (Hz)"});
    for (const auto& p : points)
      t.add({fixed(p.b, 4), fixed(p.max_amp_mm, 2), fixed(p.t_max_s, 2),
             p.dominant_hz ? fixed(*p.dominant_hz, 4) : "none", fixed(p.f1_hz, 4), fixed(p.f2_hz, 4)});
    t.print(std::cout);
    std::cout << "\nCSV written to " << o.csv << '\n';
    if (!o.plot.empty() && plot_error.empty()) std::cout << "Plot written to " << o.plot << '\n';
  }
  return plot_error.empty() ? kExitOk : kExitRunFailed;
}

}  // namespace

Command add_sweep_command(CLI::App& parent) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* app = parent.add_subcommand(
      "sweep", "Trips over a range of b: maximum amplitude, f1 and f2 against b (the paper's Fig. 9 and 10)");
  add_trip_options(*app, o->trip);
  app->add_option("--b-from", o->b_from, "First b")->required()->check(finite_positive())->type_name("B0");
  app->add_option("--b-to", o->b_to, "Last b (included when on the grid)")
      ->required()->check(finite_positive())->type_name("B1");
  app->add_option("--b-step", o->b_step, "Step of b")->required()->check(finite_positive())->type_name("DB");
  app->add_option("--csv", o->csv, "Write b,max_amp_mm,t_max_s,dominant_hz,f1_hz,f2_hz to FILE")
      ->required()->type_name("FILE");
  app->add_option("--plot", o->plot, "Draw the figure with gnuplot into FILE (.png or .svg)")->type_name("FILE");
  app->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024))->type_name("N");
  app->add_flag("--json", o->json, "One JSON object on stdout");
  return {app, [o] { return run_sweep(*o); }};
}

}  // namespace catenary::sim
