// Verify the geometrically nonlinear MITC3 shell on the Sze, Liu & Lo 2004 (Finite Elem. Anal.
// Des. 40) benchmarks at coarse meshes: Newton converges at every load increment of the slit
// annular plate and of the pinched hemisphere with a hole, the load paths are monotone, and
// the end state does not depend on the load steps (a conservative problem on a stable branch);
// and that in the thin limit at small loads the nonlinear element gives the linear MITC3
// solution (same locking, same answer) on a flat plate and a curved shell. The comparison with
// the published curves on refined meshes is under the `slow` label (test_mitc3_sze_slow.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"
#include "shell_solver/benchmarks/load_stepping.hpp"
#include "shell_solver/nonlinear_shell.hpp"

namespace capsim::wall {
namespace {

BenchmarkResult run(const std::string& name, int n, int steps) {
  BenchmarkOptions o;
  o.n = n;
  o.steps = steps;
  const BenchmarkResult r = run_benchmark(name, o);
  std::printf("%s N = %d steps = %d: end values %.6f %.6f, %zu increments, %d Newton iterations, %.2f s, %s\n",
              name.c_str(), n, steps, r.path.empty() ? NAN : r.path.back().values[0],
              r.path.empty() ? NAN : r.path.back().values[1], r.path.size(), r.newton_iterations, r.seconds,
              r.status.c_str());
  return r;
}

void expect_monotone(const BenchmarkResult& r) {
  for (size_t k = 1; k < r.path.size(); ++k) {
    EXPECT_GT(r.path[k].load_fraction, r.path[k - 1].load_fraction);
    for (size_t q = 0; q < r.path[k].values.size(); ++q) EXPECT_GT(r.path[k].values[q], r.path[k - 1].values[q]);
  }
}

TEST(Mitc3Sze, SlitAnnularPlateConvergesAtEveryStepAndIsStepIndependent) {
  const BenchmarkResult a = run("slit-annular-plate", 2, 5), b = run("slit-annular-plate", 2, 10);
  ASSERT_EQ(a.status, "ok");
  ASSERT_EQ(b.status, "ok");
  EXPECT_NEAR(b.path.back().load_fraction, 1.0, 1e-14);
  expect_monotone(b);
  // Outer edge lifts more than the inner one (the loaded edge twists), both of order 10.
  EXPECT_GT(b.value, b.path.back().values[0]);
  EXPECT_GT(b.path.back().values[0], 5.0);
  EXPECT_NEAR(a.value, b.value, 1e-6 * b.value);
  EXPECT_NEAR(a.path.back().values[0], b.path.back().values[0], 1e-6 * b.value);
}

TEST(Mitc3Sze, HemisphereConvergesAtEveryStep) {
  const BenchmarkResult a = run("hemisphere-nonlinear", 4, 5), b = run("hemisphere-nonlinear", 4, 10);
  ASSERT_EQ(a.status, "ok");
  ASSERT_EQ(b.status, "ok");
  expect_monotone(b);
  EXPECT_NEAR(a.value, b.value, 1e-6 * std::abs(b.value));
  EXPECT_NEAR(a.path.back().values[1], b.path.back().values[1], 1e-6 * std::abs(b.value));
}

// Follow the load path of a linear benchmark problem up to s times its load (`steps`
// increments); returns the reported displacement divided by s, to compare with the linear one.
double nonlinear_over_load(const BenchmarkProblem& p, double s, int steps, double tolerance = 1e-9) {
  ShellConfiguration cur = ShellConfiguration::reference(p.model);
  LoadSteppingOptions o;
  o.steps = steps;
  o.newton.tolerance = tolerance;
  if (steps == 1) o.first_increment = 1.0;  // small loads: one Newton solve
  const Eigen::VectorXd f = s * p.load;
  const LoadSteppingResult r = follow_load_path(
      p.model, cur, p.constraints,
      [&](double lambda) -> LoadFunction {
        return [g = Eigen::VectorXd(lambda * f)](const ShellConfiguration&) { return g; };
      },
      [](double, const ShellConfiguration&, const NewtonResult& nr) {
        std::printf("  Newton: %d iterations, relative residual %.2e\n", nr.iterations, nr.residual);
      },
      o);
  EXPECT_TRUE(r.ok) << r.message;
  const int node = p.output_dof / 5, comp = p.output_dof % 5;
  return p.output_sign * (cur.x(node, comp) - p.model.X(node, comp)) / s;
}

double linear_value(const BenchmarkProblem& p) {
  const LinearSolveResult s = solve_linear_static(assemble_mitc3_stiffness(p.model), p.load, p.constraints);
  EXPECT_TRUE(s.status.ok());
  return p.output_sign * s.u(p.output_dof);
}

// At a load that moves the shell by 1e-3 of its thickness (geometric nonlinearity ~1e-6; much
// smaller loads hit the round-off floor of the Green–Lagrange strains, ~1e-16/strain) the
// nonlinear element must reproduce the linear MITC3 answer, locking included (N = 8: plate at
// a/t = 1000 normalised 0.22, hemisphere at R/t = 2500 0.006), to 1e-5; at a load that moves
// the hemisphere by ~10 thicknesses it must not (the check can fail). The plate at a/t = 10⁴ is
// left out: there the residual's round-off floor (~1e-3 relative at w = 1e-3 t) is above what
// solve_newton accepts.
// Plain MITC3 problem `make` at thickness t, N = 8: its linear value, and the nonlinear
// element's at a load moving it by 1e-3 t (checked equal to 1e-5 relative).
template <class Make>
std::pair<BenchmarkProblem, double> small_load_matches_linear(const char* label, Make make, double t) {
  BenchmarkOptions o;
  o.n = 8;
  o.thickness = t;
  o.element = Mitc3Variant::kMitc3;
  BenchmarkProblem p = make(o);
  const double lin = linear_value(p), nl = nonlinear_over_load(p, 1e-3 * t / lin, 1, 1e-6);
  std::printf("%s t = %g: linear %.8e (normalised %.4f), nonlinear/load %.8e\n", label, t, lin, lin / p.reference, nl);
  EXPECT_NEAR(nl, lin, 1e-5 * lin) << label << " t = " << t;
  return {std::move(p), lin};
}

TEST(Mitc3Sze, ThinLimitAtSmallLoadEqualsLinearMitc3) {
  const auto [plate, plate_lin] = small_load_matches_linear("clamped plate", make_clamped_plate, 1e-3);
  EXPECT_LT(plate_lin / plate.reference, 0.5);  // locked: the comparison is in the locking regime
  (void)small_load_matches_linear("hemisphere", make_pinched_hemisphere, 0.004);
  const auto [hemi, lin] = small_load_matches_linear("hemisphere", make_pinched_hemisphere, 0.04);
  const double nl_large = nonlinear_over_load(hemi, 10 * 0.04 / lin, 5);
  std::printf("  at 10 t: nonlinear/load %.8e\n", nl_large);
  EXPECT_GT(std::abs(nl_large - lin), 1e-2 * lin);  // 2% at N = 8
}

TEST(Mitc3Sze, LoadSteppingRejectsBadOptions) {
  LoadSteppingOptions o;
  o.steps = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.steps = 4;
  o.max_halvings = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.max_halvings = 2;
  o.first_increment = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.first_increment = 1.5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
