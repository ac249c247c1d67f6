// Verify that restarted GMRES and the seed's relaxation (Eq. 3.23–3.25) solve the λ ≠ 1
// equation to the same velocities within their tolerances, that warm starts pay off, that the
// results do not depend on the OpenMP thread count (bitwise), that both stop at their
// deadline with the last iterate (a status, not a failure), and that bad input is rejected
// with std::invalid_argument naming the problem.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <limits>
#include <string>

#include "fluid_solver/gmres.hpp"
#include "fluid_solver/relaxation.hpp"
#include "fluid_test_support.hpp"

namespace capsim::fluid::testing {
namespace {

TEST(Gmres, SolvesASmallNonsymmetricSystemLikeADenseLU) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(40, 40);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) A(i, j) += 0.3 * std::sin(1.0 + i * 0.7 + j * j * 0.13) / 6.0;
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(40, -1.0, 2.0);
  const Eigen::VectorXd ref = A.partialPivLu().solve(b);
  for (int restart : {5, 40}) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(40);
    GmresOptions o;
    o.restart = restart;
    o.tolerance = 1e-12;
    const GmresReport r = gmres([&](const Eigen::VectorXd& v, Eigen::VectorXd& y) { y = A * v; }, b, x, o);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LT(r.residual, 1e-12);
    EXPECT_LT((x - ref).norm(), 1e-10 * ref.norm());
  }
}

TEST(Relaxation, ConvergesForAContractionAndReportsItsSteps) {
  // v = 0.5 M v + c with ‖M‖ < 1: the relaxed iteration converges to (I − 0.5M)⁻¹ c.
  Eigen::Matrix3d M;
  M << 0.2, 0.1, 0.0, -0.1, 0.3, 0.1, 0.0, 0.2, -0.4;
  const Eigen::Vector3d c(1, 2, 3);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(3);
  RelaxationOptions o;
  o.omega = 0.9;
  o.tolerance = 1e-12;
  const RelaxationReport r = relax([&](const Eigen::VectorXd& x, Eigen::VectorXd& F) { F = 0.5 * M * x + c; }, v, o);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((v - (Eigen::Matrix3d::Identity() - 0.5 * M).inverse() * c).norm(), 1e-10);
}

TEST(Gmres, StopsAtItsDeadlineWithTheLastIterate) {
  // The operator itself moves the deadline to the past at its 4th application, so the stop is
  // exact and needs no clock. GMRES(30): the initial residual + 3 Krylov steps, then it stops.
  // GMRES(2): the 4th application is the restart's residual, after 2 Krylov steps. A is the
  // nonsymmetric tridiagonal (−0.5, 2, −1): no convergence to 1e-14 in 3 steps.
  Eigen::MatrixXd A = 2.0 * Eigen::MatrixXd::Identity(40, 40);
  for (int i = 0; i + 1 < 40; ++i) {
    A(i, i + 1) = -1.0;
    A(i + 1, i) = -0.5;
  }
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(40, -1.0, 2.0);
  for (const auto& [restart, iterations] : {std::pair{2, 2}, std::pair{30, 3}}) {
    GmresOptions o;
    o.restart = restart;
    o.tolerance = 1e-14;
    int applications = 0;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(40);
    const GmresReport r = gmres(
        [&](const Eigen::VectorXd& v, Eigen::VectorXd& y) {
          y = A * v;
          if (++applications == 4) o.deadline = common::Deadline::in_seconds(-1.0);
        },
        b, x, o);
    EXPECT_TRUE(r.deadline_exceeded);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, iterations) << "restart " << restart;
    EXPECT_NE(r.message.find("deadline"), std::string::npos) << r.message;
    EXPECT_LT((b - A * x).norm(), b.norm());  // the iterate so far, not the initial guess
  }
  // Passed already: not one iteration.
  GmresOptions o;
  o.deadline = common::Deadline::in_seconds(-1.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(40);
  const GmresReport r = gmres([&](const Eigen::VectorXd& v, Eigen::VectorXd& y) { y = A * v; }, b, x, o);
  EXPECT_TRUE(r.deadline_exceeded);
  EXPECT_EQ(r.iterations, 0);
}

