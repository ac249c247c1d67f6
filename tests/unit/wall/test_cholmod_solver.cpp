// Verify that the CHOLMOD wrapper solves SPD systems as a dense Eigen::LLT does, reuses its
// symbolic analysis across factorisations of new values, reports an indefinite or singular
// matrix as not positive definite, and maps every CHOLMOD status (unknown ones included).
#include <gtest/gtest.h>

#include <cholmod.h>
#include <Eigen/Cholesky>
#include <Eigen/SparseCore>
#include <random>

#include "shell_solver/mass_matrix.hpp"
#include "shell_solver/sparse/cholmod_solver.hpp"
#include "wall_test_mesh.hpp"

namespace capsim::wall {
namespace {

using Code = SparseStatus::Code;

// A sparse SPD matrix: 2D Laplacian-like band plus a random symmetric perturbation pattern,
// made diagonally dominant.
Eigen::SparseMatrix<double> random_spd(int n, unsigned seed, double shift = 1.0) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> idx(0, n - 1);
  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd rowsum = Eigen::VectorXd::Zero(n);
  auto add = [&](int i, int j, double v) {
    t.emplace_back(i, j, v);
    t.emplace_back(j, i, v);
    rowsum(i) += std::abs(v);
    rowsum(j) += std::abs(v);
  };
  for (int i = 0; i + 1 < n; ++i) add(i, i + 1, u(gen));
  for (int k = 0; k < 3 * n; ++k) {
    const int i = idx(gen), j = idx(gen);
    if (i != j) add(i, j, u(gen));
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, rowsum(i) + shift);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

TEST(CholmodSolver, MatchesDenseLLT) {
  const int n = 200;
  Eigen::SparseMatrix<double> A = random_spd(n, 3);
  CholmodSolver s;
  ASSERT_TRUE(s.analyse(A).ok());
  ASSERT_TRUE(s.factorize(A).ok());
  std::mt19937 gen(5);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd B(n, 3);
  for (int i = 0; i < B.size(); ++i) B.data()[i] = nd(gen);
  Eigen::MatrixXd X;
  const SparseStatus st = s.solve(B, X);
  ASSERT_TRUE(st.ok()) << st.message;
  const Eigen::MatrixXd Xd = Eigen::MatrixXd(A).llt().solve(B);
  EXPECT_LT((X - Xd).norm(), 1e-12 * Xd.norm());
  EXPECT_LT((A * X - B).norm(), 1e-12 * B.norm());
}

TEST(CholmodSolver, UpperTriangleAloneIsEnough) {
  const int n = 50;
  Eigen::SparseMatrix<double> A = random_spd(n, 8);
  Eigen::SparseMatrix<double> U = A.triangularView<Eigen::Upper>();
  U.makeCompressed();
  CholmodSolver s;
  ASSERT_TRUE(s.analyse(U).ok());
  ASSERT_TRUE(s.factorize(U).ok());
  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(n, 1), X;
  ASSERT_TRUE(s.solve(B, X).ok());
  EXPECT_LT((A * X - B).norm(), 1e-12 * B.norm());
}

TEST(CholmodSolver, ReusesTheAnalysisForNewValues) {
  // The consistent mass matrix of a sphere mesh and of a deformed one share the pattern.
  const geo::Mesh m = testing::icosphere(2);
  const MassPattern p = make_mass_pattern(m.T, m.num_nodes());
  CholmodSolver s;
  ASSERT_TRUE(s.analyse(m.num_nodes(), p.col_ptr.data(), p.row_ind.data()).ok());
  for (const geo::Points& X : {m.X, testing::deform(m.X)}) {
    const std::vector<double> v = assemble_consistent_mass(p, X, m.T);
    ASSERT_TRUE(s.factorize(v.data()).ok());
    const Eigen::SparseMatrix<double> M = consistent_mass_matrix(X, m.T);
    Eigen::MatrixXd B = Eigen::MatrixXd::Random(m.num_nodes(), 3), Q;
    ASSERT_TRUE(s.solve(B, Q).ok());
    const Eigen::MatrixXd Qd = Eigen::MatrixXd(M).llt().solve(B);
    EXPECT_LT((Q - Qd).norm(), 1e-12 * Qd.norm());
  }
}

TEST(CholmodSolver, DetectsAnIndefiniteMatrix) {
  const int n = 60;
  Eigen::SparseMatrix<double> A = random_spd(n, 11);
  A.coeffRef(17, 17) = -A.coeff(17, 17);  // same pattern, one large negative pivot
  CholmodSolver s;
  ASSERT_TRUE(s.analyse(A).ok());
  const SparseStatus st = s.factorize(A);
  EXPECT_EQ(st.code, Code::kNotPositiveDefinite) << st.message;
  EXPECT_FALSE(st.message.empty());
  EXPECT_FALSE(s.factorized());
  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(n, 1), X;
  EXPECT_EQ(s.solve(B, X).code, Code::kNotAnalysed);
  // Symmetric indefinite with all-positive diagonal: [[1, 2], [2, 1]] (eigenvalues 3, −1).
  Eigen::SparseMatrix<double> K(2, 2);
  K.insert(0, 0) = 1.0;
  K.insert(0, 1) = 2.0;
  K.insert(1, 0) = 2.0;
  K.insert(1, 1) = 1.0;
  K.makeCompressed();
  ASSERT_TRUE(s.analyse(K).ok());
  EXPECT_EQ(s.factorize(K).code, Code::kNotPositiveDefinite);
  // Singular positive semi-definite: [[1, 1], [1, 1]].
  K.coeffRef(0, 1) = 1.0;
  K.coeffRef(1, 0) = 1.0;
  ASSERT_TRUE(s.analyse(K).ok());
  EXPECT_EQ(s.factorize(K).code, Code::kNotPositiveDefinite);
  // And a good matrix on the same solver afterwards works again.
  ASSERT_TRUE(s.analyse(A = random_spd(n, 12)).ok());
  EXPECT_TRUE(s.factorize(A).ok());
}

TEST(CholmodSolver, RejectsWrongCallOrderAndChangedPatterns) {
  CholmodSolver s;
  const Eigen::SparseMatrix<double> A = random_spd(30, 1);
  EXPECT_EQ(s.factorize(A).code, Code::kNotAnalysed);
  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(30, 1), X;
  EXPECT_EQ(s.solve(B, X).code, Code::kNotAnalysed);
  ASSERT_TRUE(s.analyse(A).ok());
  EXPECT_EQ(s.factorize(random_spd(30, 2)).code, Code::kNotAnalysed);  // other pattern
  ASSERT_TRUE(s.factorize(A).ok());
  Eigen::MatrixXd Bbad = Eigen::MatrixXd::Ones(29, 1);
  EXPECT_EQ(s.solve(Bbad, X).code, Code::kInvalid);
  // Unsorted / out-of-range row indices are invalid input.
  const int col_ptr[] = {0, 2, 3};
  const int rows_bad[] = {1, 0, 1};
  EXPECT_EQ(s.analyse(2, col_ptr, rows_bad).code, Code::kInvalid);
  const int rows_oob[] = {0, 5, 1};
  EXPECT_EQ(s.analyse(2, col_ptr, rows_oob).code, Code::kInvalid);
}

TEST(CholmodSolver, MapsEveryStatus) {
  struct Row {
    int status;
    Code code;
  };
  const Row rows[] = {
      {CHOLMOD_OK, Code::kOk},
      {CHOLMOD_NOT_POSDEF, Code::kNotPositiveDefinite},
      {CHOLMOD_DSMALL, Code::kSmallDiagonal},
      {CHOLMOD_OUT_OF_MEMORY, Code::kOutOfMemory},
      {CHOLMOD_TOO_LARGE, Code::kTooLarge},
      {CHOLMOD_INVALID, Code::kInvalid},
      {CHOLMOD_NOT_INSTALLED, Code::kNotInstalled},
      {CHOLMOD_GPU_PROBLEM, Code::kGpuProblem},
      {-77, Code::kUnknown},
      {42, Code::kUnknown},
  };
  for (const auto& r : rows) {
    const SparseStatus s = map_cholmod_status(r.status, "here");
    EXPECT_EQ(s.code, r.code) << r.status;
    EXPECT_EQ(s.cholmod_status, r.status);
    EXPECT_EQ(s.ok(), r.code == Code::kOk);
    if (!s.ok()) {
      EXPECT_NE(s.message.find("here"), std::string::npos);
      EXPECT_NE(s.message.find(std::to_string(r.status)), std::string::npos);
    }
    EXPECT_STRNE(to_string(s.code), "");
  }
}

}  // namespace
}  // namespace capsim::wall
