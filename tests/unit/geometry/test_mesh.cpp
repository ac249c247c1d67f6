// Verify that check_closed_surface accepts every generated sphere mesh and rejects, with a
// message naming the first offending element, edge or node, each kind of broken wall mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "geometry/icosphere.hpp"
#include "geometry/mesh.hpp"

namespace capsim::geo {
namespace {

std::string joined(const MeshCheck& c) {
  std::string s;
  for (const auto& p : c.problems) s += p + "\n";
  return s;
}

bool mentions(const MeshCheck& c, const std::string& word) {
  return std::any_of(c.problems.begin(), c.problems.end(),
                     [&](const std::string& p) { return p.find(word) != std::string::npos; });
}

// "(i, j)", as the messages print an edge.
std::string pair_text(int i, int j) {
  std::string s = std::to_string(i);
  s.insert(0, 1, '(');
  s.append(", ").append(std::to_string(j)).push_back(')');
  return s;
}

Mesh without_row(const Mesh& m, Eigen::Index r) {
  Mesh out = m;
  out.T.resize(m.T.rows() - 1, m.T.cols());
  out.T.topRows(r) = m.T.topRows(r);
  out.T.bottomRows(m.T.rows() - 1 - r) = m.T.bottomRows(m.T.rows() - 1 - r);
  return out;
}

TEST(CheckClosedSurface, AcceptsAllGeneratedMeshes) {
  for (const auto base : {BaseSolid::kIcosahedron, BaseSolid::kOctahedron})
    for (int s = 0; s <= 4; ++s)
      for (int order = 1; order <= 2; ++order) {
        const Mesh m = make_sphere(base, s, order);
        const MeshCheck c = check_closed_surface(m);
        EXPECT_TRUE(c.ok) << "s = " << s << ", order " << order << ":\n" << joined(c);
        EXPECT_TRUE(c.problems.empty());
      }
}

TEST(CheckClosedSurface, AcceptsSpheroidMeshes) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 2, 2);
  map_to_spheroid(m.X, 3.0, 37.0);
  EXPECT_TRUE(check_closed_surface(m).ok) << joined(check_closed_surface(m));
}

TEST(CheckClosedSurface, RejectsHole) {
  const Mesh m = without_row(make_sphere(BaseSolid::kIcosahedron, 1), 0);
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  ASSERT_TRUE(mentions(c, "boundary edges")) << joined(c);
  // Removing element 0 leaves its three edges open; the first is reported by its node indices.
  const Mesh full = make_sphere(BaseSolid::kIcosahedron, 1);
  EXPECT_TRUE(mentions(c, "3 boundary edges")) << joined(c);
  const int a = full.T(0, 0), b = full.T(0, 1), cc = full.T(0, 2);
  const bool names_an_edge =
      mentions(c, pair_text(b, a)) || mentions(c, pair_text(cc, b)) || mentions(c, pair_text(a, cc));
  EXPECT_TRUE(names_an_edge) << joined(c);
}

TEST(CheckClosedSurface, RejectsFlippedTriangle) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 2);
  std::swap(m.T(7, 1), m.T(7, 2));
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(mentions(c, "inconsistently oriented")) << joined(c);
  EXPECT_TRUE(mentions(c, "element 7")) << joined(c);
  EXPECT_FALSE(mentions(c, "boundary")) << joined(c);
}

TEST(CheckClosedSurface, RejectsInwardOrientation) {
  for (int order = 1; order <= 2; ++order) {
    Mesh m = make_sphere(BaseSolid::kOctahedron, 2, order);
    m.T.col(1).swap(m.T.col(2));
    if (order == 2) m.T.col(3).swap(m.T.col(5));  // keep m01, m12, m20 on the reversed edges
    const MeshCheck c = check_closed_surface(m);
    EXPECT_FALSE(c.ok);
    ASSERT_EQ(c.problems.size(), 1u) << joined(c);
    EXPECT_TRUE(mentions(c, "inward")) << joined(c);
  }
}

TEST(CheckClosedSurface, RejectsDuplicatedTriangle) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 1);
  const Eigen::Index n = m.T.rows();
  m.T.conservativeResize(n + 1, Eigen::NoChange);
  m.T.row(n) = m.T.row(3);
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(mentions(c, "3 non-manifold edges")) << joined(c);
  EXPECT_TRUE(mentions(c, "shared by 3 elements")) << joined(c);
}

TEST(CheckClosedSurface, RejectsIndexOutOfRange) {
  for (const int bad : {-1, 0}) {
    Mesh m = make_sphere(BaseSolid::kIcosahedron, 1);
    m.T(5, 1) = bad == 0 ? m.num_nodes() : bad;
    const MeshCheck c = check_closed_surface(m);
    EXPECT_FALSE(c.ok);
    EXPECT_TRUE(mentions(c, "out of range")) << joined(c);
    EXPECT_TRUE(mentions(c, "element 5, column 1")) << joined(c);
  }
}

TEST(CheckClosedSurface, RejectsZeroAreaElement) {
  // Move vertex 0 of element 4 onto the midpoint of the opposite edge: a flat sliver, while
  // the topology and the sign of the volume stay valid.
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 2);
  const int v = m.T(4, 0);
  m.X.row(v) = 0.5 * (m.X.row(m.T(4, 1)) + m.X.row(m.T(4, 2)));
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  ASSERT_EQ(c.problems.size(), 1u) << joined(c);
  EXPECT_TRUE(mentions(c, "zero-area elements; first: element 4")) << joined(c);
}

