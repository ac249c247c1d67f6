// Verify that make_sphere builds the seed's meshes (section 3.2, Table 3.1) with the right
// counts, nodes on the unit sphere, outward counter-clockwise triangles and P2 mid-edge nodes,
// and that map_to_spheroid gives the equal-volume tilted spheroid of seed Eq. 6.1 / Fig. 6.1.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "geometry/ellipsoid.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/mesh.hpp"
#include "geometry/surface.hpp"

namespace capsim::geo {
namespace {

long pow4(int s) { return 1L << (2 * s); }

TEST(MakeSphere, CountsForIcosahedronAndOctahedron) {
  for (int s = 0; s <= 4; ++s) {
    const long F_ico = 20 * pow4(s), V_ico = 10 * pow4(s) + 2;
    const long F_oct = 8 * pow4(s), V_oct = 4 * pow4(s) + 2;
    for (int order = 1; order <= 2; ++order) {
      const Mesh ico = make_sphere(BaseSolid::kIcosahedron, s, order);
      const Mesh oct = make_sphere(BaseSolid::kOctahedron, s, order);
      // P2 adds one node per edge, E = 3F/2.
      const long extra_ico = order == 2 ? 3 * F_ico / 2 : 0, extra_oct = order == 2 ? 3 * F_oct / 2 : 0;
      EXPECT_EQ(ico.num_elements(), F_ico) << "s = " << s;
      EXPECT_EQ(ico.num_nodes(), V_ico + extra_ico) << "s = " << s;
      EXPECT_EQ(oct.num_elements(), F_oct) << "s = " << s;
      EXPECT_EQ(oct.num_nodes(), V_oct + extra_oct) << "s = " << s;
      EXPECT_EQ(ico.order, order);
      EXPECT_EQ(ico.T.cols(), 3 * order);
      EXPECT_EQ(oct.T.cols(), 3 * order);
    }
  }
}

TEST(MakeSphere, MatchesSeedTable31) {
  // Seed Table 3.1 (N_E, N_N, Δx/ℓ) and the P2 mesh of sections 6.2/7.2 (1280 elements,
  // 2562 nodes). Δx is read as the mean edge length; the table gives two digits.
  struct Row {
    BaseSolid base;
    int s;
    int order;
    long ne, nn;
    double dx;
  };
  const Row rows[] = {
      {BaseSolid::kIcosahedron, 2, 1, 320, 162, 0.3},     {BaseSolid::kOctahedron, 3, 1, 512, 258, 0.23},
      {BaseSolid::kIcosahedron, 3, 1, 1280, 642, 0.15},   {BaseSolid::kOctahedron, 4, 1, 2048, 1026, 0.12},
      {BaseSolid::kIcosahedron, 4, 1, 5120, 2562, 0.075}, {BaseSolid::kOctahedron, 5, 1, 8192, 4098, 0.06},
      {BaseSolid::kIcosahedron, 3, 2, 1280, 2562, 0.15}};
  for (const Row& r : rows) {
    const Mesh m = make_sphere(r.base, r.s, r.order);
    EXPECT_EQ(m.num_elements(), r.ne);
    EXPECT_EQ(m.num_nodes(), r.nn);
    EXPECT_NEAR(mean_edge_length(m.X, m.T) / r.dx, 1.0, 0.1) << "N_E = " << r.ne;
  }
}

TEST(MakeSphere, NodesOnUnitSphereAndTrianglesOutward) {
  for (const auto base : {BaseSolid::kIcosahedron, BaseSolid::kOctahedron})
    for (int s = 0; s <= 3; ++s) {
      const Mesh m = make_sphere(base, s, 2);
      for (int i = 0; i < m.num_nodes(); ++i) EXPECT_NEAR(m.X.row(i).norm(), 1.0, 1e-14);
      for (int e = 0; e < m.num_elements(); ++e) {
        const Eigen::Vector3d x0 = m.X.row(m.T(e, 0)), x1 = m.X.row(m.T(e, 1)), x2 = m.X.row(m.T(e, 2));
        EXPECT_GT((x1 - x0).cross(x2 - x0).dot(x0 + x1 + x2), 0.0) << "element " << e;
      }
    }
}

TEST(MakeSphere, P2MidEdgeNodesAreProjectedMidpointsInSeedOrder) {
  // Columns v0, v1, v2, m01, m12, m20 (seed Eq. 3.4d–f: λ4 on edge 1–2, λ5 on 2–3, λ6 on 3–1).
  const Mesh m = make_sphere(BaseSolid::kIcosahedron, 2, 2);
  for (int e = 0; e < m.num_elements(); ++e)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = m.X.row(m.T(e, k)), b = m.X.row(m.T(e, (k + 1) % 3));
      const Eigen::Vector3d mid = m.X.row(m.T(e, 3 + k));
      EXPECT_LT((mid - (a + b).normalized()).norm(), 1e-15);
    }
}

TEST(MakeSphere, P2VerticesAreTheP1Mesh) {
  const Mesh p1 = make_sphere(BaseSolid::kOctahedron, 3, 1);
  const Mesh p2 = make_sphere(BaseSolid::kOctahedron, 3, 2);
  EXPECT_EQ(p2.T.leftCols(3), p1.T);
  EXPECT_EQ(p2.X.topRows(p1.num_nodes()), p1.X);
}

TEST(MakeSphere, DeterministicNodeOrder) {
  const Mesh a = make_sphere(BaseSolid::kIcosahedron, 3, 2);
  const Mesh b = make_sphere(BaseSolid::kIcosahedron, 3, 2);
  EXPECT_EQ(a.X, b.X);
  EXPECT_EQ(a.T, b.T);
}

TEST(MakeSphere, CoordinateAxesAreNodes) {
  // Lagrangian markers of seed §6.2.4 start on the reference axes: ±e_x, ±e_y, ±e_z must be
  // nodes (octahedron: always; icosahedron: from s = 1, midpoints of the edges along them).
  for (const auto base : {BaseSolid::kIcosahedron, BaseSolid::kOctahedron}) {
    const Mesh m = make_sphere(base, 1);
    for (int d = 0; d < 3; ++d)
      for (const double sign : {1.0, -1.0}) {
        Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
        p(d) = sign;
        double best = 1e9;
        for (int i = 0; i < m.num_nodes(); ++i) best = std::min(best, (m.X.row(i) - p).norm());
        EXPECT_LT(best, 1e-15);
      }
  }
}

TEST(MakeSphere, RejectsBadArguments) {
  EXPECT_THROW(make_sphere(BaseSolid::kIcosahedron, -1), std::invalid_argument);
  EXPECT_THROW(make_sphere(BaseSolid::kIcosahedron, 11), std::invalid_argument);
  EXPECT_THROW(make_sphere(BaseSolid::kIcosahedron, 1, 3), std::invalid_argument);
}

TEST(MapToSpheroid, SemiAxesAndTilt) {
  // Octahedron nodes include ±e_x, ±e_z: they land on the spheroid's axes. a/b = 2 gives
  // a = 2^(2/3) = 1.587, b = 2^(−1/3) = 0.794 (seed §6.2.1).
  const Mesh m = make_sphere(BaseSolid::kOctahedron, 2);
  const double a = std::cbrt(4.0), b = 1.0 / std::cbrt(2.0);
  EXPECT_NEAR(a * b * b, 1.0, 1e-15);
  for (const double zeta : {0.0, 30.0, 90.0}) {
    Points X = m.X;
    map_to_spheroid(X, 2.0, zeta);
    const double z = zeta * std::numbers::pi / 180.0;
    // Right-hand rotation about e_x by ζ0 takes e_z to (0, −sin ζ0, cos ζ0).
    const Eigen::Matrix3d R = Eigen::AngleAxisd(z, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (int i = 0; i < m.num_nodes(); ++i) {
      const Eigen::Vector3d x0 = m.X.row(i), x = X.row(i);
      EXPECT_LT((x - R * Eigen::Vector3d(b * x0(0), b * x0(1), a * x0(2))).norm(), 1e-14);
      // On the spheroid (Eq. 6.1) in the body frame.
      const Eigen::Vector3d y = R.transpose() * x;
      EXPECT_NEAR(std::pow(y(0) / b, 2) + std::pow(y(1) / b, 2) + std::pow(y(2) / a, 2), 1.0, 1e-13);
      if (x0(2) > 1.0 - 1e-12) {  // the pole +e_z
        EXPECT_LT((x - a * Eigen::Vector3d(0, -std::sin(z), std::cos(z))).norm(), 1e-14);
      }
    }
  }
}

TEST(MapToSpheroid, PreservesVolumeAndGivesSemiAxes) {
  // The map is linear with det = a b² = 1, so the polyhedral volume is unchanged to round-off,
  // and it equals 4π/3 up to the sphere mesh's discretisation error. The icosahedral mesh has
  // an isotropic second moment, so its inertia ellipsoid is L0·(a, b, b) with L0 → 1.
  const Mesh m = make_sphere(BaseSolid::kIcosahedron, 3);
  const double V_sphere = enclosed_volume(m.X, m.T);
  const double L0 = inertia_ellipsoid(volume_moments(m.X, m.T)).L(0);
  const double h = mean_edge_length(m.X, m.T);
  for (const double r : {0.5, 2.0, 3.0}) {
    Points X = m.X;
    map_to_spheroid(X, r, 25.0);
    const double V = enclosed_volume(X, m.T);
    EXPECT_NEAR(V / V_sphere, 1.0, 1e-13);
    EXPECT_NEAR(V / (4.0 * std::numbers::pi / 3.0), 1.0, h * h);  // O(h²), seed Table 3.1 sizes
    const InertiaEllipsoid e = inertia_ellipsoid(volume_moments(X, m.T));
    const double b = std::cbrt(1.0 / r), a = r * b;
    const Eigen::Vector3d expect = r > 1 ? Eigen::Vector3d(a, b, b) : Eigen::Vector3d(b, b, a);
    EXPECT_LT((e.L / L0 - expect).norm(), 1e-12) << "a/b = " << r;
    EXPECT_LT((e.L - expect).norm(), h * h) << "a/b = " << r;
    // Revolution axis: R e_z with ζ0 = 25°.
    const double z = 25.0 * std::numbers::pi / 180.0;
    const Eigen::Vector3d axis(0.0, -std::sin(z), std::cos(z));
    const Eigen::Vector3d v = r > 1 ? Eigen::Vector3d(e.v.col(0)) : Eigen::Vector3d(e.v.col(2));
    EXPECT_NEAR(std::abs(v.dot(axis)), 1.0, 1e-12);
  }
}

TEST(MapToSpheroid, RejectsBadAspectRatio) {
  Points X = make_sphere(BaseSolid::kOctahedron, 0).X;
  EXPECT_THROW(map_to_spheroid(X, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(map_to_spheroid(X, -2.0, 0.0), std::invalid_argument);
  EXPECT_THROW(map_to_spheroid(X, std::nan(""), 0.0), std::invalid_argument);
}

TEST(MapToEvansFung, EqualVolumeBiconcaveDisc) {
  // R0 against the volume integral by Simpson's rule (ρ = sin φ makes it smooth): V/R0³ =
  // 2π ∫ sin φ cos² φ (c0 + c1 sin² φ + c2 sin⁴ φ) dφ over [0, π/2].
  const double c0 = 0.81 / 3.91, c1 = 7.83 / 3.91, c2 = -4.39 / 3.91;
  const int n = 2000;
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    const double p = 0.5 * std::numbers::pi * k / n, sp = std::sin(p), w = k == 0 || k == n ? 1 : k % 2 ? 4 : 2;
    sum += w * sp * std::cos(p) * std::cos(p) * (c0 + c1 * sp * sp + c2 * sp * sp * sp * sp);
  }
  const double v = 2 * std::numbers::pi * sum * (0.5 * std::numbers::pi / n) / 3;
  EXPECT_NEAR(evans_fung_radius(), std::cbrt(4 * std::numbers::pi / 3 / v), 1e-12);
  // The nodes ±e_z go to the dimples (0, 0, ±R0 c0/2), the equator to the rim |x| = R0; the
  // polyhedral volume converges to 4π/3 at O(h²).
  double err[2];
  for (int s : {3, 4}) {
    const Mesh m = make_sphere(BaseSolid::kIcosahedron, s);
    Points X = m.X;
    map_to_evans_fung(X, 0.0);
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      if (std::abs(m.X(i, 2)) > 1 - 1e-12) {
        EXPECT_NEAR(X(i, 2), std::copysign(0.5 * c0 * evans_fung_radius(), m.X(i, 2)), 1e-14);
      }
      if (std::abs(m.X(i, 2)) < 1e-14) {
        EXPECT_NEAR(X.row(i).norm(), evans_fung_radius(), 1e-14);
      }
    }
    err[s - 3] = std::abs(enclosed_volume(X, m.T) / (4 * std::numbers::pi / 3) - 1);
  }
  EXPECT_GT(err[0] / err[1], 3.5);
  EXPECT_LT(err[0] / err[1], 4.5);
  EXPECT_LT(err[1], 2.5e-3);  // measured 2.16e-3 at s = 4 (2562 nodes)
}

}  // namespace
}  // namespace capsim::geo
