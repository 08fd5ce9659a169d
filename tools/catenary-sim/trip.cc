// catenary-sim trip: one trip of one catenary (paper section 4.1), summary and CSV series.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "catenary/model/simulation.h"
#include "commands.h"
#include "options.h"
#include "output.h"

namespace catenary::sim {

namespace {

struct TripCommandOptions {
  TripOptions trip;
  double b = 0;
  std::string csv;
  long csv_every = 1;
  bool json = false;
};

// t_s,c_m_per_s,P_n,e1_mm,e2_mm,y_mm, every `every`-th step (the first always).
void write_series_csv(const std::string& file, const model::SimulationSeries& s, long every) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw InputError("--csv: cannot write " + file + ": " + std::strerror(errno));
  std::fputs("t_s,c_m_per_s,P_n,e1_mm,e2_mm,y_mm\n", f);
  for (size_t i = 0; i < s.t_s.size(); i += size_t(every)) {
    std::fprintf(f, "%.10g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t_s[i], s.speed_m_per_s[i], s.tension_n[i],
                 s.e1_m[i] * 1e3, s.e2_m[i] * 1e3, s.y_m[i] * 1e3);
  }
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) throw InputError("--csv: writing " + file + " failed");
}

int run_trip(const TripCommandOptions& o) {
  TripSetup setup = prepare_trip(o.trip);
  if (!o.csv.empty()) check_writable("--csv", o.csv);
  model::CatenaryCase c = setup.base;
  c.imbalance = o.b;
  model::SimulationSettings st = setup.settings;
  st.record_series = !o.csv.empty();
  const CruisePoint cp = cruise_point(setup.hoist, c.payload_kg, o.b, setup.cruise_speed_m_per_s, 1);

  warn_if_time_step_coarse("trip", setup, o.b);
  model::SimulationResult r = model::simulate_trip(c, st);
  if (r.ok) {
    if (std::string why = critical_speed_problem(setup, r); !why.empty()) {
      r.ok = false;
      r.message = why;
    }
  }
  if (!r.ok) {
    std::cerr << "catenary-sim trip: the run failed: " << r.message << '\n';
    if (o.json) std::cout << nlohmann::json{{"command", "trip"}, {"ok", false}, {"message", r.message}}.dump(2) << '\n';
    return kExitRunFailed;
  }
  if (!o.csv.empty()) write_series_csv(o.csv, r.series, o.csv_every);

  if (o.json) {
    nlohmann::json j = trip_summary_json(r);
    j["command"] = "trip";
    j["ok"] = true;
    j["hoist_file"] = o.trip.hoist_file;
    j["b"] = o.b;
    j["load"] = setup.load_name;
    j["speed_source"] = setup.speed_source;
    j["cruise_speed_m_per_s"] = setup.cruise_speed_m_per_s;
    j["cruise_tension_n"] = cp.tension_n;
    j["f1_hz"] = cp.f_hz.at(0);
    j["steps"] = r.solver.steps;
    j["settings"] = {{"modes", st.mode_count},
                     {"dt_s", st.time_step_s},
                     {"damping", st.damping_ratio},
                     {"position_x_over_l", st.output_position}};
    j["csv"] = o.csv.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.csv);
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }

  const config::HoistDescription& hoist = setup.hoist;
  std::cout << "One trip of one catenary\n"
            << "  hoist         " << (hoist.name.empty() ? o.trip.hoist_file : hoist.name) << '\n'
            << "  b             " << o.b << "\n"
            << "  load          " << setup.load_name << " (payload " << fixed(c.payload_kg, 0) << " kg)\n"
            << "  speed         " << setup.speed_source << ", " << fixed(c.speed.duration_s(), 2) << " s, cruise "
            << fixed(setup.cruise_speed_m_per_s, 3) << " m/s\n"
            << "  sheave e2     " << harmonics_text(c.sheave.harmonics()) << '\n'
            << "  drum e1       " << harmonics_text(c.drum.harmonics()) << '\n'
            << "  model         N = " << st.mode_count << ", dt = " << st.time_step_s << " s, zeta = " << st.damping_ratio
            << ", y at x/L = " << st.output_position << "\n\n";
  Table t({"quantity", "value", "unit"});
  t.left_align_first();
  t.add({"max |y| (max_amp)", fixed(r.max_abs_displacement_m * 1e3, 3), "mm"});
  t.add({"time of max", fixed(r.time_of_max_s, 3), "s"});
  t.add({"dominant frequency", r.dominant_frequency_hz ? fixed(*r.dominant_frequency_hz, 4) : "none", "Hz"});
  if (r.steady_interval)
    t.add({"constant-speed part", fixed(r.steady_interval->start_s, 2) + ".." + fixed(r.steady_interval->end_s, 2), "s"});
  t.add({"f1 at cruise", fixed(cp.f_hz.at(0), 4), "Hz"});
  t.add({"tension at cruise", fixed(cp.tension_n / 1e3, 2), "kN"});
  t.add({"min tension", fixed(r.min_tension_n / 1e3, 2), "kN"});
  t.add({"max tension", fixed(r.max_tension_n / 1e3, 2), "kN"});
  t.add({"steps", std::to_string(r.solver.steps), ""});
  t.add({"solver sweeps", std::to_string(r.solver.sweeps), ""});
  t.add({"dense solves", std::to_string(r.solver.dense_solves), ""});
  t.print(std::cout);
  if (!o.csv.empty()) std::cout << "\nSeries written to " << o.csv << '\n';
  return kExitOk;
}

}  // namespace

Command add_trip_command(CLI::App& parent) {
  auto o = std::make_shared<TripCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "trip", "One trip of one catenary: maximum amplitude, its time and the dominant frequency");
  add_trip_options(*app, o->trip);
  app->add_option("--b", o->b, "Tension imbalance coefficient b of the rope: P = b P_A")
      ->required()->check(finite_positive())->type_name("B");
  app->add_option("--csv", o->csv, "Write t_s,c_m_per_s,P_n,e1_mm,e2_mm,y_mm per step to FILE")->type_name("FILE");
  app->add_option("--csv-every", o->csv_every, "Write every K-th step to the CSV")
      ->capture_default_str()->check(CLI::Range(1L, 1000000000L))->type_name("K");
  app->add_flag("--json", o->json, "One JSON object on stdout");
  return {app, [o] { return run_trip(*o); }};
}

}  // namespace catenary::sim
