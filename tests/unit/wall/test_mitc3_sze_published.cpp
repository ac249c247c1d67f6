// Verify, in the ordinary suite, the geometrically nonlinear MITC3 shell against the published
// load paths of Sze, Liu & Lo 2004 ("Popular benchmark problems for geometric nonlinear analysis
// of shells", Finite Elem. Anal. Des. 40, 1551–1569; ABAQUS S4R on fixed meshes, tabulated in
// NonlinearBenchmarkProblem::reference_path with their provenance, docs/validation.md):
// - slit annular plate at N = 12, every tabulated point of the path (λ = 0.1 … 1): W_A and W_B
//   below the published values by at most 4.5 % (measured at N = 12, `capsim-shell benchmark
//   slit-annular-plate --n 12 --steps 10 --json`: W_A −2.49 … −3.67 %, W_B −2.03 … −2.92 %;
//   plain MITC3 converges from below, and the order-2 extrapolation of N = 16, 32 is itself
//   0.1–0.2 % below the published path, so above it would be a defect too). N = 12 instead of
//   16 keeps the CI suite short (N = 16 costs about twice as much); the N = 16 check within 3 %
//   is under the `slow` label (test_mitc3_sze_slow.cpp);
// - hemisphere with an 18° hole: the order-2 Richardson extrapolation of N = 16 and 32 at every
//   tabulated point (λ = 0.1 … 1) within 1.5 % of the published u_A and −v_B (measured: u_A
//   +0.6 … +1.3 %, the largest at λ = 0.1; −v_B −0.3 … +0.4 %), with N = 32 above N = 16
//   (convergence from below; N = 16 alone is 7–13 % low, the locking of plain MITC3).
// The two run as separate CTest tests (SHARDS in CMakeLists.txt), in parallel under ctest -j2.
#include <gtest/gtest.h>

#include <cmath>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"
#include "tests/unit/wall/sze_published_path.hpp"

namespace capsim::wall {
namespace {

BenchmarkResult run_path(const std::string& name, int n) {
  BenchmarkOptions o;
  o.n = n;
  o.steps = 10;
  const BenchmarkResult r = run_benchmark(name, o);
  std::printf("%s N = %d: %zu increments, %d Newton iterations, %.1f s, %s\n", name.c_str(), n, r.path.size(),
              r.newton_iterations, r.seconds, r.status.c_str());
  return r;
}

TEST(Mitc3SzePublished, SlitAnnularPlateAtN12FollowsThePublishedPathFromBelow) {
  const BenchmarkResult r = run_path("slit-annular-plate", 12);
  ASSERT_EQ(r.status, "ok");
  const int compared = expect_below_published_path(r, 0.045);
  EXPECT_GE(compared, 10);  // --steps 10: λ = 0.1, 0.2, …, 1 are all tabulated (0.15 is on the path too)
}

TEST(Mitc3SzePublished, HemisphereExtrapolatedFromN16And32FollowsThePublishedPath) {
  const BenchmarkResult a = run_path("hemisphere-nonlinear", 16), b = run_path("hemisphere-nonlinear", 32);
  ASSERT_EQ(a.status, "ok");
  ASSERT_EQ(b.status, "ok");
  int compared = 0;
  for (const PathPoint& fine : b.path) {
    if (fine.reference.empty()) continue;
    const PathPoint* coarse = nullptr;
    for (const PathPoint& pt : a.path)
      if (std::abs(pt.load_fraction - fine.load_fraction) < 1e-12) coarse = &pt;
    ASSERT_NE(coarse, nullptr) << fine.load_fraction;
    for (size_t q = 0; q < fine.values.size(); ++q) {
      const double extrapolated = fine.values[q] + (fine.values[q] - coarse->values[q]) / 3.0;
      const double dev = extrapolated / fine.reference[q] - 1.0;
      std::printf("  lambda %.1f %s: N=16 %.4f, N=32 %.4f, extrapolated %.4f, Sze %.3f, %+.2f %%\n", fine.load_fraction,
                  b.path_names[q].c_str(), coarse->values[q], fine.values[q], extrapolated, fine.reference[q],
                  100 * dev);
      EXPECT_NEAR(dev, 0.0, 0.015) << b.path_names[q] << " at " << fine.load_fraction;
      EXPECT_GT(fine.values[q], coarse->values[q]);
    }
    ++compared;
  }
  EXPECT_GE(compared, 10);
}

}  // namespace
}  // namespace capsim::wall
