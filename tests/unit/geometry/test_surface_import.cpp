// Verify that orient_closed_surface accepts the generated meshes (turning inverted ones outward)
// and names the first defect of each kind of broken surface, that the grid search for crossing
// triangles finds what an all-pairs search finds, and that centring and scaling give volume 4π/3
// and centroid 0.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <string>

#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"
#include "geometry/surface_import.hpp"

namespace capsim::geo {
namespace {

Mesh sphere(int s = 2) { return make_sphere(BaseSolid::kIcosahedron, s); }

std::string defect_of(const Points& X, Triangles T) {
  const auto d = orient_closed_surface(X, T);
  return d ? d->problem : "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// A tetrahedron (4 vertices, 4 outward triangles) with its vertices shifted by `offset` indices.
Triangles tetrahedron_faces(int offset) {
  Triangles T(4, 3);
  T << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return T.array() + offset;
}

/// The pair an O(N²) loop over all triangle pairs finds (the reference for the grid search).
std::optional<std::array<int, 2>> crossing_by_all_pairs(const Points& X, const Triangles& T) {
  for (int e = 0; e < T.rows(); ++e)
    for (int f = e + 1; f < T.rows(); ++f) {
      Triangles two(2, 3);
      two << T.row(e), T.row(f);
      if (find_crossing_triangles(X, two)) return std::array<int, 2>{e, f};
    }
  return std::nullopt;
}

TEST(OrientClosedSurface, AcceptsTheSpheresAndTurnsAnInvertedOneOutward) {
  for (int s : {0, 1, 3}) {
    const Mesh m = sphere(s);
    Triangles T = m.T;
    EXPECT_FALSE(orient_closed_surface(m.X, T)) << s;
    EXPECT_EQ(T, m.T);  // already outward: untouched
    Triangles inverted = m.T;
    inverted.col(1).swap(inverted.col(2));
    EXPECT_FALSE(orient_closed_surface(m.X, inverted));
    EXPECT_EQ(inverted, m.T);  // every triangle flipped back
  }
}

TEST(OrientClosedSurface, NamesTheFirstDefectOfEachKind) {
  const Mesh m = sphere();
  Triangles open(m.T.rows() - 1, 3);
  open << m.T.topRows(7), m.T.bottomRows(m.T.rows() - 8);
  EXPECT_TRUE(contains(defect_of(m.X, open), "has no neighbour: the surface is open")) << defect_of(m.X, open);
  Triangles flipped = m.T;
  std::swap(flipped(5, 1), flipped(5, 2));
  EXPECT_TRUE(contains(defect_of(m.X, flipped), "triangle 5 is oriented against its neighbours (1 of 320"))
      << defect_of(m.X, flipped);
  Points Xn = m.X;
  Xn(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(contains(defect_of(Xn, m.T), "vertex 3 (used by triangle")) << defect_of(Xn, m.T);
  // A fourth vertex on edge (T(0,0), T(0,1)): a fin of one triangle makes that edge 3-fold.
  Points Xf(m.X.rows() + 1, 3);
  Xf << m.X, Eigen::RowVector3d(0, 0, 3);
  Triangles fin(m.T.rows() + 1, 3);
  fin << m.T, Eigen::RowVector3i(m.T(0, 0), m.T(0, 1), static_cast<int>(m.X.rows()));
  EXPECT_TRUE(contains(defect_of(Xf, fin), "is shared by 3 triangles, among them triangle 0")) << defect_of(Xf, fin);
  Triangles repeated = m.T;
  repeated(9, 2) = repeated(9, 0);
  EXPECT_TRUE(contains(defect_of(m.X, repeated), "triangle 9 repeats a vertex")) << defect_of(m.X, repeated);
}

TEST(OrientClosedSurface, RefusesCrossingsSeparatePiecesAndPinchedVertices) {
  // A vertex pushed through the far side: one piece, the same topology, its fan crosses the wall.
  const Mesh m = sphere();
  Points pushed = m.X;
  pushed.row(0) *= -1.5;
  EXPECT_TRUE(contains(defect_of(pushed, m.T), "cross each other: the surface intersects itself"))
      << defect_of(pushed, m.T);
  // Two tetrahedra, the second shifted half its size into the first: two crossing pieces.
  Points X(8, 3);
  X << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.2, 0.2, 0.2, 1.2, 0.2, 0.2, 0.2, 1.2, 0.2, 0.2, 0.2, 1.2;
  Triangles two(8, 3);
  two << tetrahedron_faces(0), tetrahedron_faces(4);
  EXPECT_TRUE(contains(defect_of(X, two), "cross each other")) << defect_of(X, two);
  X.bottomRows(4).array() += 5.0;  // apart: two pieces
  EXPECT_TRUE(contains(defect_of(X, two), "has 2 separate pieces (triangle 4 is the first of the second one)"))
      << defect_of(X, two);
  // Sharing vertex 0 tip to tip (the second mirrored through it): one point, two fans.
  Points tips(7, 3);
  tips << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
  Triangles pinched(8, 3);
  pinched << tetrahedron_faces(0), tetrahedron_faces(3);
  pinched.block(4, 0, 4, 3) = (pinched.block(4, 0, 4, 3).array() == 3).select(0, pinched.block(4, 0, 4, 3));
  EXPECT_TRUE(contains(defect_of(tips, pinched), "vertex 0 joins 6 triangles that do not form one fan"))
      << defect_of(tips, pinched);
}

TEST(FindCrossingTriangles, TheGridFindsWhatAllPairsFind) {
  const Mesh m = sphere(2);
  EXPECT_FALSE(find_crossing_triangles(m.X, m.T));
  for (int v : {0, 17, 100}) {
    Points X = m.X;
    X.row(v) *= -1.5;
    const auto grid = find_crossing_triangles(X, m.T), all = crossing_by_all_pairs(X, m.T);
    ASSERT_TRUE(grid && all) << v;
    EXPECT_EQ(*grid, *all) << v;
  }
}

TEST(CentreAndScale, GivesVolumeFourThirdsPiAndCentroidZero) {
  Mesh m = sphere(2);
  map_to_spheroid(m.X, 2.0, 30.0);
  m.X = (3.7 * m.X).rowwise() + Eigen::RowVector3d(10, -20, 30);
  centre_and_scale_to_unit_radius(m.X, m.T);
  const VolumeMoments v = volume_moments(m.X, m.T);
  EXPECT_NEAR(v.volume, 4 * std::numbers::pi / 3, 1e-12 * v.volume);
  EXPECT_LT(v.centroid.norm(), 1e-12);
}

TEST(ProjectRadially, RecoversTheSphereOfAScaledSphereAndRefusesAnInvertedFan) {
  const Mesh m = sphere(2);
  Points X = 2.5 * m.X;
  EXPECT_EQ(project_radially_on_unit_sphere(X, m.T), -1);
  EXPECT_LT((X - m.X).cwiseAbs().maxCoeff(), 1e-15);
  Points dented = m.X;
  dented.row(0) *= -0.5;  // through the centre: its fan faces the origin the wrong way
  const Points before = dented;
  const int e = project_radially_on_unit_sphere(dented, m.T);
  ASSERT_GE(e, 0);
  EXPECT_TRUE(m.T(e, 0) == 0 || m.T(e, 1) == 0 || m.T(e, 2) == 0);
  EXPECT_EQ(dented, before);
}

TEST(DropUnusedVertices, KeepsTheOrderOfTheOthers) {
  const Mesh m = sphere(1);
  Points X(m.X.rows() + 2, 3);
  X << Eigen::RowVector3d(9, 9, 9), m.X, Eigen::RowVector3d(8, 8, 8);
  Triangles T = m.T.array() + 1;
  drop_unused_vertices(X, T);
  EXPECT_EQ(X, m.X);
  EXPECT_EQ(T, m.T);
}

}  // namespace
}  // namespace capsim::geo