TEST(CheckClosedSurface, RejectsRepeatedVertex) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 1);
  m.T(2, 2) = m.T(2, 0);
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(mentions(c, "repeated vertex")) << joined(c);
}

TEST(CheckClosedSurface, RejectsUnreferencedNode) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 1);
  const Eigen::Index n = m.X.rows();
  m.X.conservativeResize(n + 1, Eigen::NoChange);
  m.X.row(n) << 2.0, 0.0, 0.0;
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(mentions(c, "unreferenced nodes; first: node " + std::to_string(n))) << joined(c);
}

TEST(CheckClosedSurface, RejectsNonManifoldVertex) {
  // Two octahedra touching at one vertex: every edge is fine, the shared vertex is pinched.
  const Mesh a = make_sphere(BaseSolid::kOctahedron, 0);
  int tip_a = -1, tip_b = -1;
  for (int i = 0; i < a.num_nodes(); ++i) {
    if (a.X(i, 0) > 0.5) tip_a = i;   // +e_x
    if (a.X(i, 0) < -0.5) tip_b = i;  // −e_x
  }
  ASSERT_GE(tip_a, 0);
  ASSERT_GE(tip_b, 0);
  const int n = a.num_nodes();
  Mesh m;
  m.X.resize(2 * n - 1, 3);
  m.X.topRows(n) = a.X;
  std::vector<int> map_b(n);
  for (int i = 0, k = n; i < n; ++i) {
    if (i == tip_b) {
      map_b[i] = tip_a;
    } else {
      m.X.row(k) = a.X.row(i) + Eigen::RowVector3d(2.0, 0.0, 0.0);
      map_b[i] = k++;
    }
  }
  m.T.resize(2 * a.T.rows(), 3);
  m.T.topRows(a.T.rows()) = a.T;
  for (Eigen::Index e = 0; e < a.T.rows(); ++e)
    for (int k = 0; k < 3; ++k) m.T(a.T.rows() + e, k) = map_b[a.T(e, k)];
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  ASSERT_EQ(c.problems.size(), 1u) << joined(c);
  EXPECT_TRUE(mentions(c, "non-manifold vertices")) << joined(c);
  EXPECT_TRUE(mentions(c, "first: node " + std::to_string(tip_a) + ":")) << joined(c);
}

TEST(CheckClosedSurface, RejectsInconsistentMidEdgeNode) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 1, 2);
  const Eigen::Index n = m.X.rows();
  m.X.conservativeResize(n + 1, Eigen::NoChange);
  m.X.row(n) = m.X.row(m.T(0, 3));
  m.T(0, 3) = static_cast<int>(n);  // element 0's edge 0–1 no longer shares its neighbour's node
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(mentions(c, "mid-edge node differs between neighbours")) << joined(c);
}

TEST(CheckClosedSurface, RejectsMissingMidEdgeNode) {
  // A P2 mesh whose mid-edge node was dropped from one element is caught as unreferenced,
  // and pointing the slot at a vertex instead is caught too.
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 0, 2);
  int mid = m.T(0, 4);
  // Replace every use of that mid node by a vertex of the mesh.
  for (Eigen::Index e = 0; e < m.T.rows(); ++e)
    for (int k = 3; k < 6; ++k)
      if (m.T(e, k) == mid) m.T(e, k) = m.T(0, 0);
  const MeshCheck c = check_closed_surface(m);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(mentions(c, "mid-edge nodes that are also vertices")) << joined(c);
  EXPECT_TRUE(mentions(c, "unreferenced nodes; first: node " + std::to_string(mid))) << joined(c);
}

TEST(CheckClosedSurface, RejectsBadShapes) {
  Mesh m = make_sphere(BaseSolid::kIcosahedron, 0, 1);
  m.order = 2;  // 3 columns but order 2
  EXPECT_FALSE(check_closed_surface(m).ok);
  EXPECT_TRUE(mentions(check_closed_surface(m), "columns"));
  m.order = 3;
  EXPECT_TRUE(mentions(check_closed_surface(m), "order"));
  EXPECT_FALSE(check_closed_surface(Mesh{}).ok);
}

TEST(UniqueEdges, CountsAndOrderFollowEuler) {
  // Closed genus-0 surface: V − E + F = 2, and 2E = 3F.
  for (const auto base : {BaseSolid::kIcosahedron, BaseSolid::kOctahedron})
    for (int s = 0; s <= 3; ++s) {
      const Mesh m = make_sphere(base, s, 2);
      const auto edges = unique_edges(m.T);
      const long F = m.num_elements();
      EXPECT_EQ(2 * static_cast<long>(edges.size()), 3 * F);
      const long V = m.num_nodes() - static_cast<long>(edges.size());  // P2: mids = edges
      EXPECT_EQ(V - static_cast<long>(edges.size()) + F, 2);
      EXPECT_TRUE(std::is_sorted(edges.begin(), edges.end()));
      EXPECT_TRUE(std::adjacent_find(edges.begin(), edges.end()) == edges.end());
      for (const auto& [i, j] : edges) {
        EXPECT_LT(i, j);
        EXPECT_LT(j, V);  // vertex edges only: mid-edge nodes never appear
      }
    }
}

}  // namespace
}  // namespace capsim::geo
