// Verify that the near-field operator blocks (fluid_solver/near_operator.hpp) are the full
// operator's near part: for a load on one node j (q_j = e_c, zero elsewhere, λ = 1, quiescent),
// the full solver's velocity at j itself (every element carrying the load holds the target, so
// the solver integrates all of them accurately) equals the block A_jj e_c to round-off, and at
// every other target i with a block, A_ij e_c plus the regular 12-point rule on the elements of
// j outside i's near set (what the solver adds there) equals the full velocity to round-off; on
// flat and curved geometry, P1 and P2; that the blocks are sparse; and that they scale with
// 2/(1 + λ).
#include <gtest/gtest.h>

#include <cmath>

#include <numbers>
#include "fluid_solver/bim_solver.hpp"
#include "fluid_solver/element_map.hpp"
#include "fluid_solver/near_operator.hpp"
#include "geometry/curved_geometry.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/quadrature/dunavant.hpp"

using namespace capsim;
using namespace capsim::fluid;

namespace {
struct Case {
  int order;
  WallGeometry geometry;
};

// −(1/8π) Σ ∫_e J(y − x_i) N_j dS by the solver's regular rule over the elements e of node j that
// are not in target i's near set (not holding i, centre at ≥ 2 ρ_e: near_ratio 0.5), column c:
// what the full solver adds for them at target i.
Eigen::Vector3d far_part(const Discretization& d, const geo::NodeIncidence& inc, const Eigen::Vector3d& x, int i, int j,
                         int c) {
  const geo::TriangleRule& rule = geo::dunavant(6);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = inc.offset[j]; k < inc.offset[j + 1]; ++k) {
    const auto [e, a] = inc.element_local[k];
    bool holds_i = false;
    for (int b = 0; b < 3 * d.order; ++b) holds_i = holds_i || d.T(e, b) == i;
    const Eigen::Vector3d centre = ElementMap(d, e).position(1.0 / 3, 1.0 / 3);
    double rho = 0;
    for (int b = 0; b < 3 * d.geo_order; ++b) rho = std::max(rho, (d.Xg.row(d.Tg(e, b)).transpose() - centre).norm());
    if (holds_i || (x - centre).norm() < 2.0 * rho) continue;
    for (int g = 0; g < rule.size(); ++g) {
      const SurfacePoint p = map_point(d, e, rule.xi[g], rule.eta[g]);
      const Eigen::Vector3d r = p.y - x;
      const double rn = r.norm();
      const Eigen::Vector3d Jc = Eigen::Vector3d::Unit(c) / rn + r * r(c) / (rn * rn * rn);
      sum += rule.w[g] * p.jac * p.N[a] * Jc;
    }
  }
  return -sum / (8.0 * std::numbers::pi);
}

void check(const Case& c) {
  const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2, c.order);
  geo::Points X = mesh.X;
  X.col(0) *= 1.3;  // an ellipsoid: no symmetry makes blocks alike
  X.col(2) *= 0.8;
  physics::BackgroundFlow flow;
  flow.kind = physics::FlowKind::kQuiescent;
  BimOptions o;
  o.quadrature = QuadratureMode::kFull;
  o.geometry = c.geometry;
  const BoundaryIntegralSolver solver(mesh, flow, o);
  const NearFieldOperator op(mesh, o);
  const OperatorBlocks B = op.blocks(X);
  const int n = mesh.num_nodes();
  ASSERT_GT(B.size(), static_cast<size_t>(n));
  EXPECT_LT(B.size(), static_cast<size_t>(60 * n));  // sparse: a few rings per node
  geo::Points Xg;
  geo::Triangles Tg;
  const bool lift = c.order == 1 && c.geometry == WallGeometry::kCurved;
  if (lift) Xg = geo::lift_to_p2(X, mesh.T, geo::EdgeTopology(mesh.T), Tg);
  const Discretization d =
      lift ? Discretization{Xg, Tg, 2, mesh.T, 1} : Discretization{X, mesh.T, c.order, mesh.T, c.order};
  const geo::NodeIncidence inc(mesh.T, n);
  double worst_self = 0, worst_other = 0, scale = 0;
  int others = 0;
  for (int j : {0, 17, n / 2}) {
    for (int comp = 0; comp < 3; ++comp) {
      geo::Points q = geo::Points::Zero(n, 3);
      q(j, comp) = 1.0;
      const geo::Points v = solver.evaluate(0.0, X, q).velocity;
      for (size_t b = 0; b < B.size(); ++b) {
        if (B.col[b] != j) continue;
        const int i = B.row[b];
        const Eigen::Vector3d far =
            i == j ? Eigen::Vector3d::Zero() : far_part(d, inc, X.row(i).transpose(), i, j, comp);
        others += i != j;
        for (int r = 0; r < 3; ++r) {
          const double a = B.values[9 * b + 3 * r + comp] + far(r), full = v(i, r);
          scale = std::max(scale, std::abs(full));
          double& worst = i == j ? worst_self : worst_other;
          worst = std::max(worst, std::abs(a - full));
        }
      }
    }
  }
  EXPECT_LT(worst_self, 1e-13 * scale) << "order " << c.order;
  EXPECT_LT(worst_other, 1e-13 * scale) << "order " << c.order;
  EXPECT_GT(others, 3 * 3 * 6);
  EXPECT_GT(scale, 1e-3);
}
}  // namespace

TEST(NearFieldOperator, IsTheFullOperatorsNearPartFlatP1) { check({1, WallGeometry::kFlat}); }
TEST(NearFieldOperator, IsTheFullOperatorsNearPartCurvedP1) { check({1, WallGeometry::kCurved}); }
TEST(NearFieldOperator, IsTheFullOperatorsNearPartP2) { check({2, WallGeometry::kCurved}); }

TEST(NearFieldOperator, ScalesWithTwoOverOnePlusLambda) {
  const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  BimOptions o;
  const OperatorBlocks a = NearFieldOperator(mesh, o).blocks(mesh.X);
  o.viscosity_ratio = 3.0;
  const OperatorBlocks b = NearFieldOperator(mesh, o).blocks(mesh.X);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.values.size(); ++k) EXPECT_NEAR(b.values[k], 0.5 * a.values[k], 1e-15);
}
