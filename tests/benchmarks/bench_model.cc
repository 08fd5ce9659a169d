// The model's unit of work: one trip of the paper's hoist, N = 16, dt = 1 ms (~83 000 Newmark
// steps). Reported per step, against two baselines measured in the same run:
//  - DenseRefactorBaseline: the textbook step, a dense LU of K_eff every step (what the
//    structured solver avoids);
//  - ArithmeticFloor: two dense 16x16 matrix-vector products per step, the least any solver
//    of a changing gyroscopic system needs (the right-hand side's C q' term and one solve by
//    a precomputed inverse).
//
// The fast trip (closed-form cruise, modal ramps) and what it is for, each against a
// baseline of the same work by the Newmark trip, in the same run:
//  - FastTrip vs Trip: one trip of the paper's hoist;
//  - Curve/fast vs Curve/newmark: a resonance curve of 121 b (target: <= 10 ms);
//  - Envelope/full: the paper hoist's whole speed envelope, 4 ropes, both loads,
//    0.5..9.47 m/s every 0.1 m/s, 7 band points, the advisory grid (target: <= 1 s);
//    EnvelopeReduced/fast vs /newmark: the same computation on a reduced grid (4 speeds,
//    coarser advisory), where the Newmark baseline takes seconds rather than minutes.
// Run: build/tests/benchmarks/bench_model  (README, "Benchmarks").
#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include "catenary/model/fast_trip.h"
#include "catenary/model/resonance_curve.h"
#include "catenary/model/simulation.h"
#include "catenary/model/speed_envelope.h"

namespace {

using namespace catenary::model;

HoistParameters paper_hoist() {
  HoistParameters h;  // Table 3
  h.hoisting_height_m = 670;
  h.wheel_radius_m = 2.25;
  h.catenary_length_m = 43.74;
  h.sheave_equivalent_mass_kg = 7250;
  h.payload_mass_kg = 19200;
  h.container_mass_kg = 24800;
  h.attached_mass_kg = 6960;
  h.main_rope_count = 4;
  h.tail_rope_count = 3;
  h.main_rope_density_kg_per_m = 7.86;
  h.tail_rope_density_kg_per_m = 10.45;
  return h;
}

CatenaryCase paper_case() {
  CatenaryCase c;
  c.hoist = paper_hoist();
  c.trip = {670, 9.47, 0.75, 0.75, TripDirection::kDescending};
  c.speed = SpeedProfile::trapezoidal(c.trip);
  c.imbalance = 0.9;
  c.sheave = GrooveExcitation({{2, 4.53e-3, 0.0}});
  c.drum = GrooveExcitation({{2, 0.18e-3, 0.0}});
  return c;
}

void set_per_step(benchmark::State& state, double steps_per_iteration) {
  state.counters["per_step"] = benchmark::Counter(
      steps_per_iteration, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The whole trip as the daemon runs it: kinematics, tension, excitation, Newmark, output.
void Trip(benchmark::State& state) {
  const CatenaryCase c = paper_case();
  SimulationSettings st;
  st.mode_count = static_cast<int>(state.range(0));
  st.record_series = false;
  long steps = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate_trip(c, st);
    benchmark::DoNotOptimize(r.max_abs_displacement_m);
    steps = r.solver.steps;
    state.counters["sweeps_per_step"] = double(r.solver.sweeps) / double(r.solver.steps);
  }
  set_per_step(state, double(steps));
}
BENCHMARK(Trip)->Arg(16)->Unit(benchmark::kMillisecond);

// Newmark steps alone, while accelerating (every matrix changes every step).
void NewmarkStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const GalerkinBasis basis(n, 43.74, 7.86);
  NewmarkIntegrator nm(basis, 1e-3, 0.0);
  const GrooveExcitation sheave({{2, 4.53e-3, 0.0}});
  nm.start({0, 0.75, 116e3}, {}, {});
  double t = 0;
  for (auto _ : state) {
    t += 1e-3;
    if (t > 12.6) t = 0;  // stay in the acceleration phase
    const double c = 0.75 * t;
    nm.step({c, 0.75, 116e3 - 10 * t}, {}, sheave.at(0.375 * t * t / 2.25, c / 2.25, 0.75 / 2.25));
    benchmark::DoNotOptimize(nm.modal_displacement_at_output_m());
  }
  set_per_step(state, 1);
}
BENCHMARK(NewmarkStep)->Arg(16);

// Baseline: the textbook Newmark step with a dense LU of K_eff every step.
void DenseRefactorBaseline(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const GalerkinBasis basis(n, 43.74, 7.86);
  const double dt = 1e-3, beta = 0.25, gamma = 0.5;
  const Eigen::MatrixXd m = basis.mass();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = q, a = q;
  const GrooveExcitation sheave({{2, 4.53e-3, 0.0}});
  double t = 0;
  for (auto _ : state) {
    t += 1e-3;
    if (t > 12.6) t = 0;
    const double c = 0.75 * t;
    const SpanState s{c, 0.75, 116e3 - 10 * t};
    const Eigen::MatrixXd cm = basis.damping(s, 0.0), k = basis.stiffness(s);
    const Eigen::MatrixXd keff = k + (gamma / (beta * dt)) * cm + m / (beta * dt * dt);
    const Eigen::VectorXd r =
        basis.force(s, {}, sheave.at(0.375 * t * t / 2.25, c / 2.25, 0.75 / 2.25)) +
        m * (q / (beta * dt * dt) + v / (beta * dt) + a) + cm * ((gamma / (beta * dt)) * q + v);
    const Eigen::VectorXd qn = keff.partialPivLu().solve(r);
    const Eigen::VectorXd an = (qn - q) / (beta * dt * dt) - v / (beta * dt) - a;
    v += dt * 0.5 * (a + an);
    q = qn;
    a = an;
    benchmark::DoNotOptimize(q.data());
  }
  set_per_step(state, 1);
}
BENCHMARK(DenseRefactorBaseline)->Arg(16);

// Floor: two dependent dense N x N matrix-vector products per step (2 N^2 multiply-adds).
void ArithmeticFloor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd g = Eigen::MatrixXd::Random(n, n) * 0.01;
  const Eigen::MatrixXd inv = Eigen::MatrixXd::Identity(n, n) + g;
  Eigen::VectorXd x = Eigen::VectorXd::Ones(n), y(n);
  for (auto _ : state) {
    y.noalias() = g * x;
    x.noalias() = inv * y;
    x.array() += 1.0;
    benchmark::DoNotOptimize(x.data());
  }
  set_per_step(state, 1);
}
BENCHMARK(ArithmeticFloor)->Arg(16);

