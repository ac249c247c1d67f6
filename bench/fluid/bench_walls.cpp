// Benchmarks of the confining-wall coupling (docs/walls.md "Speed"): one coupled evaluation of
// scenes/tube_capsule.toml's geometry — the unit sphere, icosphere s = 2 (P1, adaptive rule), on
// the axis of the capped tube R = 10/3, x ∈ [−8, 8], spacing 0.5 (1640 nodes), Poiseuille flow
// U_c = 1 — with the wall's no-slip solve
//  - gmres: GMRES with the near-field preconditioner at the server's tolerance 1e-6, warm-started
//    from the previous evaluation's traction (the state before the dense solve);
//  - dense: the completed operator assembled and LU-factorised once at setup, a back-substitution
//    per evaluation (RigidWallOptions::dense_max_nodes).
// The load drifts between evaluations as in a run (a drag-like pull and an axisymmetric normal
// load whose amplitudes change by 1e-3 per evaluation), so the warm start is as good as a time
// step makes it. Counters: wall_iterations per evaluation; velocity_error, the max relative
// difference of the capsule's velocities at the first load from a reference (GMRES on the kFull
// rule to 1e-12, no dense matrix); setup_s and setup_cpu_s, the wall-clock and the process CPU
// time of the construction of the wall solver (the LU here; one thread, so comparable with cpu_time).
// WallSolve/dense: the wall's no-slip solve alone (GMRES warm-started, or the back-substitution).
// Unbounded/s2: the same evaluation without walls, the yardstick.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>

#include "fluid_solver/bim_solver.hpp"
#include "fluid_solver/walls/rigid_wall_solver.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/walls/conduit_meshes.hpp"

namespace {

using namespace capsim;

const geo::Mesh& capsule() {
  static const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  return m;
}

geo::RigidWallMesh tube() { return geo::make_tube({10.0 / 3.0, -8.0, 8.0, true, {0.5, 0.0, 0.0, 0.5}}); }

physics::BackgroundFlow poiseuille() {
  physics::BackgroundFlow f;
  f.kind = physics::FlowKind::kPoiseuille;
  f.centerline_velocity = 1.0;
  f.tube_radius = 10.0 / 3.0;
  return f;
}

fluid::BimOptions capsule_options() {
  fluid::BimOptions o;
  o.quadrature = fluid::QuadratureMode::kAdaptive;
  return o;
}

geo::Points load(int k) {
  const geo::Mesh& m = capsule();
  geo::Points q = geo::Points::Zero(m.num_nodes(), 3);
  q.col(0).setConstant(-0.1 * (1.0 + 1e-3 * k));
  return q + 0.05 * (1.0 - 1e-3 * k) * m.X;
}

std::shared_ptr<const fluid::RigidWallSolver> wall_solver(bool dense, double tolerance, fluid::QuadratureMode mode) {
  fluid::RigidWallOptions o;
  o.quadrature = mode;
  o.tolerance = tolerance;
  o.dense_max_nodes = dense ? 2000 : 0;
  return std::make_shared<const fluid::RigidWallSolver>(tube(), o);
}

const geo::Points& reference_velocity() {
  static const geo::Points v = [] {
    const fluid::BoundaryIntegralSolver s(capsule(), poiseuille(), capsule_options(),
                                          wall_solver(false, 1e-12, fluid::QuadratureMode::kFull));
    return s.evaluate(0.0, capsule().X, load(0)).velocity;
  }();
  return v;
}

void Coupled(benchmark::State& state) {
  const bool dense = state.range(0) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const auto walls = wall_solver(dense, 1e-6, fluid::QuadratureMode::kAdaptive);
  const double setup_cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fluid::BoundaryIntegralSolver solver(capsule(), poiseuille(), capsule_options(), walls);
  const fluid::BimResult first = solver.evaluate(0.0, capsule().X, load(0));  // the cold start, untimed
  int k = 1;
  long iterations = 0;
  for (auto _ : state) {
    const fluid::BimResult r = solver.evaluate(0.0, capsule().X, load(k++));
    iterations += r.wall.iterations;
    benchmark::DoNotOptimize(r.velocity.data());
  }
  const geo::Points& ref = reference_velocity();
  state.counters["wall_nodes"] = walls->num_nodes();
  state.counters["wall_iterations"] = static_cast<double>(iterations) / static_cast<double>(k - 1);
  state.counters["velocity_error"] =
      (first.velocity - ref).rowwise().norm().maxCoeff() / ref.rowwise().norm().maxCoeff();
  state.counters["setup_s"] = setup;
  state.counters["setup_cpu_s"] = setup_cpu;
}
BENCHMARK(Coupled)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(5.0);

// The wall's own solve alone (data g = the capsule's single layer at the wall's nodes is replaced
// by a fixed smooth field), to split the coupled evaluation into the wall solve and the rest.
void WallSolve(benchmark::State& state) {
  const bool dense = state.range(0) == 1;
  const auto walls = wall_solver(dense, 1e-6, fluid::QuadratureMode::kAdaptive);
  const geo::Points& Y = walls->nodes();
  geo::Points g = geo::Points::Zero(Y.rows(), 3);
  g.col(0) = (-0.1 * Y.col(0).array().square()).exp() * 0.01;  // a bump under the capsule
  geo::Points f = walls->solve(g).traction;
  int k = 0;
  long iterations = 0;
  for (auto _ : state) {
    const fluid::RigidWallResult r = walls->solve(g * (1.0 + 1e-3 * ++k), f);
    iterations += r.iterations;
    f = r.traction;
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["wall_iterations"] = static_cast<double>(iterations) / k;
}
BENCHMARK(WallSolve)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void Unbounded(benchmark::State& state) {
  const fluid::BoundaryIntegralSolver solver(capsule(), poiseuille(), capsule_options());
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(solver.evaluate(0.0, capsule().X, load(k++)).velocity.data());
}
BENCHMARK(Unbounded)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
