// Verify that the membrane solver's load q and internal force ∂W/∂x vanish under rigid
// translations and rotations of the reference, rotate with a deformed state (frame
// invariance to round-off), that ∂W/∂x is the gradient of the assembled energy (finite
// differences), that the power balance (Mq)·v = dW/dt holds along a motion, that results do
// not depend on the thread count, and that bad input is reported.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "protocol/choices.hpp"  // kWallLaws: the laws' spellings
#include "shell_solver/mass_matrix.hpp"
#include "shell_solver/membrane_solver.hpp"
#include "wall_test_mesh.hpp"

namespace capsim::wall {
namespace {

// Every law × mass variant for P1 meshes; P2 meshes take the consistent mass only.
std::vector<MembraneOptions> variants(int order = 1) {
  std::vector<MembraneOptions> v;
  for (Law law : {Law::kNeoHookean, Law::kSkalak, Law::kHooke}) {
    for (int mass = 0; mass < (order == 1 ? 3 : 1); ++mass) {
      MembraneOptions o;
      o.law = law;
      o.shear_modulus = 2.5;
      o.skalak_c = 3.0;
      o.poisson = 0.3;
      o.mass = mass == 0 ? MassMatrix::kConsistent : mass == 1 ? MassMatrix::kRowSum : MassMatrix::kVoronoi;
      v.push_back(o);
    }
  }
  return v;
}

geo::Mesh sphere(int order, int s) { return order == 1 ? testing::icosphere(s) : testing::icosphere_p2(s - 1); }

std::string name(const MembraneOptions& o) {
  return std::string(capsim::protocol::kWallLaws.spelling(o.law)) + (o.mass == MassMatrix::kConsistent ? "/consistent"
                                                                     : o.mass == MassMatrix::kVoronoi  ? "/voronoi"
                                                                                                       : "/row-sum");
}

geo::Points rigid(const geo::Points& X, const Eigen::Matrix3d& R, const Eigen::Vector3d& c) {
  geo::Points x = X * R.transpose();
  x.rowwise() += c.transpose();
  return x;
}

class MembraneSolverP : public ::testing::TestWithParam<int> {};  // parameter: mesh order
INSTANTIATE_TEST_SUITE_P(Order, MembraneSolverP, ::testing::Values(1, 2),
                         [](const auto& info) { return "P" + std::to_string(info.param); });

TEST_P(MembraneSolverP, RigidMotionsGiveZeroLoadAndEnergy) {
  const geo::Mesh mesh = sphere(GetParam(), 3);
  for (const auto& o : variants(GetParam())) {
    const MembraneSolver solver(mesh, o);
    for (unsigned seed : {1u, 2u, 3u}) {
      const geo::Points x = rigid(mesh.X, testing::random_rotation(seed), Eigen::Vector3d(4, -1, 7));
      const MembraneResult r = solver.evaluate(x);
      ASSERT_EQ(r.status, WallStatus::kOk) << r.message;
      // Scales: W ~ G·4π, q ~ G (per unit area), F ~ G·h².
      EXPECT_LT(std::abs(r.energy), 1e-13 * o.shear_modulus) << name(o);
      EXPECT_LT(r.load.cwiseAbs().maxCoeff(), 1e-11 * o.shear_modulus) << name(o);
      EXPECT_LT(r.internal_force.cwiseAbs().maxCoeff(), 1e-13 * o.shear_modulus) << name(o);
      EXPECT_LT(std::max(std::abs(r.tension_min), std::abs(r.tension_max)), 1e-12 * o.shear_modulus);
    }
  }
}

TEST_P(MembraneSolverP, LoadsOfADeformedStateRotateWithIt) {
  const geo::Mesh mesh = sphere(GetParam(), 3);
  const geo::Points x = testing::deform(mesh.X);
  for (const auto& o : variants(GetParam())) {
    const MembraneSolver solver(mesh, o);
    const MembraneResult r0 = solver.evaluate(x);
    ASSERT_EQ(r0.status, WallStatus::kOk) << r0.message;
    ASSERT_GT(r0.energy, 0.0);
    for (unsigned seed : {5u, 6u}) {
      const Eigen::Matrix3d R = testing::random_rotation(seed);
      const MembraneResult r = solver.evaluate(rigid(x, R, Eigen::Vector3d(-2, 3, 0.5)));
      ASSERT_EQ(r.status, WallStatus::kOk);
      const geo::Points q_rot = r0.load * R.transpose();
      EXPECT_LT((r.load - q_rot).norm(), 1e-12 * r0.load.norm()) << name(o);
      EXPECT_NEAR(r.energy, r0.energy, 1e-13 * r0.energy);
      EXPECT_NEAR(r.tension_max, r0.tension_max, 1e-12 * std::abs(r0.tension_max));
      EXPECT_NEAR(r.tension_min, r0.tension_min, 1e-12 * std::abs(r0.tension_max));
      EXPECT_LT((r.node_tension_max - r0.node_tension_max).norm(), 1e-12 * r0.node_tension_max.norm());
    }
  }
}

TEST_P(MembraneSolverP, InternalForceIsTheGradientOfTheEnergy) {
  const geo::Mesh mesh = sphere(GetParam(), 2);
  const geo::Points x = testing::deform(mesh.X);
  for (const auto& o : variants(GetParam())) {
    if (o.mass != MassMatrix::kConsistent) continue;  // the mass does not enter W or ∂W/∂x
    const MembraneSolver solver(mesh, o);
    const MembraneResult r = solver.evaluate(x);
    const double h = 1e-6;
    for (int i : {0, 5, 17, 100, mesh.num_nodes() - 1}) {
      for (int c = 0; c < 3; ++c) {
        geo::Points xp = x, xm = x;
        xp(i, c) += h;
        xm(i, c) -= h;
        const double fd = (solver.evaluate(xp).energy - solver.evaluate(xm).energy) / (2 * h);
        EXPECT_NEAR(r.internal_force(i, c), fd, 1e-7 * (1.0 + r.internal_force.row(i).norm()))
            << name(o) << " node " << i;
      }
    }
  }
}

// A motion x(t) = deform(X) + t V(x) with a smooth, non-rigid velocity field V.
geo::Points velocity(const geo::Points& X) {
  geo::Points v(X.rows(), 3);
  for (int i = 0; i < X.rows(); ++i) {
    const Eigen::Vector3d p = X.row(i);
    v.row(i) << p.y() + 0.3 * p.x() * p.z(), -0.5 * p.y() + p.z() * p.z(), 0.2 * p.x() - 0.4 * p.z();
  }
  return v;
}

TEST_P(MembraneSolverP, PowerBalanceHoldsAlongAMotion) {
  // dW/dt = ∂W/∂x · v = (Mq)·v = ∫ q·v dS (finite element interpolants), at every instant;
  // and over a run, W(t1) − W(t0) = ∫ ∫ q·v dS dt (trapezoidal rule in time: O(dt²)).
  const geo::Mesh mesh = sphere(GetParam(), 3);
  const geo::Points x0 = testing::deform(mesh.X);
  const geo::Points v = velocity(x0);
  for (const auto& o : variants(GetParam())) {
    const MembraneSolver solver(mesh, o);
    auto at = [&](double t) { return geo::Points(x0 + t * v); };
    auto power = [&](double t) {
      const geo::Points x = at(t);
      const MembraneResult r = solver.evaluate(x);
      EXPECT_EQ(r.status, WallStatus::kOk);
      Eigen::MatrixXd Mq;
      if (o.mass == MassMatrix::kConsistent) {
        Mq = consistent_mass_matrix(x, mesh.T) * Eigen::MatrixXd(r.load);
      } else {
        const Eigen::VectorXd m =
            o.mass == MassMatrix::kVoronoi ? assemble_voronoi_mass(x, mesh.T) : assemble_lumped_mass(x, mesh.T);
        Mq = m.asDiagonal() * Eigen::MatrixXd(r.load);
      }
      return (Mq.array() * Eigen::MatrixXd(v).array()).sum();
    };
    // Instantaneous identity, against a central difference of W.
    for (double t : {0.0, 0.2}) {
      const double h = 1e-5;
      const double dW = (solver.evaluate(at(t + h)).energy - solver.evaluate(at(t - h)).energy) / (2 * h);
      const double P = power(t);
      EXPECT_NEAR(P, dW, 1e-7 * std::abs(dW)) << name(o) << " t " << t;
    }
    // Over a run t ∈ [0, 0.3].
    const int steps = 60;
    const double dt = 0.3 / steps;
    double work = 0.0, p_prev = power(0.0);
    for (int k = 1; k <= steps; ++k) {
      const double p = power(k * dt);
      work += 0.5 * dt * (p_prev + p);
      p_prev = p;
    }
    const double dW = solver.evaluate(at(0.3)).energy - solver.evaluate(at(0.0)).energy;
    EXPECT_NEAR(work, dW, 2e-4 * std::abs(dW)) << name(o);
  }
}

TEST_P(MembraneSolverP, ResultsDoNotDependOnTheThreadCount) {
  const geo::Mesh mesh = sphere(GetParam(), 4);  // above the parallel thresholds
  const geo::Points x = testing::deform(mesh.X);
  for (const auto& o : variants(GetParam())) {
    const MembraneSolver solver(mesh, o);
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const MembraneResult a = solver.evaluate(x);
    omp_set_num_threads(3);
    const MembraneResult b = solver.evaluate(x);
    omp_set_num_threads(saved);
    EXPECT_EQ(a.energy, b.energy) << name(o);
    EXPECT_TRUE(a.load == b.load) << name(o);
    EXPECT_TRUE(a.internal_force == b.internal_force) << name(o);
    EXPECT_TRUE(a.node_tension_min == b.node_tension_min) << name(o);
  }
}

TEST(MembraneSolver, LumpedAndConsistentLoadsDifferByAMeasuredAmount) {
  // Not an accuracy test (see test_inflation and test_membrane_convergence): records how far
  // the lumped loads are from the consistent ones on a generic deformed state, and that the
  // gap closes under refinement (measured: 36 %, 14 %, 4.3 % for N_E = 320, 1280, 5120).
  double prev_l = 1.0, prev_v = 1.0;
  for (int s : {2, 3, 4}) {
    const geo::Mesh mesh = testing::icosphere(s);
    const geo::Points x = testing::deform(mesh.X);
    MembraneOptions c, l, v;
    l.mass = MassMatrix::kRowSum;
    v.mass = MassMatrix::kVoronoi;
    const auto qc = MembraneSolver(mesh, c).evaluate(x).load;
    const auto ql = MembraneSolver(mesh, l).evaluate(x).load;
    const auto qv = MembraneSolver(mesh, v).evaluate(x).load;
    const double dl = (ql - qc).norm() / qc.norm(), dv = (qv - qc).norm() / qc.norm();
    std::printf("N_E %5d  |q_rowsum − q_cons|/|q_cons| = %.3e  |q_voronoi − q_cons|/|q_cons| = %.3e\n",
                mesh.num_elements(), dl, dv);
    EXPECT_LT(dl, 0.5 * prev_l);
    EXPECT_LT(dv, 0.5 * prev_v);
    prev_l = dl;
    prev_v = dv;
  }
}

TEST(MembraneSolver, BadInputIsReported) {
  const geo::Mesh mesh = testing::icosphere(1);
  MembraneOptions o;
  const MembraneSolver solver(mesh, o);
  EXPECT_THROW(solver.evaluate(geo::Points(3, 3)), std::invalid_argument);
  geo::Points x = mesh.X;
  x(3, 1) = std::numeric_limits<double>::quiet_NaN();
  MembraneResult r = solver.evaluate(x);
  EXPECT_EQ(r.status, WallStatus::kNumericalFailure);
  EXPECT_FALSE(r.message.empty());
  x = mesh.X;
  x.row(mesh.T(0, 1)) = x.row(mesh.T(0, 0));  // collapse an element
  r = solver.evaluate(x);
  EXPECT_EQ(r.status, WallStatus::kNumericalFailure);
  EXPECT_NE(r.message.find("element"), std::string::npos) << r.message;

  MembraneOptions bad;
  bad.shear_modulus = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = MembraneOptions{};
  bad.law = Law::kSkalak;
  bad.skalak_c = -0.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = MembraneOptions{};
  bad.law = Law::kHooke;
  bad.poisson = 1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  try {
    bad.validate();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("poisson"), std::string::npos);
  }
  EXPECT_THROW(MembraneSolver(mesh, bad), std::invalid_argument);
  geo::Mesh p2 = mesh;
  p2.order = 2;  // order 2 with 3 columns: inconsistent
  EXPECT_THROW(MembraneSolver(p2, o), std::invalid_argument);
  geo::Mesh orphan = mesh;
  orphan.X.conservativeResize(mesh.num_nodes() + 1, 3);
  orphan.X.row(mesh.num_nodes()).setZero();
  EXPECT_THROW(MembraneSolver(orphan, o), std::invalid_argument);
  geo::Mesh empty;
  EXPECT_THROW(MembraneSolver(empty, o), std::invalid_argument);
  MembraneOptions lumped;
  lumped.mass = MassMatrix::kRowSum;
  EXPECT_THROW(MembraneSolver(testing::icosphere_p2(1), lumped), std::invalid_argument);
  MembraneOptions q;
  q.quadrature_degree = 2;  // the P2 mass would be singular
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
