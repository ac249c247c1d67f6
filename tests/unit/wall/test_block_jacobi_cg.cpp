// Verify the block-Jacobi conjugate gradients of the shell wall's rotation Newton
// (shell_solver/sparse/block_jacobi_cg.hpp) against a dense solve: a symmetric positive definite
// matrix with 2×2 node blocks and off-diagonal coupling converges to the tolerance asked; an
// indefinite one is reported as negative curvature (the caller's signal to fall back to the
// shifted Cholesky factor), never returned as a solution; b = 0 gives x = 0; bad shapes throw.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "shell_solver/sparse/block_jacobi_cg.hpp"

namespace capsim::wall {
namespace {

/// A 2n × 2n symmetric matrix: a ring of nodes, 2×2 SPD diagonal blocks `diagonal` · [2 0.5;
/// 0.5 1], and random couplings of size `coupling` to the two neighbours (both triangles stored).
Eigen::SparseMatrix<double> ring(int n, double diagonal, double coupling, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(2 * i, 2 * i, 2.0 * diagonal);
    t.emplace_back(2 * i + 1, 2 * i + 1, diagonal);
    t.emplace_back(2 * i, 2 * i + 1, 0.5 * diagonal);
    t.emplace_back(2 * i + 1, 2 * i, 0.5 * diagonal);
    const int j = (i + 1) % n;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const double v = coupling * u(gen);
        t.emplace_back(2 * i + a, 2 * j + b, v);
        t.emplace_back(2 * j + b, 2 * i + a, v);
      }
  }
  Eigen::SparseMatrix<double> K(2 * n, 2 * n);
  K.setFromTriplets(t.begin(), t.end());
  K.makeCompressed();
  return K;
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) b(i) = g(gen);
  return b;
}

using Status = BlockJacobiCgResult::Status;

TEST(BlockJacobiCg, SolvesPositiveDefiniteSystemsToTheTolerance) {
  for (double coupling : {0.05, 0.3}) {  // weak and strong coupling against the blocks
    const Eigen::SparseMatrix<double> K = ring(400, 1.0, coupling, 7);
    const Eigen::VectorXd b = random_vector(K.rows(), 3);
    const Eigen::MatrixXd D(K);
    ASSERT_GT(D.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff(), 0.0);
    const Eigen::VectorXd exact = D.ldlt().solve(b);
    for (double tol : {1e-6, 1e-10}) {
      Eigen::VectorXd x;
      const BlockJacobiCgResult r = solve_block_jacobi_cg(K, b, tol, 500, x);
      ASSERT_EQ(r.status, Status::kConverged) << coupling << " " << tol;
      EXPECT_GT(r.iterations, 0);
      EXPECT_LE((K * x - b).norm(), 1.01 * tol * b.norm());
      // The error is bounded by the condition number times the residual (κ < 10 here).
      EXPECT_LE((x - exact).norm(), 10 * tol * exact.norm()) << coupling << " " << tol;
    }
  }
}

TEST(BlockJacobiCg, ReportsNegativeCurvature) {
  // Couplings larger than the blocks: indefinite, with positive definite 2×2 blocks.
  const Eigen::SparseMatrix<double> K = ring(50, 1.0, 3.0, 11);
  const Eigen::MatrixXd D(K);
  ASSERT_LT(D.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff(), 0.0);
  Eigen::VectorXd x;
  EXPECT_EQ(solve_block_jacobi_cg(K, random_vector(K.rows(), 5), 1e-10, 500, x).status, Status::kNegativeCurvature);
  // A 2×2 block that is not positive definite is refused before any iteration.
  Eigen::SparseMatrix<double> N = ring(10, 1.0, 0.1, 1);
  N.coeffRef(4, 4) = -1.0;
  EXPECT_EQ(solve_block_jacobi_cg(N, random_vector(N.rows(), 2), 1e-10, 500, x).status, Status::kNegativeCurvature);
}

TEST(BlockJacobiCg, ZeroRightHandSideAndIterationCap) {
  const Eigen::SparseMatrix<double> K = ring(100, 1.0, 0.3, 2);
  Eigen::VectorXd x;
  const BlockJacobiCgResult zero = solve_block_jacobi_cg(K, Eigen::VectorXd::Zero(K.rows()), 1e-10, 10, x);
  EXPECT_EQ(zero.status, Status::kConverged);
  EXPECT_EQ(x.norm(), 0.0);
  EXPECT_EQ(solve_block_jacobi_cg(K, random_vector(K.rows(), 1), 1e-14, 2, x).status, Status::kNotConverged);
}

TEST(BlockJacobiCg, RejectsBadShapes) {
  const Eigen::SparseMatrix<double> K = ring(10, 1.0, 0.1, 1);
  Eigen::VectorXd x;
  EXPECT_THROW(solve_block_jacobi_cg(K, Eigen::VectorXd::Ones(K.rows() + 1), 1e-10, 10, x), std::invalid_argument);
  Eigen::SparseMatrix<double> odd(3, 3);
  odd.setIdentity();
  odd.makeCompressed();
  EXPECT_THROW(solve_block_jacobi_cg(odd, Eigen::VectorXd::Ones(3), 1e-10, 10, x), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
