// Verify that the wall's load tangent (shell_solver/membrane_tangent.hpp) is the derivative of
// the membrane's internal force: H·e_j equals the central difference (F(X + εe_j) − F(X − εe_j))/2ε
// of MembraneSolver's F = ∂W/∂x for every law (neo-Hookean, Skalak, generalized Hooke) on P1 and
// P2 meshes at a strongly deformed state, and under the tension field (P1), to the difference's truncation error; that
// H is symmetric; that its stable part (each element's Hessian's positive semi-definite part, a W-method's W) is
// positive semi-definite where the exact tangent is not, and equals the exact tangent at the unstressed reference,
// where every element's Hessian is already semi-definite (the energy's minimum); and that the mass blocks are the M of
// the load solve: M q = F with MembraneSolver's q, consistent and lumped.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <cmath>

#include "geometry/icosphere.hpp"
#include "shell_solver/membrane_solver.hpp"
#include "shell_solver/membrane_tangent.hpp"

using namespace capsim;
using namespace capsim::wall;

namespace {
Eigen::SparseMatrix<double> to_sparse(const NodeBlocks& b, int n) {
  const int s = b.block_size == 9 ? 3 : 1;
  std::vector<Eigen::Triplet<double>> t;
  for (size_t q = 0; q < b.size(); ++q)
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j)
        t.emplace_back(s * b.row[q] + i, s * b.col[q] + j, b.values[q * b.block_size + s * i + j]);
  Eigen::SparseMatrix<double> m(s * n, s * n);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

// A sheared, stretched and rippled sphere: every element strained differently.
geo::Points deformed(const geo::Mesh& mesh) {
  geo::Points X = mesh.X;
  for (int i = 0; i < X.rows(); ++i) {
    const double x = X(i, 0), y = X(i, 1), z = X(i, 2);
    X(i, 0) = 1.3 * x + 0.3 * y + 0.05 * std::sin(3 * z);
    X(i, 1) = 0.8 * y + 0.04 * std::cos(2 * x);
    X(i, 2) = 0.95 * z + 0.03 * x * y;
  }
  return X;
}

struct Case {
  Law law;
  int order;
  Wrinkling wrinkling = Wrinkling::kNone;
};

void check_tangent(const Case& c) {
  const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1, c.order);
  MembraneOptions o;
  o.law = c.law;
  o.shear_modulus = 2.0, o.skalak_c = 3.0, o.poisson = 0.3;
  o.wrinkling = c.wrinkling;
  const MembraneSolver solver(mesh, o);
  const MembraneTangent tangent(mesh, o);
  const geo::Points X = deformed(mesh);
  const int n = mesh.num_nodes();
  if (c.wrinkling != Wrinkling::kNone) {
    EXPECT_GT(solver.evaluate(X).wrinkled_area_fraction, 0.05);
  }
  const Eigen::SparseMatrix<double> H = to_sparse(tangent.tangent(X), n);
  EXPECT_LT((H - Eigen::SparseMatrix<double>(H.transpose())).norm(), 1e-12 * H.norm());
  const double eps = 1e-5;
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < 3 * n; j += 5) {  // every fifth column
    geo::Points Xp = X, Xm = X;
    Xp.data()[j] += eps, Xm.data()[j] -= eps;
    const geo::Points Fp = solver.evaluate(Xp).internal_force, Fm = solver.evaluate(Xm).internal_force;
    const geo::Points d = (Fp - Fm) / (2 * eps);
    const Eigen::VectorXd col = H.col(j);
    const Eigen::VectorXd fd = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
    worst = std::max(worst, (col - fd).cwiseAbs().maxCoeff());
    scale = std::max(scale, fd.cwiseAbs().maxCoeff());
  }
  // Central differences: error ~ ε² F''' ~ 1e-10 relative, round-off ~ 1e-16/ε ~ 1e-11.
  EXPECT_LT(worst, 1e-7 * scale) << "law " << static_cast<int>(c.law) << " order " << c.order;
  EXPECT_GT(scale, 0.1);
}
}  // namespace

TEST(MembraneTangent, EqualsCentralDifferencesOfTheForceForEveryLawP1) {
  for (Law law : {Law::kNeoHookean, Law::kSkalak, Law::kHooke}) check_tangent({law, 1});
}

TEST(MembraneTangent, EqualsCentralDifferencesOfTheForceForEveryLawP2) {
  for (Law law : {Law::kNeoHookean, Law::kSkalak, Law::kHooke}) check_tangent({law, 2});
}

TEST(MembraneTangent, EqualsCentralDifferencesOfTheForceUnderTheTensionField) {
  // Pipkin's relaxed energy (the deformed state is compressed along y: wrinkled elements).
  for (Law law : {Law::kNeoHookean, Law::kSkalak, Law::kHooke}) check_tangent({law, 1, Wrinkling::kTensionField});
}

TEST(MembraneTangent, StablePartIsSemiDefiniteAndExactAtTheUnstressedReference) {
  for (const int order : {1, 2}) {
    const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1, order);
    MembraneOptions o;
    o.law = Law::kSkalak;
    const MembraneTangent tangent(mesh, o);
    const int n = mesh.num_nodes();
    geo::Points X = deformed(mesh);
    X.col(1) *= 0.7;  // compressed across y: the exact tangent has negative eigenvalues
    const auto lowest = [](const Eigen::SparseMatrix<double>& H) {
      const Eigen::MatrixXd D(H);
      return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(D).eigenvalues().minCoeff() / D.norm();
    };
    const Eigen::SparseMatrix<double> exact = to_sparse(tangent.tangent(X), n),
                                      stable = to_sparse(tangent.tangent(X, true), n);
    EXPECT_LT(lowest(exact), -1e-3) << "order " << order << ": the case must have unstable directions";
    EXPECT_GT(lowest(stable), -1e-13) << "order " << order;
    EXPECT_LT((stable - Eigen::SparseMatrix<double>(stable.transpose())).norm(), 1e-12 * stable.norm());
    const Eigen::SparseMatrix<double> H0 = to_sparse(tangent.tangent(mesh.X), n),
                                      S0 = to_sparse(tangent.tangent(mesh.X, true), n);
    EXPECT_LT((H0 - S0).norm(), 1e-10 * H0.norm()) << "order " << order;
  }
}

TEST(MembraneTangent, MassBlocksAreTheLoadSolvesMatrix) {
  for (int order : {1, 2})
    for (bool lumped : {false, true}) {
      if (order == 2 && lumped) continue;  // P2 walls have the consistent mass only
      const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1, order);
      MembraneOptions o;
      o.mass = lumped ? MassMatrix::kRowSum : MassMatrix::kConsistent;
      const MembraneSolver solver(mesh, o);
      const MembraneTangent tangent(mesh, o);
      const geo::Points X = deformed(mesh);
      const MembraneResult r = solver.evaluate(X);
      const Eigen::SparseMatrix<double> M = to_sparse(tangent.mass(X), mesh.num_nodes());
      const Eigen::MatrixXd Mq = M * Eigen::MatrixXd(r.load);
      EXPECT_LT((Mq - Eigen::MatrixXd(r.internal_force)).cwiseAbs().maxCoeff(),
                1e-10 * r.internal_force.cwiseAbs().maxCoeff())
          << "order " << order << " lumped " << lumped;
    }
}
