#include "options.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/tension.h"

namespace catenary::sim {

namespace {

// The largest trip the tool runs, in time steps: bounds memory (six series of doubles when
// recorded) and run time against a mistyped --dt.
constexpr long kMaxSteps = 20'000'000;
// |dc/dt| below which a measured speed series counts as cruising (the series is noisy).
constexpr double kMeasuredSteadyTolerance_m_per_s2 = 0.02;

std::optional<double> to_double(std::string_view text) {
  // Trim blanks; from_chars takes no leading '+'.
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.emplace_back();
  return parts;
}

// A CLI11 check (PositiveNumber, NonNegativeNumber, Range) with a message that says what is
// allowed and what was found; CLI11 lets "nan" through its ranges, so the value must also be
// a finite number.
CLI::Validator checked(const CLI::Validator& cli11, const std::string& what, const std::string& name,
                       std::optional<double> below = std::nullopt) {
  return CLI::Validator(
      [cli11, what, below](std::string& value) -> std::string {
        std::string copy = value;
        const auto v = to_double(value);
        if (!cli11(copy).empty() || !v || (below && !(*v < *below))) return "expected " + what + ", found '" + value + "'";
        return {};
      },
      name);
}

}  // namespace

CLI::Validator finite_positive() { return checked(CLI::PositiveNumber, "a finite number > 0", "NUMBER>0"); }
CLI::Validator finite_non_negative() { return checked(CLI::NonNegativeNumber, "a finite number >= 0", "NUMBER>=0"); }
CLI::Validator number_in(double lo, double hi, const std::string& what, const std::string& name) {
  return checked(CLI::Range(lo, hi), what, name);
}
CLI::Validator number_from_below(double lo, double hi, const std::string& what, const std::string& name) {
  return checked(CLI::Range(lo, hi), what, name, hi);
}

int harmonics_up_to(double f_top_hz, double rotation_hz) {
  if (!(rotation_hz > 0) || !(f_top_hz > 0)) return 0;
  return int(std::min(1000.0, std::floor(f_top_hz / rotation_hz) + 1));
}

config::HoistDescription load_hoist(const std::string& file) {
  std::string error;
  auto hoist = config::load_hoist_file(file, &error);
  if (!hoist) {
    while (!error.empty() && error.back() == '\n') error.pop_back();
    throw InputError("the hoist file " + file + " is not valid:\n" + error);
  }
  return *hoist;
}

model::Harmonic parse_harmonic(const std::string& option, const std::string& spec) {
  const std::string where = option + " '" + spec + "': ";
  const auto parts = split(spec, ':');
  if (parts.size() < 2 || parts.size() > 3)
    throw InputError(where + "expected N:AMP_MM or N:AMP_MM:PHASE_DEG (e.g. 2:4.53 or 2:4.53:90)");
  model::Harmonic h;
  int order = 0;
  const auto [end, ec] = std::from_chars(parts[0].data(), parts[0].data() + parts[0].size(), order);
  if (parts[0].empty() || ec != std::errc() || end != parts[0].data() + parts[0].size() ||
      order < 1 || order > 20)
    throw InputError(where + "the harmonic order N must be an integer 1..20, found '" + parts[0] + "'");
  h.order = order;
  const auto amp = to_double(parts[1]);
  if (!amp || *amp < 0)
    throw InputError(where + "the amplitude AMP_MM must be a finite number >= 0 (mm), found '" +
                     parts[1] + "'");
  h.amplitude_m = *amp * 1e-3;
  if (parts.size() == 3) {
    const auto phase = to_double(parts[2]);
    if (!phase)
      throw InputError(where + "the phase PHASE_DEG must be a finite number (degrees), found '" +
                       parts[2] + "'");
    h.phase_rad = *phase * std::numbers::pi / 180.0;
  }
  return h;
}

std::vector<model::Harmonic> parse_harmonics(const std::string& option,
                                             const std::vector<std::string>& specs) {
  std::vector<model::Harmonic> out;
  for (const auto& s : specs) out.push_back(parse_harmonic(option, s));
  return out;
}

model::SpeedProfile read_speed_csv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError("--speed-csv: cannot open " + file + ": " + std::strerror(errno));
  std::vector<double> t, c;
  std::string line;
  int line_no = 0;
  bool seen_row = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;
    const auto cells = split(line, ',');
    const std::string where = file + ":" + std::to_string(line_no) + ": ";
    std::optional<double> tv, cv;
    if (cells.size() == 2) {
      tv = to_double(cells[0]);
      cv = to_double(cells[1]);
    }
    if (!tv || !cv) {
      if (!seen_row && cells.size() == 2 && !tv && !cv) {  // a header row
        seen_row = true;
        continue;
      }
      throw InputError("--speed-csv " + where + "expected a row 't_s,speed_m_per_s' of two finite numbers, found '" +
                       line + "'");
    }
    seen_row = true;
    t.push_back(*tv);
    c.push_back(*cv);
    if (t.size() > 10'000'000) throw InputError("--speed-csv " + file + ": more than 10,000,000 rows");
  }
  std::string error;
  auto profile = model::SpeedProfile::from_samples(t, c, &error);
  if (!profile) throw InputError("--speed-csv " + file + ": " + error);
  return *profile;
}

