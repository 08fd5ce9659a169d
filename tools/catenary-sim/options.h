// Options shared by the catenary-sim subcommands: the hoist file, the imbalance b, the load,
// the excitation harmonics, the speed profile and the solver settings, and how they turn
// into a model::CatenaryCase. Everything the user typed is checked here, before any run.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "catenary/config/hoist_file.h"
#include "catenary/model/fast_trip.h"
#include "catenary/model/resonance_curve.h"
#include "catenary/model/simulation.h"

namespace catenary::sim {

// Bad input at the boundary (an argument, a file): the tool prints what() and exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit codes, documented in docs/catenary-sim.md.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitUsage = 2;

// CLI11's validators (PositiveNumber, NonNegativeNumber, Range) with messages that name
// what is allowed and what was found, and a finite number required (CLI11 passes "nan").
CLI::Validator finite_positive();     // a finite number > 0
CLI::Validator finite_non_negative(); // a finite number >= 0
CLI::Validator number_in(double lo, double hi, const std::string& what, const std::string& name);         // [lo, hi]
CLI::Validator number_from_below(double lo, double hi, const std::string& what, const std::string& name); // [lo, hi)

// The highest harmonic order m for which the harmonics m f_rot reach f_top: every harmonic
// up to the first at or above f_top (0 when f_rot is 0).
int harmonics_up_to(double f_top_hz, double rotation_hz);

// --modes, --damping, --position.
void add_model_options(CLI::App& app, int& modes, double& damping, double& position);

// Loads and validates the hoist file; throws InputError with every problem (one per line,
// each naming the file and the key path) when anything is wrong.
config::HoistDescription load_hoist(const std::string& file);

// "N:AMP_MM[:PHASE_DEG]", N integer 1..20, AMP_MM finite >= 0, PHASE_DEG finite (default 0).
// Throws InputError naming `option` and the value.
model::Harmonic parse_harmonic(const std::string& option, const std::string& spec);
std::vector<model::Harmonic> parse_harmonics(const std::string& option,
                                             const std::vector<std::string>& specs);

// A speed series file: rows "t_s,speed_m_per_s", an optional header row, '#' comments and
// blank lines ignored. Throws InputError naming the file and line.
model::SpeedProfile read_speed_csv(const std::string& file);

// The operating point at cruise: tension b * P_A(l, a = 0) with l halfway along the standard
// trip, and the natural frequencies there.
struct CruisePoint {
  double speed_m_per_s = 0;
  double hanging_length_m = 0;
  double tension_n = 0;
  double critical_speed_m_per_s = 0;   // sqrt(P / rho)
  double rotation_hz = 0;              // |c| / (2 pi R)
  std::vector<double> f_hz;            // exact travelling-string f_1..f_count
};
CruisePoint cruise_point(const config::HoistDescription& hoist, double payload_kg,
                         double imbalance, double speed_m_per_s, int count);

// The options of one trip (trip and sweep): everything but b.
struct TripOptions {
  std::string hoist_file;
  std::vector<std::string> sheave_harmonics, drum_harmonics;
  std::string load;            // "", "empty" or "full"; "" = the hoist file's standard load
  std::string speed_csv;       // "" = the standard trip's trapezoid
  int modes = 16;
  double dt_s = 1e-3;
  double damping = 0;
  double position = 0.5;       // x / L of the reported displacement
};
void add_trip_options(CLI::App& app, TripOptions& o);

// A validated trip: the case (imbalance still to be set) and its settings.
struct TripSetup {
  config::HoistDescription hoist;
  model::CatenaryCase base;            // imbalance = 1; set per run
  model::SimulationSettings settings;
  std::string load_name;               // "empty" or "full"
  std::string speed_source;            // "standard trip" or the CSV file
  double cruise_speed_m_per_s = 0;     // standard cruise, or max |c| of the speed series
  long steps = 0;                      // time steps of one trip
};
// Reads the hoist file and the speed series, parses the harmonics and checks the settings.
// Throws InputError on any problem, so that no run starts on half-valid input.
TripSetup prepare_trip(const TripOptions& o);

// A warning on stderr when --dt resolves the highest mode kept (f_N at cruise for the
// largest b of the run) with fewer than 20 steps per period (docs/model.md: "the time step
// must resolve the highest mode kept"). The run goes on: this is a study tool.
void warn_if_time_step_coarse(const std::string& command, const TripSetup& setup, double b_max);

// Empty, or why a finished run is meaningless: the rope speed reached the critical speed
// sqrt(P/rho) at the trip's lowest tension, where the travelling string is unstable and the
// model's response grows without bound (simulate_trip does not flag this itself).
std::string critical_speed_problem(const TripSetup& setup, const model::SimulationResult& r);

// The options of the design studies (curve, envelope): the hoist file, the cruise speed
// (the standard trip's shape), the grooves and the model settings.
struct StudyOptions {
  std::string hoist_file;
  std::vector<std::string> sheave_harmonics, drum_harmonics;
  double speed_m_per_s = 0;    // 0: the standard trip's cruise speed
  std::string load;            // curve only: "", "empty" or "full"
  int modes = 16;
  double damping = 0;
  double position = 0.5;
  std::string method = "fast"; // "fast" or "newmark" (the reference)
};
// with_speed_and_load: --speed and --load (curve); the envelope sets its own speeds and
// covers both loads.
void add_study_options(CLI::App& app, StudyOptions& o, bool with_speed_and_load);

struct StudySetup {
  config::HoistDescription hoist;
  model::TripProfile trip;             // the standard trip, at --speed when given
  std::string speed_source;            // "--speed" or "standard trip cruise"
  model::Load load = model::Load::kEmpty;
  model::GrooveExcitation drum;
  std::vector<model::Harmonic> sheave; // for every rope
  std::vector<std::pair<int, model::Harmonic>> sheave_of_rope;  // "K@N:AMP" (envelope)
  model::FastTripSettings settings;
  model::TripEvaluation evaluation = model::TripEvaluation::kFast;
};
// Reads the hoist file and checks everything; rope_prefix allows "K@N:AMP_MM[:PHASE_DEG]"
// for the sheave of rope K alone. Throws InputError.
StudySetup prepare_study(const StudyOptions& o, bool rope_prefix);

// The excitation and the model settings in words, for tables and plots.
std::string harmonics_text(const std::vector<model::Harmonic>& h);
std::string settings_text(const model::FastTripSettings& s, model::TripEvaluation how);

model::Load parse_load(const std::string& load, model::Load fallback);
const char* load_name(model::Load load);

// A file opened for writing before a run starts, so that a bad path fails at once.
// Throws InputError naming the option.
void check_writable(const std::string& option, const std::string& file);

// Numbers for messages and tables: fixed decimals, or "%.10g".
std::string fixed(double v, int decimals);
std::string general(double v);

}  // namespace catenary::sim