TEST(Relaxation, StopsAtItsDeadlineWithTheLastIterate) {
  const Eigen::Vector3d c(1, 2, 3);
  RelaxationOptions o;
  o.omega = 0.9;
  o.tolerance = 1e-14;
  int applications = 0;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(3);
  const RelaxationReport r = relax(
      [&](const Eigen::VectorXd& x, Eigen::VectorXd& F) {
        F = 0.5 * x + c;
        if (++applications == 3) o.deadline = common::Deadline::in_seconds(-1.0);
      },
      v, o);
  EXPECT_TRUE(r.deadline_exceeded);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_NE(r.message.find("deadline"), std::string::npos) << r.message;
}

struct Pair {
  BimResult gmres, relax;
};

Pair both(const geo::Mesh& m, double lambda, const geo::Points& q, const physics::BackgroundFlow& f) {
  BimOptions o;
  o.viscosity_ratio = lambda;
  o.method = IterativeMethod::kGmres;
  Pair p;
  p.gmres = solve(m, f, q, o);
  o.method = IterativeMethod::kRelaxation;
  p.relax = solve(m, f, q, o);
  return p;
}

TEST(IterativeMethods, GmresAndRelaxationAgreeToTheirTolerance) {
  const geo::Mesh& m = sphere(3);
  physics::BackgroundFlow shear;  // v∞ = (y, 0, 0): strain + rotation, a non-trivial double layer
  const geo::Points q = apply(strain_matrix(), normals(m.X));
  for (double lambda : {0.2, 5.0}) {
    const Pair p = both(m, lambda, q, shear);
    ASSERT_EQ(p.gmres.status, BimStatus::kOk) << p.gmres.message;
    ASSERT_EQ(p.relax.status, BimStatus::kOk) << p.relax.message;
    const double diff = (p.gmres.velocity - p.relax.velocity).cwiseAbs().maxCoeff();
    std::printf("λ=%g: GMRES %d it (res %.1e), relaxation %d it (res %.1e), max diff %.2e\n", lambda,
                p.gmres.iterations, p.gmres.residual, p.relax.iterations, p.relax.residual, diff);
    // Relaxation stops at ‖Δv‖∞ < ω·1e-6, with contraction ≤ 0.7: error ≤ ω·1e-6/(1 − 0.7).
    const double omega = 1.8 / (1 + lambda);
    EXPECT_LT(diff, omega * 1e-6 / 0.3 + 1e-7);
    EXPECT_LT(p.gmres.iterations, p.relax.iterations);
  }
}