CruisePoint cruise_point(const config::HoistDescription& hoist, double payload_kg,
                         double imbalance, double speed_m_per_s, int count) {
  const model::HoistParameters& h = hoist.parameters;
  CruisePoint p;
  p.speed_m_per_s = speed_m_per_s;
  p.hanging_length_m = model::hanging_length_m(h, hoist.standard_trip, 0.5 * hoist.standard_trip.distance_m *
                                               (hoist.standard_trip.direction == model::TripDirection::kDescending ? 1.0 : -1.0));
  p.tension_n = imbalance * model::mean_rope_tension_n(h, payload_kg, p.hanging_length_m, 0.0);
  p.critical_speed_m_per_s = p.tension_n > 0 ? std::sqrt(p.tension_n / h.main_rope_density_kg_per_m) : 0;
  p.rotation_hz = model::rotation_frequency_hz(speed_m_per_s, h.wheel_radius_m);
  p.f_hz = model::exact_natural_frequencies_hz(count, p.tension_n, speed_m_per_s,
                                               h.main_rope_density_kg_per_m, h.catenary_length_m);
  return p;
}

void add_model_options(CLI::App& app, int& modes, double& damping, double& position) {
  app.add_option("--modes", modes, "Galerkin mode count N")->capture_default_str()->check(CLI::Range(1, 256));
  app.add_option("--damping", damping, "Modal damping ratio zeta, [0, 1); 0 as in the paper")->capture_default_str()
      ->check(number_from_below(0.0, 1.0, "a damping ratio in [0, 1)", "ZETA"));
  app.add_option("--position", position, "Where y is reported, as x/L in [0, 1] (0.5: midspan)")->capture_default_str()
      ->check(number_in(0.0, 1.0, "x/L in [0, 1]", "X_OVER_L"));
}

void add_trip_options(CLI::App& app, TripOptions& o) {
  app.add_option("--hoist", o.hoist_file, "Hoist description file (config/hoists/*.json)")
      ->required()->type_name("FILE");
  app.add_option("--sheave-harmonic", o.sheave_harmonics,
                 "Head-sheave groove deflection harmonic e2: order N (1..20) of the rotation, "
                 "amplitude in mm, phase in degrees (default 0); repeat for more")
      ->type_name("N:AMP_MM[:PHASE_DEG]");
  app.add_option("--drum-harmonic", o.drum_harmonics,
                 "Drum groove deflection harmonic e1, as --sheave-harmonic; repeat for more")
      ->type_name("N:AMP_MM[:PHASE_DEG]");
  app.add_option("--load", o.load, "Conveyance load (default: the hoist file's standard load)")
      ->check(CLI::IsMember({"empty", "full"}));
  app.add_option("--speed-csv", o.speed_csv,
                 "Rope speed series 't_s,speed_m_per_s' instead of the standard trapezoidal trip")
      ->type_name("FILE");
  app.add_option("--dt", o.dt_s, "Newmark time step, s")->capture_default_str()->check(finite_positive())->type_name("S");
  add_model_options(app, o.modes, o.damping, o.position);
}

void add_study_options(CLI::App& app, StudyOptions& o, bool with_speed_and_load) {
  app.add_option("--hoist", o.hoist_file, "Hoist description file (config/hoists/*.json)")->required()->type_name("FILE");
  app.add_option("--sheave-harmonic", o.sheave_harmonics,
                 with_speed_and_load
                     ? "Head-sheave groove deflection harmonic e2: order N (1..20) of the rotation, amplitude in mm, "
                       "phase in degrees (default 0); repeat for more"
                     : "Head-sheave groove deflection harmonic e2 of every rope, or with K@ of rope K only; "
                       "repeat for more")
      ->type_name(with_speed_and_load ? "N:AMP_MM[:PHASE_DEG]" : "[K@]N:AMP_MM[:PHASE_DEG]");
  app.add_option("--drum-harmonic", o.drum_harmonics, "Drum groove deflection harmonic e1, as --sheave-harmonic")
      ->type_name("N:AMP_MM[:PHASE_DEG]");
  if (with_speed_and_load) {
    app.add_option("--speed", o.speed_m_per_s, "Cruise speed, m/s (default: the standard trip's)")
        ->check(finite_positive())->type_name("M_PER_S");
    app.add_option("--load", o.load, "Conveyance load (default: the hoist file's standard load)")
        ->check(CLI::IsMember({"empty", "full"}));
  }
  add_model_options(app, o.modes, o.damping, o.position);
  app.add_option("--method", o.method, "fast (closed-form cruise, modal ramps) or newmark (the reference, ~9 ms a trip)")
      ->capture_default_str()->check(CLI::IsMember({"fast", "newmark"}));
}

