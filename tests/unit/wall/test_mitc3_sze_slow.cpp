// Verify the long part of the Sze, Liu & Lo 2004 (Finite Elem. Anal. Des. 40) comparison of the
// geometrically nonlinear MITC3 shell: on the slit annular plate the path rises towards the
// published one from N = 8 to N = 16 (convergence from below, as a locking element must: plain
// MITC3 locks at h/t ≈ 17, N = 8, see docs/validation.md), and at N = 16 W_A and W_B are below
// the published values by at most 3 % at every tabulated point λ = 0.1 … 1 (measured W_A
// −1.25 … −2.12 %, W_B −1.01 … −1.67 %). The ordinary suite checks the plate at N = 12 within
// 4.5 % and the hemisphere's N = 16, 32 extrapolation (test_mitc3_sze_published.cpp).
// `slow` label: N = 8 and 16, 2–4 min on one core.
#include <gtest/gtest.h>

#include <cmath>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"
#include "tests/unit/wall/sze_published_path.hpp"

namespace capsim::wall {
namespace {

// One benchmark with 10 load steps; prints the end values of its two path quantities.
BenchmarkResult run_path(const std::string& name, int n) {
  BenchmarkOptions o;
  o.n = n;
  o.steps = 10;
  const BenchmarkResult r = run_benchmark(name, o);
  const PathPoint& end = r.path.empty() ? PathPoint{} : r.path.back();
  std::printf("%s N = %d: %s %.4f, %s %.4f (Sze et al. %.3f, %.3f), %zu increments, %d Newton iterations, %.1f s, %s\n",
              name.c_str(), n, r.path_names[0].c_str(), end.values.empty() ? NAN : end.values[0],
              r.path_names[1].c_str(), end.values.empty() ? NAN : end.values[1],
              end.reference.empty() ? NAN : end.reference[0], end.reference.empty() ? NAN : end.reference[1],
              r.path.size(), r.newton_iterations, r.seconds, r.status.c_str());
  return r;
}

TEST(Mitc3SzeSlow, SlitAnnularPlateRisesTowardsThePublishedPathFromN8ToN16) {
  const BenchmarkResult r8 = run_path("slit-annular-plate", 8), r16 = run_path("slit-annular-plate", 16);
  ASSERT_EQ(r8.status, "ok");
  ASSERT_EQ(r16.status, "ok");
  const double wa8 = r8.path.back().values[0], wa16 = r16.path.back().values[0];
  EXPECT_GT(wa16, wa8);
  EXPECT_GT(r16.value, r8.value);
  EXPECT_GE(expect_below_published_path(r16, 0.03), 10);  // --steps 10: λ = 0.1 … 1 all tabulated
  // Newton converged at every increment, in a bounded number of iterations.
  EXPECT_LE(r16.newton_iterations, 30 * static_cast<int>(r16.path.size()));
}

}  // namespace
}  // namespace capsim::wall