// One trip by the fast trip, the plan (phases, ramp forcing, mode table) made once.
void FastTrip(benchmark::State& state) {
  const CatenaryCase c = paper_case();
  std::string error;
  const auto plan = TripPlan::make(c.hoist, c.trip, 0, c.drum, c.sheave, {}, 0.8, 1.2, &error);
  if (!plan) {
    state.SkipWithError(error.c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(plan->run(0.9).max_abs_displacement_m);
}
BENCHMARK(FastTrip)->Unit(benchmark::kMicrosecond);

// 121 b from 0.8 to 1.2 for catenary 4#, everything included (plan, mode table).
void Curve(benchmark::State& state) {
  CurveRequest r;
  const CatenaryCase c = paper_case();
  r.hoist = c.hoist;
  r.trip = c.trip;
  r.drum = c.drum;
  r.sheave = c.sheave;
  r.imbalances = imbalance_grid(0.8, 1.2, 0.4 / 120);
  r.evaluation = state.range(0) ? TripEvaluation::kNewmark : TripEvaluation::kFast;
  for (auto _ : state) {
    const ResonanceCurve curve = resonance_curve(r);
    if (!curve.ok) state.SkipWithError(curve.message.c_str());
    benchmark::DoNotOptimize(curve.points.data());
  }
  state.counters["points"] = double(r.imbalances.size());
}
BENCHMARK(Curve)->ArgName("newmark")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The paper's fault case (section 4.1): ropes 2#-4# at b ~ 0.9, Table 2's sheave harmonics.
EnvelopeRequest paper_envelope() {
  EnvelopeRequest r;
  r.hoist = paper_hoist();
  r.clear_spacing_m = 0.35;
  r.distance_m = 670;
  r.acceleration_m_per_s2 = 0.75;
  r.deceleration_m_per_s2 = 0.75;
  r.creep_speed_m_per_s = 0.5;
  r.max_speed_m_per_s = 9.47;
  r.speed_step_m_per_s = 0.1;
  r.drum = GrooveExcitation({{2, 0.18e-3, 0.0}});
  const double sheave_mm[4] = {1.2, 2.0, 3.1, 4.53};
  const double band[4][2] = {{1.02, 1.10}, {0.88, 0.94}, {0.87, 0.93}, {0.86, 0.92}};
  for (int k = 0; k < 4; ++k)
    r.catenaries.push_back({k + 1, band[k][0], band[k][1], GrooveExcitation({{2, sheave_mm[k] * 1e-3, 0.0}})});
  r.amplitude_warning_m = 0.15;
  return r;
}

void run_envelope(benchmark::State& state, const EnvelopeRequest& r) {
  long trips = 0;
  for (auto _ : state) {
    const SpeedEnvelope e = speed_envelope(r);
    if (!e.ok) state.SkipWithError(e.message.c_str());
    trips = e.trips;
    benchmark::DoNotOptimize(e.rows.data());
  }
  state.counters["trips"] = double(trips);
  state.counters["per_trip"] = benchmark::Counter(double(trips), benchmark::Counter::kIsIterationInvariantRate |
                                                                      benchmark::Counter::kInvert);
}

void Envelope(benchmark::State& state) { run_envelope(state, paper_envelope()); }
BENCHMARK(Envelope)->Name("Envelope/full")->Unit(benchmark::kMillisecond);

void EnvelopeReduced(benchmark::State& state) {
  EnvelopeRequest r = paper_envelope();
  r.creep_speed_m_per_s = 6.5;
  r.speed_step_m_per_s = 1.0;  // 6.5, 7.5, 8.5, 9.47
  r.advisory_b_from = 0.8;
  r.advisory_b_to = 1.2;
  r.advisory_b_step = 0.05;
  r.evaluation = state.range(0) ? TripEvaluation::kNewmark : TripEvaluation::kFast;
  run_envelope(state, r);
}
BENCHMARK(EnvelopeReduced)->ArgName("newmark")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