StudySetup prepare_study(const StudyOptions& o, bool rope_prefix) {
  StudySetup s;
  for (const std::string& spec : o.sheave_harmonics) {
    const auto at = spec.find('@');
    if (at == std::string::npos) {
      s.sheave.push_back(parse_harmonic("--sheave-harmonic", spec));
      continue;
    }
    if (!rope_prefix)
      throw InputError("--sheave-harmonic '" + spec + "': K@ (one rope's sheave) is for the envelope only");
    int rope = 0;
    const std::string k = spec.substr(0, at);
    const auto [end, ec] = std::from_chars(k.data(), k.data() + k.size(), rope);
    if (k.empty() || ec != std::errc() || end != k.data() + k.size() || rope < 1)
      throw InputError("--sheave-harmonic '" + spec + "': the rope K in K@N:AMP_MM must be an integer >= 1, found '" +
                       k + "'");
    s.sheave_of_rope.push_back({rope, parse_harmonic("--sheave-harmonic", spec.substr(at + 1))});
  }
  s.drum = model::GrooveExcitation(parse_harmonics("--drum-harmonic", o.drum_harmonics));
  s.hoist = load_hoist(o.hoist_file);
  for (const auto& [rope, h] : s.sheave_of_rope)
    if (rope > s.hoist.rope_count())
      throw InputError("--sheave-harmonic " + std::to_string(rope) + "@...: the hoist has " +
                       std::to_string(s.hoist.rope_count()) + " ropes");
  s.load = parse_load(o.load, s.hoist.standard_load);
  s.trip = s.hoist.standard_trip;
  s.speed_source = "standard trip cruise";
  if (o.speed_m_per_s > 0) {
    s.trip.cruise_speed_m_per_s = o.speed_m_per_s;
    s.speed_source = "--speed";
  }
  s.settings.mode_count = o.modes;
  s.settings.damping_ratio = o.damping;
  s.settings.output_position = o.position;
  s.evaluation = o.method == "newmark" ? model::TripEvaluation::kNewmark : model::TripEvaluation::kFast;
  if (const std::string why = s.settings.validate(); !why.empty()) throw InputError(why);
  return s;
}

std::string harmonics_text(const std::vector<model::Harmonic>& hs) {
  if (hs.empty()) return "none";
  std::string out;
  for (const auto& h : hs) {
    if (!out.empty()) out += ", ";
    out += "n=" + std::to_string(h.order) + " " + fixed(h.amplitude_m * 1e3, 3) + " mm";
    if (h.phase_rad != 0) out += " @" + fixed(h.phase_rad * 180 / 3.141592653589793, 1) + " deg";
  }
  return out;
}

std::string settings_text(const model::FastTripSettings& s, model::TripEvaluation how) {
  return std::string(how == model::TripEvaluation::kNewmark ? "Newmark" : "fast trip") + ", N = " +
         std::to_string(s.mode_count) + ", zeta = " + general(s.damping_ratio) + ", y at x/L = " + general(s.output_position);
}

model::Load parse_load(const std::string& load, model::Load fallback) {
  if (load == "full") return model::Load::kFull;
  if (load == "empty") return model::Load::kEmpty;
  return fallback;
}

const char* load_name(model::Load load) { return load == model::Load::kFull ? "full" : "empty"; }

