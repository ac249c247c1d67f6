// Verify the thin-shell capsule wall (seed section 2.3.4, 3.3; ShellWallSolver): rigid motions
// of the reference give zero energy and load whatever the starting directors; the nodal force
// R_s is the derivative of the reduced energy W(x, θ(x)) (central finite differences); the
// Newton on the rotations converges quadratically (Eq. 3.19–3.22); the loads tend to the
// membrane ones as α → 0, at order α²; and under inflation x = λX (section 4.1) the bending
// energy equals the analytic one of a sphere whose curvature changes from 1 to 1/λ, and the
// pressure differs from the membrane's Eq. 4.2–4.5 by that bending term only (Fig. 4.1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "shell_solver/membrane_solver.hpp"
#include "shell_solver/shell_wall_solver.hpp"
#include "wall_test_mesh.hpp"

namespace capsim::wall {
namespace {

ShellWallOptions options(double alpha, Law law = Law::kNeoHookean) {
  ShellWallOptions o;
  o.law = law;
  o.shear_modulus = 1.0;
  o.thickness = alpha;
  o.tolerance = 1e-12;
  return o;
}

double max_norm(const geo::Points& P) { return P.rowwise().norm().maxCoeff(); }

TEST(ShellWallSolver, RigidMotionsGiveNoLoad) {
  const geo::Mesh mesh = testing::icosphere(2);
  const ShellWallSolver solver(mesh, options(0.05));
  const ShellWallResult at_ref = solver.evaluate(mesh.X);
  ASSERT_EQ(at_ref.status, WallStatus::kOk) << at_ref.message;
  EXPECT_EQ(at_ref.newton_iterations, 0);
  EXPECT_LT(max_norm(at_ref.load), 1e-12);
  // A deformed state sets the load scale.
  const ShellWallResult deformed = solver.evaluate(testing::deform(mesh.X));
  ASSERT_EQ(deformed.status, WallStatus::kOk) << deformed.message;
  const double scale = max_norm(deformed.load);
  ASSERT_GT(scale, 0.1);
  for (unsigned seed : {1u, 2u}) {
    const Eigen::Matrix3d Q = testing::random_rotation(seed);
    const geo::Points x = (mesh.X * Q.transpose()).rowwise() + Eigen::RowVector3d(0.5, -2.0, 1.0);
    // From the directors of a state 0.3 rad back (a coarse time step of a rotating wall):
    // Newton must rotate them with the wall.
    const Eigen::Matrix3d back = Eigen::AngleAxisd(-0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const ShellWallResult r = solver.evaluate(x, solver.reference_directors() * (Q * back).transpose());
    ASSERT_EQ(r.status, WallStatus::kOk) << r.message;
    EXPECT_LT(std::abs(r.energy), 1e-20 + 1e-12 * deformed.energy);
    EXPECT_LT(max_norm(r.load), 1e-9 * scale);
    const geo::Points Vr = solver.reference_directors() * Q.transpose();
    EXPECT_LT(max_norm(r.directors - Vr), 1e-8);
    // From the rotated directors: already in equilibrium.
    const ShellWallResult warm = solver.evaluate(x, Vr);
    ASSERT_EQ(warm.status, WallStatus::kOk) << warm.message;
    EXPECT_LE(warm.newton_iterations, 1);
    EXPECT_LT(max_norm(warm.load), 1e-9 * scale);
  }
}

// R_s = ∂W/∂x + (∂W/∂θ)(dθ/dx) with ∂W/∂θ = 0: the reduced energy's gradient.
TEST(ShellWallSolver, NodalForceIsTheGradientOfTheReducedEnergy) {
  const geo::Mesh mesh = testing::icosphere(1);
  const ShellWallSolver solver(mesh, options(0.1));
  const geo::Points x = testing::deform(mesh.X);
  const ShellWallResult r = solver.evaluate(x);
  ASSERT_EQ(r.status, WallStatus::kOk) << r.message;
  MembraneOptions mo;
  const MembraneResult mem = MembraneSolver(mesh, mo).evaluate(x);
  const double bending_force = max_norm(r.internal_force - mem.internal_force);
  ASSERT_GT(bending_force, 1e-2 * max_norm(r.internal_force));  // the bending part is tested too
  const double h = 1e-6;
  geo::Points fd(x.rows(), 3);
  for (int i = 0; i < x.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      geo::Points xp = x, xm = x;
      xp(i, k) += h;
      xm(i, k) -= h;
      const ShellWallResult p = solver.evaluate(xp, r.directors), m = solver.evaluate(xm, r.directors);
      ASSERT_EQ(p.status, WallStatus::kOk);
      ASSERT_EQ(m.status, WallStatus::kOk);
      fd(i, k) = (p.energy - m.energy) / (2 * h);
    }
  EXPECT_LT(max_norm(fd - r.internal_force), 1e-6 * max_norm(r.internal_force));
  EXPECT_LT(max_norm(fd - r.internal_force), 1e-4 * bending_force);
}

TEST(ShellWallSolver, RotationNewtonConvergesQuadratically) {
  const geo::Mesh mesh = testing::icosphere(2);
  const ShellWallSolver solver(mesh, options(0.05));
  // From the reference directors: up to ~0.4 rad from the equilibrium ones.
  const ShellWallResult r = solver.evaluate(testing::deform(mesh.X), solver.reference_directors());
  ASSERT_EQ(r.status, WallStatus::kOk) << r.message;
  const auto& inc = r.newton_increments;
  for (size_t k = 0; k < inc.size(); ++k) std::printf("newton %zu |dtheta| = %.3e\n", k, inc[k]);
  ASSERT_GE(inc.size(), 3u);
  EXPECT_LE(inc.size(), 8u);
  int quadratic = 0;
  for (size_t k = 0; k + 1 < inc.size(); ++k)
    if (inc[k] < 1e-2 && inc[k + 1] > 1e-13) {  // above round-off: e_{k+1} ≤ C e_k²
      EXPECT_LT(inc[k + 1], 10.0 * inc[k] * inc[k]) << k;
      ++quadratic;
    }

  EXPECT_GE(quadratic, 1);
  // Warm start from the converged directors: one iteration, same load.
  const ShellWallResult w = solver.evaluate(testing::deform(mesh.X), r.directors);
  EXPECT_LE(w.newton_iterations, 1);
  EXPECT_LT(max_norm(w.load - r.load), 1e-9 * max_norm(r.load));
}

// The Newton increments by block-Jacobi CG (the default) and by the Cholesky factor give the
// same converged state: Newton converges quadratically whichever solve gives its increments, so
// the states differ at round-off only (measured: loads ≤ 1.9e-15 relative, directors ≤ 2.0e-15;
// the bounds leave room for another compiler's rounding, far below the CG tolerance's 1e-10). From the reference
// directors (~0.4 rad off) the first tangents are indefinite, so this also runs CG's fallback to the shifted factor; α
// = 0.1 makes bending a large part of the tangent (CG's hard case).
TEST(ShellWallSolver, IterativeAndDirectIncrementsAgree) {
  const geo::Mesh mesh = testing::icosphere(3);
  for (double alpha : {0.01, 0.1}) {
    ShellWallOptions cg = options(alpha), direct = options(alpha);
    cg.tolerance = direct.tolerance = 1e-8;  // the production tolerance
    direct.direct_rotation_solve = true;
    const ShellWallSolver a(mesh, cg), b(mesh, direct);
    for (const geo::Points& start : {geo::Points(), a.reference_directors()}) {
      const ShellWallResult ra = a.evaluate(testing::deform(mesh.X), start);
      const ShellWallResult rb = b.evaluate(testing::deform(mesh.X), start);
      ASSERT_EQ(ra.status, WallStatus::kOk) << ra.message;
      ASSERT_EQ(rb.status, WallStatus::kOk) << rb.message;
      std::printf("alpha %.2f start %s: newton %d / %d, cg iterations %d, |dq|/|q| = %.2e, |dd| = %.2e\n", alpha,
                  start.size() ? "reference" : "normals", ra.newton_iterations, rb.newton_iterations, ra.cg_iterations,
                  max_norm(ra.load - rb.load) / max_norm(rb.load), max_norm(ra.directors - rb.directors));
      EXPECT_GT(ra.cg_iterations, 0);
      EXPECT_EQ(rb.cg_iterations, 0);
      EXPECT_EQ(ra.newton_iterations, rb.newton_iterations);
      EXPECT_LT(max_norm(ra.load - rb.load), 1e-13 * max_norm(rb.load));
      EXPECT_LT(max_norm(ra.directors - rb.directors), 1e-13);
    }
  }
}

// α → 0: the bending moments vanish like α², but plain MITC3's tied transverse shear cannot
// vanish on every edge (3 edge constraints per node pair against 2 rotations per node: the
// shear locking of the Kirchhoff limit), so at a fixed mesh the loads keep an O(Δx²)
// difference to the membrane ones; it goes away under mesh refinement.
TEST(ShellWallSolver, ThinLimitGivesTheMembraneLoads) {
  double prev = 0.0;
  for (int s : {1, 2, 3}) {
    const geo::Mesh mesh = testing::icosphere(s);
    const geo::Points x = testing::deform(mesh.X);
    MembraneOptions mo;
    const MembraneResult mem = MembraneSolver(mesh, mo).evaluate(x);
    ASSERT_EQ(mem.status, WallStatus::kOk);
    for (double alpha : {1e-2, 1e-3, 1e-4}) {
      const ShellWallResult r = ShellWallSolver(mesh, options(alpha)).evaluate(x);
      ASSERT_EQ(r.status, WallStatus::kOk) << r.message;
      const double diff = max_norm(r.load - mem.load) / max_norm(mem.load);
      std::printf("s = %d alpha = %.4f: max |q_shell - q_membrane| / max |q_membrane| = %.3e, W_bs/W_m = %.3e\n", s,
                  alpha, diff, r.bending_energy / r.membrane_energy);
      if (alpha == 1e-4) {
        if (prev > 0.0) {
          EXPECT_GT(std::log(prev / diff) / std::log(2.0), 1.5) << s;  // Δx halves per subdivision
        }
        prev = diff;
      }
    }
  }
}

// Inflation x = λX (seed section 4.1). The directors stay radial, the mid-surface curvature
// goes from 1 to 1/λ and, per unit ξ³, the bending strain is χ = (λ − 1) A (GL strain of
// x + ξ³ n against X + ξ³ N), so W_bs = 4π (h³/12) E/(1−ν) (λ−1)² = 4π (α²/6) G_s (1+ν)/(1−ν) (λ−1)²
// and the bending pressure p_b = W_bs'(λ)/(4πλ²). The membrane part is that of MembraneSolver.
TEST(ShellWallSolver, InflationPressureIsTheMembraneOnePlusBending) {
  const geo::Mesh mesh = testing::icosphere(3);
  MembraneOptions mo;
  const MembraneSolver membrane(mesh, mo);
  for (double alpha : {0.005, 0.01}) {
    const ShellWallSolver shell(mesh, options(alpha));
    for (double lambda : {1.2, 1.5, 2.0}) {
      const geo::Points x = lambda * mesh.X;
      const ShellWallResult r = shell.evaluate(x);
      ASSERT_EQ(r.status, WallStatus::kOk) << r.message;
      const MembraneResult m = membrane.evaluate(x);
      const double nu = 0.5;
      const double Wb = 4 * std::numbers::pi * alpha * alpha / 6 * (1 + nu) / (1 - nu) * (lambda - 1) * (lambda - 1);
      const double pb = 4 * std::numbers::pi * alpha * alpha / 3 * (1 + nu) / (1 - nu) * (lambda - 1) /
                        (4 * std::numbers::pi * lambda * lambda);
      // Mean nodal pressures (q·n with n = x/|x|) and the analytic membrane one (Eq. 4.3, 4.5).
      double ps = 0.0, pm = 0.0;
      for (int i = 0; i < x.rows(); ++i) {
        const Eigen::RowVector3d n = x.row(i).normalized();
        ps += r.load.row(i).dot(n) / x.rows();
        pm += m.load.row(i).dot(n) / x.rows();
      }
      const double p_exact = 2 * (1 - std::pow(lambda, -6.0)) / lambda;
      std::printf(
          "alpha %.3f lambda %.1f: W_bs %.4e (analytic %.4e), p_shell %.6f p_membrane %.6f p_exact(4.5) %.6f,"
          " p_shell - p_membrane %.3e (analytic p_b %.3e)\n",
          alpha, lambda, r.bending_energy, Wb, ps, pm, p_exact, ps - pm, pb);
      // Measured (s = 3, both α, all λ): W_bs/analytic = 0.9952; (p_s − p_m)/p_b = 1.0089–1.0094;
      // p_shell/p_exact = 1.0069 (the P1 membrane error at s = 3 dominates). Tolerances ≤ 2.2×.
      EXPECT_NEAR(r.bending_energy / Wb, 1.0, 1e-2);
      EXPECT_NEAR((ps - pm) / pb, 1.0, 2e-2);
      EXPECT_NEAR(ps / p_exact, 1.0, 1e-2);
    }
  }
}

// A wall a round-off away from rest (an integrator probing the spectral radius perturbs it so):
// the energy is ~1e-20 and its changes are noise, so Newton must stop on the residual.
TEST(ShellWallSolver, ConvergesAtRoundOffFromRest) {
  const geo::Mesh mesh = testing::icosphere(2);
  const ShellWallSolver solver(mesh, options(0.01));
  for (double eps : {1e-12, 1e-9, 1e-6}) {
    geo::Points x = mesh.X;
    for (int i = 0; i < x.rows(); ++i)
      x.row(i) += eps * Eigen::RowVector3d(std::sin(3.0 * i), std::cos(5.0 * i), std::sin(7.0 * i + 1));
    for (const geo::Points& start : {geo::Points(), solver.reference_directors()}) {
      const ShellWallResult r = solver.evaluate(x, start);
      ASSERT_EQ(r.status, WallStatus::kOk) << eps << ": " << r.message;
      EXPECT_LE(r.newton_iterations, 3) << eps;
      EXPECT_LT(max_norm(r.load), 1e3 * eps) << eps;
    }
  }
}

TEST(ShellWallSolver, RejectsBadInput) {
  const geo::Mesh mesh = testing::icosphere(1);
  EXPECT_THROW(ShellWallSolver(mesh, options(0.0)), std::invalid_argument);
  ShellWallOptions o = options(0.01);
  o.poisson = 0.6;
  EXPECT_THROW(ShellWallSolver(mesh, o), std::invalid_argument);
  EXPECT_THROW(ShellWallSolver(testing::icosphere_p2(1), options(0.01)), std::invalid_argument);
  const ShellWallSolver s(mesh, options(0.01));
  EXPECT_THROW(s.evaluate(geo::Points::Zero(3, 3)), std::invalid_argument);
  geo::Points x = mesh.X;
  x(0, 0) = NAN;
  EXPECT_EQ(s.evaluate(x).status, WallStatus::kNumericalFailure);
}

}  // namespace
}  // namespace capsim::wall