TEST(IterativeMethods, WarmStartFromTheLastVelocitiesSavesIterations) {
  const geo::Mesh& m = sphere(3);
  const geo::Points q = apply(strain_matrix(), normals(m.X));
  BimOptions o;
  o.viscosity_ratio = 5.0;
  BoundaryIntegralSolver s(m, quiescent(), o);
  const BimResult cold = s.evaluate(0.0, m.X, q);
  const geo::Points X2 = m.X * 1.001;  // a slightly moved wall
  const BimResult warm = s.evaluate(0.0, X2, q, cold.velocity);
  const BimResult cold2 = s.evaluate(0.0, X2, q);
  ASSERT_EQ(warm.status, BimStatus::kOk);
  EXPECT_LT(warm.iterations, cold2.iterations);
  EXPECT_LT((warm.velocity - cold2.velocity).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(IterativeMethods, ResultsAreBitwiseIndependentOfTheThreadCount) {
  const geo::Mesh& m = sphere(3);
  physics::BackgroundFlow shear;
  const geo::Points q = apply(strain_matrix(), normals(m.X));
  for (double lambda : {1.0, 5.0}) {
    BimOptions o;
    o.viscosity_ratio = lambda;
    auto on = [&](int threads) {
      const ThreadCount scope(threads);
      return solve(m, shear, q, o);
    };
    const BimResult r1 = on(1), r2 = on(2), r3 = on(3);
    EXPECT_EQ(r1.iterations, r2.iterations);
    EXPECT_EQ((r1.velocity - r2.velocity).cwiseAbs().maxCoeff(), 0.0) << "λ=" << lambda;
    EXPECT_EQ((r1.velocity - r3.velocity).cwiseAbs().maxCoeff(), 0.0) << "λ=" << lambda;
  }
}

TEST(BoundaryIntegralSolver, RejectsBadInput) {
  const geo::Mesh& m = sphere(1);
  BoundaryIntegralSolver s(m, quiescent(), {});
  const geo::Points q = geo::Points::Zero(m.num_nodes(), 3);
  EXPECT_THROW(s.evaluate(0.0, m.X.topRows(10), q), std::invalid_argument);
  EXPECT_THROW(s.evaluate(0.0, m.X, q.topRows(10)), std::invalid_argument);
  geo::Points bad = m.X;
  bad(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(s.evaluate(0.0, bad, q), std::invalid_argument);
  EXPECT_THROW(s.evaluate(0.0, m.X, bad), std::invalid_argument);
  geo::Points collapsed = m.X;  // element 0 collapsed to a point: zero area
  collapsed.row(m.T(0, 1)) = collapsed.row(m.T(0, 0));
  collapsed.row(m.T(0, 2)) = collapsed.row(m.T(0, 0));
  EXPECT_THROW(s.evaluate(0.0, collapsed, q), std::invalid_argument);
  BimOptions o;
  o.viscosity_ratio = -1.0;
  EXPECT_THROW(BoundaryIntegralSolver(m, quiescent(), o), std::invalid_argument);
  o = {};
  o.relaxation_factor = 2.5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// One zero-area rule (geo::kZeroAreaFraction of the mean element area) for the mesh check,
// the servers' request check and the solver: a small but well-shaped element (its own edges
// give no hint) is refused by all three, and an element just above the threshold by none.
TEST(BoundaryIntegralSolver, RefusesZeroAreaElementsByTheMeshRule) {
  const geo::Mesh& m = sphere(2);
  const geo::Points q = geo::Points::Zero(m.num_nodes(), 3);
  BimOptions flat;  // the rule is the vertex triangles'; the flat facets keep the test to it
  flat.geometry = WallGeometry::kFlat;
  const BoundaryIntegralSolver s(m, quiescent(), flat);
  const int k = 17;
  const geo::ElementAreas before = geo::element_areas(m.X, m.T);
  for (double fraction : {0.1 * geo::kZeroAreaFraction, 10.0 * geo::kZeroAreaFraction}) {
    // Element k shrunk about its centroid to `fraction` of the mean area (same shape).
    geo::Points X = m.X;
    const Eigen::RowVector3d c = (m.X.row(m.T(k, 0)) + m.X.row(m.T(k, 1)) + m.X.row(m.T(k, 2))) / 3.0;
    const double shrink = std::sqrt(fraction * before.mean / before.area[k]);
    for (int a = 0; a < 3; ++a) X.row(m.T(k, a)) = c + shrink * (m.X.row(m.T(k, a)) - c);
    const bool refused = fraction < geo::kZeroAreaFraction;
    geo::Mesh moved = m;
    moved.X = X;
    const geo::MeshCheck check = geo::check_closed_surface(moved);
    std::string problems;
    for (const auto& p : check.problems) problems += p + "; ";
    EXPECT_EQ(problems.find("zero-area elements; first: element " + std::to_string(k) + ",") != std::string::npos,
              refused)
        << problems;
    EXPECT_EQ(geo::first_zero_area_element(X, m.T), refused ? k : -1);
    bool threw = false;
    try {
      (void)s.evaluate(0.0, X, q);
    } catch (const std::invalid_argument& e) {
      threw = true;
      EXPECT_NE(std::string(e.what()).find("element " + std::to_string(k) + " "), std::string::npos) << e.what();
    }
    EXPECT_EQ(threw, refused) << "fraction " << fraction;
  }
}

TEST(BoundaryIntegralSolver, ReportsNonConvergenceAsAStatus) {
  const geo::Mesh& m = sphere(2);
  BimOptions o;
  o.viscosity_ratio = 5.0;
  o.method = IterativeMethod::kRelaxation;
  o.max_iterations = 2;
  const BimResult r = solve(m, quiescent(), apply(strain_matrix(), normals(m.X)), o);
  EXPECT_EQ(r.status, BimStatus::kNotConverged);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.iterations, 2);
}

}  // namespace
}  // namespace capsim::fluid::testing
