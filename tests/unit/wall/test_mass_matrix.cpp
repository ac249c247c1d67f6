// Verify that the P1 mass matrix of the current surface integrates products of P1 functions
// exactly (1ᵀM1 = area, xᵀM x against the closed form), that its upper-triangle pattern
// assembly equals a plain triplet assembly (P1 and P2), that lumping preserves row sums, that
// the mixed Voronoi areas partition the surface, and that the curved P2 sphere's area
// converges to 4π at fourth order.
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "geometry/quadrature/dunavant.hpp"

#include "shell_solver/mass_matrix.hpp"
#include "wall_test_mesh.hpp"

namespace capsim::wall {
namespace {

Eigen::SparseMatrix<double> from_pattern(const MassPattern& p, const std::vector<double>& v) {
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < p.n; ++j) {
    for (int k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) {
      t.emplace_back(p.row_ind[k], j, v[k]);
      if (p.row_ind[k] != j) t.emplace_back(j, p.row_ind[k], v[k]);
    }
  }
  Eigen::SparseMatrix<double> M(p.n, p.n);
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

double area(const geo::Points& X, const geo::Triangles& T) {
  double a = 0.0;
  for (int e = 0; e < T.rows(); ++e) {
    const Eigen::Vector3d x0 = X.row(T(e, 0)), x1 = X.row(T(e, 1)), x2 = X.row(T(e, 2));
    a += 0.5 * (x1 - x0).cross(x2 - x0).norm();
  }
  return a;
}

TEST(MassMatrix, PatternAssemblyEqualsTripletAssembly) {
  const geo::Mesh m = testing::icosphere(2);
  const geo::Points X = testing::deform(m.X);
  const MassPattern p = make_mass_pattern(m.T, m.num_nodes());
  // 7 entries per row on a closed triangulation: n diagonals + #edges upper entries.
  EXPECT_EQ(p.nnz(), m.num_nodes() + 3 * m.num_elements() / 2);
  const Eigen::SparseMatrix<double> A = from_pattern(p, assemble_consistent_mass(p, X, m.T));
  const Eigen::SparseMatrix<double> B = consistent_mass_matrix(X, m.T);
  EXPECT_LT((A - B).norm(), 1e-15 * B.norm());
}

TEST(MassMatrix, IntegratesP1ProductsExactly) {
  const geo::Mesh m = testing::icosphere(3);
  const geo::Points X = testing::deform(m.X);
  const Eigen::SparseMatrix<double> M = consistent_mass_matrix(X, m.T);
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(m.num_nodes());
  const double A = area(X, m.T);
  EXPECT_NEAR(one.dot(M * one), A, 1e-13 * A);
  // ∫ f² for a linear f on each flat triangle: A/6 (f0² + f1² + f2² + f0f1 + f1f2 + f2f0).
  const Eigen::VectorXd f = X.col(0) + 2.0 * X.col(2);
  double ref = 0.0;
  for (int e = 0; e < m.num_elements(); ++e) {
    const Eigen::Vector3d x0 = X.row(m.T(e, 0)), x1 = X.row(m.T(e, 1)), x2 = X.row(m.T(e, 2));
    const double a = 0.5 * (x1 - x0).cross(x2 - x0).norm();
    const double f0 = f(m.T(e, 0)), f1 = f(m.T(e, 1)), f2 = f(m.T(e, 2));
    ref += a / 6.0 * (f0 * f0 + f1 * f1 + f2 * f2 + f0 * f1 + f1 * f2 + f2 * f0);
  }
  EXPECT_NEAR(f.dot(M * f), ref, 1e-13 * ref);
  // Lumping keeps the row sums.
  const Eigen::VectorXd ml = assemble_lumped_mass(X, m.T);
  EXPECT_LT((ml - M * one).norm(), 1e-15 * ml.norm());
}

TEST(MassMatrix, P2PatternAssemblyEqualsTripletAssemblyAndAreaConverges) {
  double prev = 0.0;
  for (int s = 0; s <= 3; ++s) {
    const geo::Mesh m = testing::icosphere_p2(s);
    const MassPattern p = make_mass_pattern(m.T, m.num_nodes());
    const std::vector<double> v = assemble_consistent_mass_p2(p, m.X, m.T, geo::dunavant(6));
    const Eigen::SparseMatrix<double> A = from_pattern(p, v);
    const Eigen::SparseMatrix<double> B = consistent_mass_matrix(m.X, m.T);
    EXPECT_LT((A - B).norm(), 1e-15 * B.norm());
    // Area of the curved P2 sphere against 4π: O(h⁴) for isoparametric P2 on a sphere.
    const double err = std::abs(B.sum() - 4.0 * std::numbers::pi) / (4.0 * std::numbers::pi);
    if (s > 0) {
      std::printf("P2 sphere N_E %d: area error %.3e, rate %.2f\n", m.num_elements(), err, std::log2(prev / err));
      if (s >= 2) {
        EXPECT_GT(std::log2(prev / err), 4.0 - 0.2);
      }
    }
    prev = err;
  }
}

TEST(MassMatrix, VoronoiAreasPartitionTheSurface) {
  // Σ A_V = area on a deformed sphere (obtuse triangles included), and the two cases of the
  // mixed rule on single triangles: equilateral → A/3 each; obtuse at vertex 0 → A/2, A/4, A/4.
  const geo::Mesh m = testing::icosphere(3);
  const geo::Points X = testing::deform(m.X);
  EXPECT_NEAR(assemble_voronoi_mass(X, m.T).sum(), area(X, m.T), 1e-13 * area(X, m.T));
  geo::Triangles T(1, 3);
  T << 0, 1, 2;
  geo::Points P(3, 3);
  P << 0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0;
  const double A = std::sqrt(3.0) / 4;
  EXPECT_LT((assemble_voronoi_mass(P, T) - Eigen::Vector3d::Constant(A / 3)).norm(), 1e-15);
  P << 0, 0.1, 0, -1, 0, 0, 1, 0, 0;  // angle at vertex 0 ≈ 169°
  const double Ao = 0.1;
  EXPECT_LT((assemble_voronoi_mass(P, T) - Eigen::Vector3d(Ao / 2, Ao / 4, Ao / 4)).norm(), 1e-15);
}

TEST(MassMatrix, RejectsBadInput) {
  const geo::Mesh m = testing::icosphere(1);
  EXPECT_THROW(make_mass_pattern(m.T, 5), std::invalid_argument);
  const MassPattern p = make_mass_pattern(m.T, m.num_nodes());
  geo::Points bad(3, 3);
  EXPECT_THROW(assemble_consistent_mass(p, bad, m.T), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
