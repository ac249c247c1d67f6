// Verify that the curved-geometry lift of P1 walls (curved_geometry.hpp) is exact where it
// should be: Max's vertex normals are the sphere normals on an icosphere, the lifted mid-edge
// points lie on the sphere to O(h⁴), the lifted P2 triangles reproduce the sphere's area at
// fourth order, and a flat wall stays flat.
#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "fluid_solver/element_map.hpp"
#include "fluid_test_support.hpp"
#include "geometry/curved_geometry.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid::testing {
namespace {

double lifted_area(const geo::Mesh& m) {
  const geo::EdgeTopology topo(m.T);
  geo::Triangles Tg;
  const geo::Points Xg = geo::lift_to_p2(m.X, m.T, topo, Tg);
  const Discretization d{Xg, Tg, 2, m.T, 1};
  const geo::TriangleRule r = geo::dunavant(6);
  double area = 0;
  for (int e = 0; e < m.num_elements(); ++e)
    for (int k = 0; k < r.size(); ++k) area += r.w[k] * map_point(d, e, r.xi[k], r.eta[k]).jac;
  return area;
}

TEST(CurvedGeometry, VertexNormalsAndMidEdgePointsLieOnTheSphere) {
  double err[3], h[3];
  for (int k = 0; k < 3; ++k) {
    const geo::Mesh& m = sphere(k + 2);
    const geo::Points N = geo::vertex_normals(m.X, m.T);
    EXPECT_LT((N - normals(m.X)).cwiseAbs().maxCoeff(), 1e-12);
    const geo::EdgeTopology topo(m.T);
    geo::Triangles Tg;
    const geo::Points Xg = geo::lift_to_p2(m.X, m.T, topo, Tg);
    ASSERT_EQ(Xg.rows(), m.num_nodes() + static_cast<Eigen::Index>(topo.edges.size()));
    err[k] = (Xg.bottomRows(Xg.rows() - m.num_nodes()).rowwise().norm().array() - 1.0).abs().maxCoeff();
    h[k] = mean_edge(m);
  }
  std::printf("mid-edge radius error: %.2e %.2e %.2e\n", err[0], err[1], err[2]);
  EXPECT_GT(order(err[1], err[2], h[1], h[2]), 3.8);
}

TEST(CurvedGeometry, LiftedAreaConvergesAtFourthOrder) {
  double e[3], h[3];
  for (int k = 0; k < 3; ++k) {
    const geo::Mesh& m = sphere(k + 2);
    e[k] = std::abs(lifted_area(m) - 4 * std::numbers::pi) / (4 * std::numbers::pi);
    h[k] = mean_edge(m);
  }
  std::printf("lifted area error: %.2e %.2e %.2e\n", e[0], e[1], e[2]);
  EXPECT_GT(order(e[1], e[2], h[1], h[2]), 3.5);
}

TEST(CurvedGeometry, FlatWallStaysFlat) {
  // A cube's faces: coplanar neighbours keep their mid-edge points on the chord.
  geo::Points X(4, 3);
  X << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  geo::Triangles T(2, 3);
  T << 0, 1, 2, 0, 2, 3;
  const geo::EdgeTopology topo(T);
  geo::Triangles Tg;
  const geo::Points Xg = geo::lift_to_p2(X, T, topo, Tg);
  EXPECT_LT(Xg.col(2).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace capsim::fluid::testing
