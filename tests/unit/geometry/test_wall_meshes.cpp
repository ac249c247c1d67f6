// Verify that the rigid wall meshes (geometry/walls/conduit_meshes.hpp) are closed where they
// must be, oriented into the fluid, of bounded element quality and of the exact area and volume
// of their flat-faced shapes (duct, constriction) or within the polygon error of the curved ones
// (tube, plane disc); that the axial grading is finest at its centre and ends exactly at the
// ends; and that check_rigid_wall names each kind of defect.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "geometry/walls/conduit_meshes.hpp"

namespace capsim::geo {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Vector3d centroid(const Mesh& m, int e) {
  return (m.X.row(m.T(e, 0)) + m.X.row(m.T(e, 1)) + m.X.row(m.T(e, 2))).transpose() / 3.0;
}
Eigen::Vector3d unit_normal(const Mesh& m, int e) {
  const Eigen::Vector3d a = m.X.row(m.T(e, 0)), b = m.X.row(m.T(e, 1)), c = m.X.row(m.T(e, 2));
  return (b - a).cross(c - a).normalized();
}

std::string defect(const RigidWallMesh& w) {
  try {
    check_rigid_wall(w);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(AxialGrading, IsFinestAtItsCentreAndEndsExactly) {
  const AxialGrading g{0.2, 1.0, 0.3, 0.8};
  const std::vector<double> x = g.stations(-9.0, 7.0);
  EXPECT_EQ(x.front(), -9.0);
  EXPECT_EQ(x.back(), 7.0);
  double h_min = 1e9, h_max = 0, worst_ratio = 1;
  for (size_t k = 1; k < x.size(); ++k) {
    const double h = x[k] - x[k - 1];
    ASSERT_GT(h, 0);
    h_min = std::min(h_min, h), h_max = std::max(h_max, h);
    if (k > 1) worst_ratio = std::max(worst_ratio, std::max(h / (x[k - 1] - x[k - 2]), (x[k - 1] - x[k - 2]) / h));
    // Near the centre the spacing is h0 (the run is stretched by less than one step).
    if (std::abs(x[k] - 1.0) < 1e-12) {
      EXPECT_NEAR(h, 0.2, 0.05);
    }
  }
  EXPECT_NEAR(h_min, 0.2, 0.05);
  EXPECT_LE(h_max, 0.8 * 1.3);
  EXPECT_LT(worst_ratio, 1.6);  // smooth grading
  EXPECT_THROW((AxialGrading{0.2, 0, 0, 0.1}.stations(0, 1)), std::invalid_argument);
  EXPECT_THROW((AxialGrading{0.2, 0, 0, 0.2}.stations(1, 0)), std::invalid_argument);
}

TEST(WallMeshes, CappedTubeIsClosedInwardAndNearTheCylinder) {
  const double R = 2.0, L = 12.0;
  const RigidWallMesh w = make_tube({R, -4.0, 8.0, true, {0.25, 0.0, 0.15, 0.6}});
  EXPECT_NO_THROW(check_rigid_wall(w, 20.0));
  EXPECT_EQ(w.side, FluidSide::kInside);
  const MeshQuality q = measure_quality(w.mesh);
  // Inscribed polygons: area and volume below the cylinder's by O((2π/n)²) = 3e-3 at n = 50.
  EXPECT_NEAR(q.area / (2 * kPi * R * L + 2 * kPi * R * R), 1.0, 5e-3);
  EXPECT_NEAR(-q.signed_volume / (kPi * R * R * L), 1.0, 5e-3);
  EXPECT_GT(q.min_angle_deg, 20.0);
  for (int e = 0; e < w.mesh.num_elements(); ++e) {
    const Eigen::Vector3d c = centroid(w.mesh, e), n = unit_normal(w.mesh, e);
    if (w.part[e] == WallPart::kLateral) {
      EXPECT_GT(n.dot(-Eigen::Vector3d(0, c.y(), c.z()).normalized()), 0.99);
    } else if (w.part[e] == WallPart::kInletCap) {
      EXPECT_GT(n.x(), 0.999);  // into the tube: +x at x_min
    } else {
      EXPECT_LT(n.x(), -0.999);
    }
  }
  // Every node on the cylinder or on a cap plane.
  for (int i = 0; i < w.mesh.num_nodes(); ++i) {
    const double r = w.mesh.X.row(i).tail<2>().norm(), x = w.mesh.X(i, 0);
    EXPECT_TRUE(std::abs(r - R) < 1e-12 || std::abs(x + 4) < 1e-12 || std::abs(x - 8) < 1e-12) << i;
  }
}

// Hemispherical caps: a smooth closed wall, every node on the cylinder or on a half-sphere of
// radius R about an end's centre, normals into the fluid, the capsule-shaped volume
// πR²L + (4/3)πR³ and area 2πRL + 4πR² within the inscribed polygons' O((2π/n)²).
TEST(WallMeshes, HemisphereCappedTubeIsClosedSmoothAndInward) {
  const double R = 2.0, L = 8.0;
  TubeSpec spec{R, -3.0, 5.0, true, {0.25, 0.0, 0.0, 0.25}};
  spec.caps = TubeCaps::kHemisphere;
  const RigidWallMesh w = make_tube(spec);
  EXPECT_NO_THROW(check_rigid_wall(w, 20.0));
  const MeshQuality q = measure_quality(w.mesh);
  EXPECT_NEAR(q.area / (2 * kPi * R * L + 4 * kPi * R * R), 1.0, 5e-3);
  EXPECT_NEAR(-q.signed_volume / (kPi * R * R * L + 4 * kPi * R * R * R / 3), 1.0, 5e-3);
  EXPECT_GT(q.min_angle_deg, 20.0);
  for (int i = 0; i < w.mesh.num_nodes(); ++i) {
    const Eigen::Vector3d x = w.mesh.X.row(i).transpose();
    const double r = x.tail<2>().norm();
    const double end = x.x() < -3.0 ? -3.0 : (x.x() > 5.0 ? 5.0 : x.x());
    EXPECT_NEAR(std::hypot(x.x() - end, r), R, 1e-12) << i;
  }
  double worst = 1.0;  // the largest angle between neighbouring elements' normals: no rim
  for (int e = 0; e < w.mesh.num_elements(); ++e) {
    const Eigen::Vector3d c = centroid(w.mesh, e), n = unit_normal(w.mesh, e);
    const double end = c.x() < -3.0 ? -3.0 : (c.x() > 5.0 ? 5.0 : c.x());
    worst = std::min(worst, n.dot(-(c - Eigen::Vector3d(end, 0, 0)).normalized()));
  }
  EXPECT_GT(worst, std::cos(10 * kPi / 180));  // every facet within 10° of the smooth wall's normal
}

TEST(WallMeshes, OpenTubeHasTwoBoundaryLoopsAndInwardNormals) {
  const RigidWallMesh w = make_tube({1.0, -3.0, 3.0, false, {0.2, 0.0, 0.0, 0.2}});
  EXPECT_EQ(w.side, FluidSide::kOpen);
  EXPECT_NO_THROW(check_rigid_wall(w, 30.0));
  const MeshQuality q = measure_quality(w.mesh);
  EXPECT_NEAR(q.area / (2 * kPi * 6.0), 1.0, 3e-3);
  for (int e = 0; e < w.mesh.num_elements(); ++e) {
    const Eigen::Vector3d c = centroid(w.mesh, e);
    EXPECT_GT(unit_normal(w.mesh, e).dot(-Eigen::Vector3d(0, c.y(), c.z()).normalized()), 0.99);
  }
}

TEST(WallMeshes, DuctHasTheExactAreaAndVolume) {
  const double a = 1.5, b = 1.0, L = 10.0;
  const RigidWallMesh w = make_duct({a, b, -5.0, 5.0, true, {0.25, 0.0, 0.2, 0.5}});
  EXPECT_NO_THROW(check_rigid_wall(w, 15.0));  // 15.3 deg at the caps' corners (1.5 × 1 rings)
  const MeshQuality q = measure_quality(w.mesh);
  EXPECT_NEAR(q.area, 2 * (2 * a + 2 * b) * L + 2 * 4 * a * b, 1e-10);
  EXPECT_NEAR(q.signed_volume, -4 * a * b * L, 1e-10);
  for (int i = 0; i < w.mesh.num_nodes(); ++i) {  // every node on a face of the box
    const double y = std::abs(w.mesh.X(i, 1)), z = std::abs(w.mesh.X(i, 2)), x = std::abs(w.mesh.X(i, 0));
    EXPECT_TRUE(std::abs(y - a) < 1e-12 || std::abs(z - b) < 1e-12 || std::abs(x - 5) < 1e-12) << i;
    EXPECT_LE(y, a + 1e-12);
    EXPECT_LE(z, b + 1e-12);
  }
}

TEST(WallMeshes, ParkDimitrakopoulosConstrictionHasTheExactShape) {
  // Channel side 4a, gap 2a × 2a over 2a (a = 1), from −12 to 12.
  const RigidWallMesh w = make_constriction({2.0, 1.0, 1.0, 2.0, -12.0, 12.0, {0.25, 0.0, 0.1, 0.75}});
  EXPECT_NO_THROW(check_rigid_wall(w, 15.0));
  const MeshQuality q = measure_quality(w.mesh);
  const double wide = 24.0 - 2.0;
  EXPECT_NEAR(q.signed_volume, -(16.0 * wide + 4.0 * 2.0), 1e-9);
  EXPECT_NEAR(q.area, 4 * 4.0 * wide + 4 * 2.0 * 2.0 + 2 * 16.0 + 2 * (16.0 - 4.0), 1e-9);
  int steps = 0;
  for (int e = 0; e < w.mesh.num_elements(); ++e)
    if (w.part[e] == WallPart::kStep) {
      ++steps;
      const double x = centroid(w.mesh, e).x();
      ASSERT_NEAR(std::abs(x), 1.0, 1e-12);
      EXPECT_NEAR(unit_normal(w.mesh, e).x(), x < 0 ? -1.0 : 1.0, 1e-12);  // into the fluid, away from the gap
    }
  EXPECT_GT(steps, 0);
  EXPECT_THROW(make_constriction({2.0, 2.0, 1.0, 2.0, -12, 12, {}}), std::invalid_argument);
  EXPECT_THROW(make_constriction({2.0, 1.0, 1.0, 2.0, -0.5, 12, {}}), std::invalid_argument);
}

TEST(WallMeshes, PlanePatchIsOpenUpwardAndGradedFromItsCentre) {
  const RigidWallMesh w = make_plane_patch({8.0, 0.5, -0.25, 0.2, 0.4, 1.5});
  EXPECT_EQ(w.side, FluidSide::kOpen);
  EXPECT_NO_THROW(check_rigid_wall(w, 20.0));
  const MeshQuality q = measure_quality(w.mesh);
  EXPECT_NEAR(q.area / (kPi * 64.0), 1.0, 5e-3);
  double near = 0, far = 0;
  for (int e = 0; e < w.mesh.num_elements(); ++e) {
    EXPECT_NEAR(unit_normal(w.mesh, e).z(), 1.0, 1e-12);
    const Eigen::Vector3d c = centroid(w.mesh, e);
    const Eigen::Vector3d a = w.mesh.X.row(w.mesh.T(e, 0)), b = w.mesh.X.row(w.mesh.T(e, 1));
    const double r = std::hypot(c.x() - 0.5, c.y() + 0.25);
    if (r < 0.5) near = std::max(near, (b - a).norm());
    if (r > 7.0) far = std::max(far, (b - a).norm());
  }
  EXPECT_LT(near, 2 * 0.2);  // h0 = 0.2 under the capsule
  EXPECT_GT(far, 1.0);
}

// The square patch: exact area (2r)² (flat, straight sides), open, upward, corners at (±r, ±r).
TEST(WallMeshes, SquarePlanePatchHasTheExactAreaAndCorners) {
  PlaneSpec spec{6.0, 0.5, -0.25, 0.2, 0.4, 1.5};
  spec.shape = PlaneShape::kSquare;
  const RigidWallMesh w = make_plane_patch(spec);
  EXPECT_EQ(w.side, FluidSide::kOpen);
  EXPECT_NO_THROW(check_rigid_wall(w, 15.0));
  const MeshQuality q = measure_quality(w.mesh);
  EXPECT_NEAR(q.area, 144.0, 1e-9);
  EXPECT_GT(q.min_angle_deg, 15.0);
  for (int e = 0; e < w.mesh.num_elements(); ++e) EXPECT_NEAR(unit_normal(w.mesh, e).z(), 1.0, 1e-12);
  double x_max = -1e9, y_min = 1e9;
  for (int i = 0; i < w.mesh.num_nodes(); ++i) {
    x_max = std::max(x_max, w.mesh.X(i, 0)), y_min = std::min(y_min, w.mesh.X(i, 1));
    EXPECT_LE(std::abs(w.mesh.X(i, 0) - 0.5), 6.0 + 1e-12);
    EXPECT_LE(std::abs(w.mesh.X(i, 1) + 0.25), 6.0 + 1e-12);
  }
  EXPECT_NEAR(x_max, 6.5, 1e-12);
  EXPECT_NEAR(y_min, -6.25, 1e-12);
}

TEST(RigidWallCheck, NamesEachDefect) {
  const RigidWallMesh good = make_tube({1.0, -2.0, 2.0, true, {0.3, 0.0, 0.0, 0.3}});
  ASSERT_EQ(defect(good), "");
  RigidWallMesh flipped = good;
  flip_orientation(flipped.mesh);
  EXPECT_NE(defect(flipped).find("normals point outward"), std::string::npos) << defect(flipped);
  flipped.side = FluidSide::kOutside;  // the same surface read as a body: fine
  EXPECT_EQ(defect(flipped), "");

  RigidWallMesh hole = good;
  hole.mesh.T.conservativeResize(hole.mesh.num_elements() - 1, 3);
  hole.part.pop_back();
  EXPECT_NE(defect(hole).find("boundary edge"), std::string::npos) << defect(hole);

  RigidWallMesh one_flipped = good;
  std::swap(one_flipped.mesh.T(3, 1), one_flipped.mesh.T(3, 2));
  EXPECT_NE(defect(one_flipped).find("oriented oppositely"), std::string::npos) << defect(one_flipped);

  RigidWallMesh labels = good;
  labels.part.pop_back();
  EXPECT_NE(defect(labels).find("part labels"), std::string::npos);

  RigidWallMesh degenerate = good;
  degenerate.mesh.X.row(degenerate.mesh.T(0, 2)) =
      0.5 * (degenerate.mesh.X.row(degenerate.mesh.T(0, 0)) + degenerate.mesh.X.row(degenerate.mesh.T(0, 1)));
  EXPECT_NE(defect(degenerate).find("degenerate"), std::string::npos) << defect(degenerate);

  RigidWallMesh bad_index = good;
  bad_index.mesh.T(5, 0) = bad_index.mesh.num_nodes();
  EXPECT_NE(defect(bad_index).find("out of range"), std::string::npos);

  RigidWallMesh open = make_tube({1.0, -2.0, 2.0, false, {0.3, 0.0, 0.0, 0.3}});
  open.side = FluidSide::kInside;
  EXPECT_NE(defect(open).find("boundary edge"), std::string::npos);

  RigidWallMesh dented = good;  // push a lateral node through the opposite wall: triangles cross
  for (int i = 0; i < dented.mesh.num_nodes(); ++i)
    if (std::abs(dented.mesh.X(i, 0)) < 0.2 && dented.mesh.X.row(i).tail<2>().norm() > 0.99) {
      dented.mesh.X.row(i).tail<2>() *= -1.5;
      break;
    }
  EXPECT_NE(defect(dented).find("cross"), std::string::npos) << defect(dented);
  EXPECT_NE(defect(good).size(), 1u);
  try {
    check_rigid_wall(good, 89.0);
    ADD_FAILURE() << "quality threshold not applied";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("smallest angle"), std::string::npos);
  }
}

}  // namespace
}  // namespace capsim::geo
