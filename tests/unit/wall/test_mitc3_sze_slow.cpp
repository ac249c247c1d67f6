// Verify the geometrically nonlinear MITC3 shell against the published end point of the Sze,
// Liu & Lo 2004 (Finite Elem. Anal. Des. 40) slit annular plate: lifting line force
// q_max = 0.8 on one side of the slit, the other clamped; W_A = 13.891 (inner radius) and
// W_B = 17.528 (outer radius) at q_max (ABAQUS S4R, 6×30 mesh, itself not mesh-converged).
// Plain MITC3 locks at h/t ≈ 17 (N = 8, see docs/validation.md), so the comparison is made at
// N = 16 (h/t ≈ 8), where it is within 3%, with the deflection increasing towards the reference
// from N = 8 (convergence from below, as a locking element must). `slow` label: 2–4 min on one core.
#include <gtest/gtest.h>

#include <cmath>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"

namespace capsim::wall {
namespace {

BenchmarkResult slit(int n) {
  BenchmarkOptions o;
  o.n = n;
  o.steps = 10;
  const BenchmarkResult r = run_benchmark("slit-annular-plate", o);
  std::printf("slit-annular-plate N = %d: W_A %.4f W_B %.4f (Sze et al. 13.891, 17.528), %zu increments, %d Newton "
              "iterations, %.1f s, %s\n",
              n, r.path.empty() ? NAN : r.path.back().values[0], r.value, r.path.size(), r.newton_iterations,
              r.seconds, r.status.c_str());
  return r;
}

TEST(Mitc3SzeSlow, SlitAnnularPlateMatchesSzeLiuLo) {
  const BenchmarkResult r8 = slit(8), r16 = slit(16);
  ASSERT_EQ(r8.status, "ok");
  ASSERT_EQ(r16.status, "ok");
  const double wa8 = r8.path.back().values[0], wa16 = r16.path.back().values[0];
  EXPECT_NEAR(wa16 / 13.891, 1.0, 0.03);
  EXPECT_NEAR(r16.value / 17.528, 1.0, 0.03);
  EXPECT_GT(wa16, wa8);
  EXPECT_GT(r16.value, r8.value);
  // Newton converged at every increment, in a bounded number of iterations.
  EXPECT_LE(r16.newton_iterations, 30 * static_cast<int>(r16.path.size()));
}

}  // namespace
}  // namespace capsim::wall
