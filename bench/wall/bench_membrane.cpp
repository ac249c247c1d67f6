// Cost of one membrane wall evaluation (energy, ∂W/∂x, tensions and the load solve M q = ∂W/∂x)
// against mesh size, for P1 with the consistent (CHOLMOD) and lumped mass, and for P2.
// Run: build/bin/bench_membrane [--benchmark_filter=...]; OMP_NUM_THREADS sets the threads.
#include <benchmark/benchmark.h>

#include "shell_solver/membrane_solver.hpp"
#include "tests/unit/wall/wall_test_mesh.hpp"

namespace {

using namespace capsim;

void run(benchmark::State& state, int order, bool lumped) {
  const int s = static_cast<int>(state.range(0));
  const geo::Mesh mesh = order == 1 ? wall::testing::icosphere(s) : wall::testing::icosphere_p2(s);
  wall::MembraneOptions o;
  o.mass = lumped ? wall::MassMatrix::kRowSum : wall::MassMatrix::kConsistent;
  const wall::MembraneSolver solver(mesh, o);
  const geo::Points x = wall::testing::deform(mesh.X);
  for (auto _ : state) {
    wall::MembraneResult r = solver.evaluate(x);
    benchmark::DoNotOptimize(r.load.data());
  }
  state.counters["elements"] = mesh.num_elements();
  state.counters["nodes"] = mesh.num_nodes();
}

void BM_P1Consistent(benchmark::State& s) { run(s, 1, false); }
void BM_P1Lumped(benchmark::State& s) { run(s, 1, true); }
void BM_P2Consistent(benchmark::State& s) { run(s, 2, false); }

BENCHMARK(BM_P1Consistent)->DenseRange(3, 5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_P1Lumped)->DenseRange(3, 5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_P2Consistent)->DenseRange(3, 4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
