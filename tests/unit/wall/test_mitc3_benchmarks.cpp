// Verify that the MITC3 and MITC3+ shells converge on the four MacNeal–Harder linear benchmarks
// (Scordelis–Lo roof 0.3024, pinched cylinder with diaphragms 1.8248e-5, pinched hemisphere
// with an 18° hole 0.094: MacNeal & Harder 1985, Finite Elem. Anal. Des. 1, 3–20; clamped
// square plate 0.00126532 q a⁴/D: Timoshenko & Woinowsky-Krieger 1959, Table 35) at the
// displacement order O(h²), that MITC3+ does not lock as the plate gets thin at a fixed mesh,
// and how plain MITC3 does.
// Coarse meshes (N ≤ 32) here; N = 64 and the thin-plate refinement under the `slow` label
// (tests/unit/wall/test_mitc3_benchmarks_slow.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"

namespace capsim::wall {
namespace {

constexpr Mitc3Variant kPlain = Mitc3Variant::kMitc3;
constexpr Mitc3Variant kPlus = Mitc3Variant::kMitc3Plus;

double normalized(const std::string& name, int n, double thickness = 0.0, Mitc3Variant v = kPlain) {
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

double rate(double e_coarse, double e_fine) { return std::log(std::abs(e_coarse) / std::abs(e_fine)) / std::log(2.0); }

// Observed order between N = n and 2n of the error against the published reference; the
// published values are themselves ~0.5% from the converged shell solutions (Scordelis–Lo:
// 0.3024 vs deep-shell 0.3006-0.3086 depending on the theory), so the finest N is chosen where
// the discretisation error still dominates.
TEST(Mitc3Benchmarks, ScordelisLoConvergesAtSecondOrder) {
  const double e8 = 1 - normalized("scordelis-lo", 8), e16 = 1 - normalized("scordelis-lo", 16);
  const double e32 = 1 - normalized("scordelis-lo", 32);
  EXPECT_GT(rate(e8, e16), 1.5);
  EXPECT_GT(rate(e16, e32), 1.5);
  // Against the published 0.3024 at N = 32: measured 1.66 % below (docs/validation.md table).
  EXPECT_GT(e32, 0.0);
  EXPECT_LT(e32, 0.02);
}

TEST(Mitc3Benchmarks, PinchedCylinderConvergesAtSecondOrder) {
  const double e16 = 1 - normalized("pinched-cylinder", 16), e32 = 1 - normalized("pinched-cylinder", 32);
  EXPECT_GT(rate(e16, e32), 1.8);
  // Against the published 1.8248e-5 at N = 32: measured 4.86 % below.
  EXPECT_GT(e32, 0.0);
  EXPECT_LT(e32, 0.06);
}

TEST(Mitc3Benchmarks, PinchedHemisphereConvergesAtSecondOrder) {
  const double e16 = 1 - normalized("pinched-hemisphere", 16), e32 = 1 - normalized("pinched-hemisphere", 32);
  EXPECT_GT(rate(e16, e32), 1.8);
  // Against the published 0.094 at N = 32: measured 2.36 % below.
  EXPECT_GT(e32, 0.0);
  EXPECT_LT(e32, 0.03);
}

TEST(Mitc3Benchmarks, ClampedPlateConvergesToKirchhoff) {
  // a/t = 100: the Reissner–Mindlin solution is within ~0.3% of Kirchhoff's.
  const double e4 = 1 - normalized("clamped-plate", 4), e8 = 1 - normalized("clamped-plate", 8);
  const double e16 = 1 - normalized("clamped-plate", 16);
  EXPECT_GT(rate(e4, e8), 1.8);
  EXPECT_GT(rate(e8, e16), 1.8);
  EXPECT_LT(std::abs(e16), 0.005);
}

TEST(Mitc3Benchmarks, ClampedPlateAcrossThicknessAtFixedMesh) {
  // N = 16: thick plate (t/a = 0.1) deflects more than Kirchhoff by its shear deformation; at
  // t/a = 1e-2 the normalised deflection is 1 to 0.3%. Thinner, MITC3 stiffens (the known
  // residual shear locking of the 3-node element, Lee, Jeon, Lee & Bathe 2015, Comput.
  // Struct. 153): the stiffening is governed by h/t and vanishes under refinement, see the
  // slow test and docs/validation.md.
  const double thick = normalized("clamped-plate", 16, 0.1);
  EXPECT_GT(thick, 1.1);
  EXPECT_LT(thick, 1.3);
  EXPECT_NEAR(normalized("clamped-plate", 16, 1e-2), 1.0, 0.005);
  const double t3 = normalized("clamped-plate", 16, 1e-3), t4 = normalized("clamped-plate", 16, 1e-4);
  EXPECT_GT(t3, 0.8);
  EXPECT_LT(t4, t3);  // records the locking trend; a lock-free element would give ~1 here
}

TEST(Mitc3Benchmarks, Mitc3PlusConverges) {
  const double s16 = 1 - normalized("scordelis-lo", 16, 0, kPlus), s32 = 1 - normalized("scordelis-lo", 32, 0, kPlus);
  EXPECT_GT(rate(s16, s32), 1.5);
  EXPECT_LT(std::abs(s32), 0.02);
  const double c16 = 1 - normalized("pinched-cylinder", 16, 0, kPlus);
  const double c32 = 1 - normalized("pinched-cylinder", 32, 0, kPlus);
  EXPECT_GT(rate(c16, c32), 1.8);
  EXPECT_LT(std::abs(c32), 0.035);
  // Hemisphere: MITC3+ is within 2% from N = 8 on; the remaining ~1% is the gap between the
  // published 0.094 and the converged shell solution (~0.0932, MITC3 at N = 64, slow test).
  for (int n : {8, 16, 32}) EXPECT_NEAR(normalized("pinched-hemisphere", n, 0, kPlus), 0.99, 0.012);
  const double p4 = 1 - normalized("clamped-plate", 4, 0, kPlus), p8 = 1 - normalized("clamped-plate", 8, 0, kPlus);
  EXPECT_GT(rate(p4, p8), 1.8);
}

TEST(Mitc3Benchmarks, Mitc3PlusDoesNotLockAsThePlateGetsThin) {
  // Fixed mesh N = 16, t/a from 1e-1 to 1e-4: normalised deflection stays at 1 to 0.3% once the
  // plate is thin (t/a ≤ 1e-2); the thick plate adds its Reissner–Mindlin shear deflection.
  const double thick = normalized("clamped-plate", 16, 0.1, kPlus);
  EXPECT_GT(thick, 1.1);
  EXPECT_LT(thick, 1.3);
  for (double t : {1e-2, 1e-3, 1e-4}) EXPECT_NEAR(normalized("clamped-plate", 16, t, kPlus), 1.0, 0.003) << t;
  // Coarser still (N = 8): within 1%.
  EXPECT_NEAR(normalized("clamped-plate", 8, 1e-4, kPlus), 1.0, 0.01);
}

TEST(Mitc3Benchmarks, ThicknessOverrideScalesTheLoadOfBendingDominatedCases) {
  // Load ∝ t³ keeps the inextensional (bending) response O(1): normalised values at t and t/10 agree.
  EXPECT_NEAR(normalized("pinched-hemisphere", 16, 0.04), normalized("pinched-hemisphere", 16), 1e-12);
  EXPECT_GT(normalized("pinched-hemisphere", 32, 0.004), 0.5);                 // MITC3: stiff
  EXPECT_NEAR(normalized("pinched-hemisphere", 16, 0.004, kPlus), 1.0, 0.03);  // MITC3+: not
}

TEST(Mitc3Benchmarks, UnknownNameIsRejected) {
  EXPECT_THROW(run_benchmark("no-such", BenchmarkOptions{}), std::invalid_argument);
  BenchmarkOptions o;
  o.n = 0;
  EXPECT_THROW(run_benchmark("clamped-plate", o), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
