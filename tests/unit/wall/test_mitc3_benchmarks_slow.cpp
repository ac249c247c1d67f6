// Verify that on fine meshes (N = 64) the MITC3 and MITC3+ shells reach the four MacNeal–Harder / Kirchhoff
// references to 1%, and that the thin-plate stiffening (t/a = 1e-4) disappears under mesh
// refinement of plain MITC3 (N = 32, 64, 128). References as in test_mitc3_benchmarks.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"

namespace capsim::wall {
namespace {

double normalized(const std::string& name, int n, double thickness = 0.0, Mitc3Variant v = Mitc3Variant::kMitc3) {
  BenchmarkOptions o;
  o.n = n;
  o.thickness = thickness;
  o.element = v;
  const BenchmarkResult r = run_benchmark(name, o);
  EXPECT_EQ(r.status, "ok") << name;
  std::printf("%-7s %-20s N = %3d  t = %-8g normalized = %.5f  dofs = %6d  %.3f s\n", r.element.c_str(), name.c_str(),
              n, r.thickness, r.normalized, r.dofs, r.seconds);
  return r.normalized;
}

TEST(Mitc3BenchmarksSlow, FineMeshesReachTheReferences) {
  // The four linear problems (benchmark_names() also lists the nonlinear ones, which at N = 64
  // would take an hour: the slit plate's N = 32 alone is 9 minutes).
  for (const std::string name : {"scordelis-lo", "pinched-cylinder", "pinched-hemisphere", "clamped-plate"}) {
    EXPECT_NEAR(normalized(name, 64), 1.0, 0.01) << name;
    EXPECT_NEAR(normalized(name, 64, 0.0, Mitc3Variant::kMitc3Plus), 1.0, 0.01) << name;
  }
}

TEST(Mitc3BenchmarksSlow, ThinPlateLockingVanishesUnderRefinement) {
  const double n32 = normalized("clamped-plate", 32, 1e-4), n64 = normalized("clamped-plate", 64, 1e-4);
  const double n128 = normalized("clamped-plate", 128, 1e-4);
  EXPECT_LT(n32, n64);
  EXPECT_LT(n64, n128);
  EXPECT_NEAR(n128, 1.0, 0.01);
}

}  // namespace
}  // namespace capsim::wall
