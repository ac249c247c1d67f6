// Cost of one warm shell-wall evaluation (wall.model = "shell": Newton on the rotations, then
// the load solve) against the membrane evaluation of the same mesh and positions, the
// measurement of docs/performance.md's "Shell wall evaluation": a unit sphere stretched by
// diag(1.1, 0.95, 0.97) is evaluated once (its converged directors are the state), then the positions are scaled by
// 1.001 and evaluated from that state. BM_ShellStage is a time-stepping stage instead: the
// same state moved by a shear displacement 0.002 (y, 0, 0), as one step of γ̇Δt = 0.002 does,
// so that the rotations change. NH, G_s = 1, α = 0.01; the second argument is the mass matrix
// of both walls (0: consistent, the libraries' default; 1: row-sum, the scene's P1 default).
// BM_BendingElements is one pass of the bending–shear elements over the s = 5 mesh at the warm
// state (20 480 elements, no assembly): the argument picks the kernel, 0/1 the reference
// mitc3_bending_shear with the rotation tangent / without a tangent, 2/3 the closed form the
// solver uses (mitc3_rotation_response) with / without it.
// Run: build/bin/bench_shell_wall [--benchmark_filter=...]; OMP_NUM_THREADS sets the threads.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "shell_solver/elements/mitc3.hpp"
#include "shell_solver/elements/mitc3_rotations.hpp"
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
  o.mass = state.range(1) != 0 ? wall::MassMatrix::kRowSum : wall::MassMatrix::kConsistent;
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
  o.mass = state.range(1) != 0 ? wall::MassMatrix::kRowSum : wall::MassMatrix::kConsistent;
  const wall::MembraneSolver solver(mesh, o);
  const geo::Points x = stretched(mesh.X, 1.001);
  for (auto _ : state) {
    wall::MembraneResult r = solver.evaluate(x);
    benchmark::DoNotOptimize(r.load.data());
  }
  state.counters["nodes"] = mesh.num_nodes();
}

void BM_BendingElements(benchmark::State& state) {
  const geo::Mesh mesh = wall::testing::icosphere(5);
  const wall::ShellWallOptions o;
  const wall::ShellWallSolver solver(mesh, o);
  const wall::ShellWallResult first = solver.evaluate(stretched(mesh.X, 1.0));
  const geo::Points x = stretched(mesh.X, 1.001);
  wall::Mitc3Material material;  // as ShellWallSolver builds it (G = G_s/α, E = 2G(1+ν))
  material.thickness = o.thickness;
  material.poisson = o.poisson;
  material.young = 2.0 * (o.shear_modulus / o.thickness) * (1.0 + o.poisson);
  material.shear_factor = o.shear_factor;
  material.variant = wall::Mitc3Variant::kMitc3;
  const int ne = static_cast<int>(mesh.T.rows());
  std::vector<wall::Mitc3BendingReference> ref(ne);
  std::vector<wall::Mitc3Geometry> cur(ne);
  for (int e = 0; e < ne; ++e) {
    wall::Mitc3Geometry g;
    for (int a = 0; a < 3; ++a) {
      const int i = mesh.T(e, a);
      g.X[a] = mesh.X.row(i).transpose();
      g.frame[a] = wall::make_director_frame(solver.reference_directors().row(i).transpose());
      cur[e].X[a] = x.row(i).transpose();
      cur[e].frame[a] = wall::make_director_frame(first.directors.row(i).transpose());
    }
    ref[e] = wall::mitc3_bending_reference(g, o.thickness);
  }
  const int kind = static_cast<int>(state.range(0));
  std::vector<wall::Mitc3NonlinearResponse> reference(kind < 2 ? ne : 0);
  std::vector<wall::Mitc3RotationResponse> closed(kind < 2 ? 0 : ne);
  const auto tangent = kind == 0 ? wall::Mitc3Tangent::kRotations : wall::Mitc3Tangent::kNone;
  for (auto _ : state) {
    for (int e = 0; e < ne; ++e) {
      if (kind < 2)
        wall::mitc3_bending_shear(ref[e], cur[e], material, tangent, reference[e]);
      else
        wall::mitc3_rotation_response(ref[e], cur[e], material, kind == 2, closed[e]);
    }
    benchmark::ClobberMemory();
  }
  state.counters["elements"] = ne;
}

// On the shared machine a repetition's time is its compute plus its waits for a core: the
// minimum over repetitions (`_min`) is the one least inflated by the load.
double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_ShellWarm)
    ->ArgsProduct({{4, 5}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);
BENCHMARK(BM_ShellStage)
    ->ArgsProduct({{4, 5}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);
BENCHMARK(BM_MembraneSame)
    ->ArgsProduct({{4, 5}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);
BENCHMARK(BM_BendingElements)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

}  // namespace

BENCHMARK_MAIN();