TripSetup prepare_trip(const TripOptions& o) {
  TripSetup s;
  // The excitation first: a typo there should not wait for file reading.
  std::vector<model::Harmonic> sheave = parse_harmonics("--sheave-harmonic", o.sheave_harmonics);
  std::vector<model::Harmonic> drum = parse_harmonics("--drum-harmonic", o.drum_harmonics);
  s.hoist = load_hoist(o.hoist_file);
  const model::HoistParameters& h = s.hoist.parameters;
  const model::Load load = parse_load(o.load, s.hoist.standard_load);
  s.load_name = load_name(load);

  model::CatenaryCase& c = s.base;
  c.hoist = h;
  c.trip = s.hoist.standard_trip;
  c.payload_kg = model::payload_kg(h, load);
  c.sheave = model::GrooveExcitation(std::move(sheave));
  c.drum = model::GrooveExcitation(std::move(drum));

  s.settings.mode_count = o.modes;
  s.settings.time_step_s = o.dt_s;
  s.settings.damping_ratio = o.damping;
  s.settings.output_position = o.position;
  if (o.speed_csv.empty()) {
    c.speed = model::SpeedProfile::trapezoidal(c.trip);
    s.speed_source = "standard trip";
    s.cruise_speed_m_per_s = c.speed.max_abs_speed_m_per_s();
  } else {
    c.speed = read_speed_csv(o.speed_csv);
    s.speed_source = o.speed_csv;
    s.cruise_speed_m_per_s = c.speed.max_abs_speed_m_per_s();
    s.settings.steady_accel_tolerance_m_per_s2 = kMeasuredSteadyTolerance_m_per_s2;
    // The hanging length must stay inside the shaft over the whole series.
    const double t0 = c.speed.start_s(), t1 = c.speed.end_s();
    double lo = 1e308, hi = -1e308;
    const int samples = 20000;
    for (int i = 0; i <= samples; ++i) {
      const double l = model::hanging_length_m(h, c.trip, c.speed.at(t0 + (t1 - t0) * i / samples).position_m);
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
    if (lo < -1e-6 || hi > h.hoisting_height_m + 1e-6)
      throw InputError("--speed-csv " + o.speed_csv + ": the series moves the conveyance outside the shaft: "
                       "the hanging length runs from " + fixed(lo, 1) + " m to " + fixed(hi, 1) +
                       " m, allowed 0.." + fixed(h.hoisting_height_m, 1) +
                       " m (a " + (c.trip.direction == model::TripDirection::kDescending ? "descending" : "ascending") +
                       " trip as in the hoist file's standard_trip; + speed = descending)");
  }
  if (const std::string why = s.settings.validate(); !why.empty()) throw InputError(why);
  const double steps = std::round(c.speed.duration_s() / o.dt_s);
  if (steps > double(kMaxSteps))
    throw InputError("--dt " + general(o.dt_s) + ": a trip of " + fixed(c.speed.duration_s(), 1) +
                     " s would take " + fixed(steps, 0) + " steps, more than the limit of " +
                     std::to_string(kMaxSteps));
  s.steps = long(steps);
  if (s.steps < 1) throw InputError("--dt " + general(o.dt_s) + ": longer than the trip (" +
                                    fixed(c.speed.duration_s(), 3) + " s)");
  return s;
}

void warn_if_time_step_coarse(const std::string& command, const TripSetup& s, double b_max) {
  constexpr double kStepsPerPeriod = 20;
  const int n = s.settings.mode_count;
  const CruisePoint cp = cruise_point(s.hoist, s.base.payload_kg, b_max, s.cruise_speed_m_per_s, n);
  const double f_top = cp.f_hz.back();
  if (!(f_top > 0)) return;
  const double per_period = 1.0 / (f_top * s.settings.time_step_s);
  if (per_period >= kStepsPerPeriod) return;
  std::fprintf(stderr,
               "catenary-sim %s: warning: --dt %s s resolves the highest mode kept (f_%d = %.2f Hz at cruise) "
               "with %.1f steps per period; use --dt <= %.2g s or fewer --modes for converged results\n",
               command.c_str(), general(s.settings.time_step_s).c_str(), n, f_top, per_period,
               1.0 / (f_top * kStepsPerPeriod));
}

std::string critical_speed_problem(const TripSetup& s, const model::SimulationResult& r) {
  const double c = s.base.speed.max_abs_speed_m_per_s();
  const double critical = std::sqrt(std::max(0.0, r.min_tension_n) / s.hoist.parameters.main_rope_density_kg_per_m);
  if (c < critical) return {};
  return "the rope speed " + fixed(c, 2) + " m/s reaches the critical speed sqrt(P/rho) = " + fixed(critical, 2) +
         " m/s at the trip's lowest tension (" + fixed(r.min_tension_n / 1e3, 2) +
         " kN): the travelling string is unstable there and the result is meaningless";
}

void check_writable(const std::string& option, const std::string& file) {
  if (file.empty()) throw InputError(option + ": empty file name");
  std::FILE* existing = std::fopen(file.c_str(), "r");
  const bool existed = existing != nullptr;
  if (existing) std::fclose(existing);
  std::FILE* f = std::fopen(file.c_str(), "a");
  if (!f) throw InputError(option + ": cannot write " + file + ": " + std::strerror(errno));
  std::fclose(f);
  if (!existed) std::remove(file.c_str());
}

std::string general(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace catenary::sim
