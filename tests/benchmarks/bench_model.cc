// The model's unit of work: one trip of the paper's hoist, N = 16, dt = 1 ms (~83 000 Newmark
// steps). Reported per step, against two baselines measured in the same run:
//  - DenseRefactorBaseline: the textbook step, a dense LU of K_eff every step (what the
//    structured solver avoids);
//  - ArithmeticFloor: two dense 16x16 matrix-vector products per step, the least any solver
//    of a changing gyroscopic system needs (the right-hand side's C q' term and one solve by
//    a precomputed inverse).
// Run: build/tests/benchmarks/bench_model  (README, "Benchmarks").
#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include "catenary/model/simulation.h"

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

}  // namespace

BENCHMARK_MAIN();
