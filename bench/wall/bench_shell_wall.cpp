// Cost of one warm shell-wall evaluation (wall.model = "shell": Newton on the rotations, then
// the load solve) against the membrane evaluation of the same mesh and positions, the
// measurement of issue 17's first target: a unit sphere stretched by diag(1.1, 0.95, 0.97) is
// evaluated once (its converged directors are the state), then the positions are scaled by
// 1.001 and evaluated from that state. BM_ShellStage is a time-stepping stage instead: the
// same state moved by a shear displacement 0.002 (y, 0, 0), as one step of γ̇Δt = 0.002 does,
// so that the rotations change. NH, G_s = 1, α = 0.01; the second argument is the mass matrix
// of both walls (0: consistent, the libraries' default; 1: row-sum, the scene's P1 default).
// Run: build/bin/bench_shell_wall [--benchmark_filter=...]; OMP_NUM_THREADS sets the threads.
#include <benchmark/benchmark.h>

#include "shell_solver/membrane_solver.hpp"
#include "shell_solver/shell_wall_solver.hpp"
#include "tests/unit/wall/wall_test_mesh.hpp"

namespace {

using namespace capsim;

geo::Points stretched(const geo::Points& X, double scale) {
  const Eigen::Vector3d d(1.1, 0.95, 0.97);
  return (X * d.asDiagonal()) * scale;
}

geo::Points sheared(const geo::Points& X) {
  geo::Points x = stretched(X, 1.0);
  x.col(0) += 0.002 * x.col(1);
  return x;
}

void run_shell(benchmark::State& state, bool stage) {
  const geo::Mesh mesh = wall::testing::icosphere(static_cast<int>(state.range(0)));
  wall::ShellWallOptions o;
  o.lumped_mass = state.range(1) != 0;
  const wall::ShellWallSolver solver(mesh, o);
  const wall::ShellWallResult first = solver.evaluate(stretched(mesh.X, 1.0));
  if (first.status != wall::WallStatus::kOk) state.SkipWithError(first.message.c_str());
  const geo::Points x = stage ? sheared(mesh.X) : stretched(mesh.X, 1.001);
  int iterations = 0;
  for (auto _ : state) {
    wall::ShellWallResult r = solver.evaluate(x, first.directors);
    iterations = r.newton_iterations;
    benchmark::DoNotOptimize(r.load.data());
  }
  state.counters["nodes"] = mesh.num_nodes();
  state.counters["newton"] = iterations;
}

void BM_ShellWarm(benchmark::State& state) { run_shell(state, false); }
void BM_ShellStage(benchmark::State& state) { run_shell(state, true); }

void BM_MembraneSame(benchmark::State& state) {
  const geo::Mesh mesh = wall::testing::icosphere(static_cast<int>(state.range(0)));
  wall::MembraneOptions o;
  o.lumped_mass = state.range(1) != 0;
  const wall::MembraneSolver solver(mesh, o);
  const geo::Points x = stretched(mesh.X, 1.001);
  for (auto _ : state) {
    wall::MembraneResult r = solver.evaluate(x);
    benchmark::DoNotOptimize(r.load.data());
  }
  state.counters["nodes"] = mesh.num_nodes();
}

BENCHMARK(BM_ShellWarm)->ArgsProduct({{4, 5}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShellStage)->ArgsProduct({{4, 5}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MembraneSame)->ArgsProduct({{4, 5}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
