// Verify that the motion geometry of one state (orchestrator/stepping/motion_tracking.hpp) gives the known
// answers on synthetic motions: the tracked inertia axis of a rigidly rotated spheroid is the
// rotated revolution axis, with ζ = angle(axis, e_z) folded into [0°, 90°] and no sign flip; the
// axis of rank "longest" stays put at a near tie and swaps past it (the swap through a whole
// capsule's motion: tests/unit/orch/test_observables.cpp); the continued eigenvector keeps the
// same physical direction through L-crossings (a spheroid whose aspect ratio passes through 1, an
// ellipsoid whose L1 and L2 swap); the rank of a prolate's, an oblate's and a sphere's revolution
// axis; the ray–surface intersection converges to a spheroid's radius at the flat facets'
// order 2 and faster on the curved lift; a material point moves with the nodes.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>

#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"
#include "orchestrator/stepping/motion_tracking.hpp"

using namespace capsim;
using namespace capsim::orch;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

geo::Points spheroid(int s, double aspect, double zeta0_deg) {
  geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, s);
  geo::map_to_spheroid(m.X, aspect, zeta0_deg);
  return m.X;
}
const geo::Triangles& sphere_triangles(int s) {
  static std::map<int, geo::Triangles> cache;
  if (!cache.count(s)) cache[s] = geo::make_sphere(geo::BaseSolid::kIcosahedron, s).T;
  return cache[s];
}
geo::Points transformed(const geo::Points& X, const Eigen::Matrix3d& F) { return X * F.transpose(); }
Eigen::Matrix3d second_moment(const geo::Points& X, const geo::Triangles& T) {
  return geo::curved_volume_moments(X, T).second_moment;
}
/// Index of the eigenvalue (ascending order) whose eigenvector is nearest v.
int eigen_index(const Eigen::Matrix3d& M, const Eigen::Vector3d& v) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(es.eigenvectors().col(i).dot(v)) > std::abs(es.eigenvectors().col(best).dot(v))) best = i;
  return best;
}
}  // namespace

TEST(MotionTracking, AngleToVorticityIsALineAngleInZeroToNinety) {
  EXPECT_NEAR(angle_to_vorticity_deg({0, 0, 1}), 0.0, 1e-14);
  EXPECT_NEAR(angle_to_vorticity_deg({0, 0, -2}), 0.0, 1e-14);
  EXPECT_NEAR(angle_to_vorticity_deg({1, 0, 0}), 90.0, 1e-12);
  EXPECT_NEAR(angle_to_vorticity_deg({0, std::sin(30 * kDeg), -std::cos(30 * kDeg)}), 30.0, 1e-12);
  EXPECT_NEAR(angle_to_vorticity_deg({1e-9, 0, 1}), 1e-9 / kDeg, 1e-15);  // no acos precision loss
}

TEST(MotionTracking, RigidRotationOfProlateAndOblateGivesTheRotatedAxisAndZeta) {
  // Rotation about e_x by θ takes e'_z = (0, −sin ζ0, cos ζ0) to the line at ζ0 + θ from e_z:
  // ζ = acos|cos(ζ0 + θ)| sweeps 30° → 90° → 0° → 90° over a turn; the tracked vector must be
  // R(θ) e'_z itself (same sense), for v1 of the prolate and v3 of the oblate.
  const double zeta0 = 30;
  for (double aspect : {2.0, 0.5}) {
    const geo::Points X0 = spheroid(2, aspect, zeta0);
    const Eigen::Vector3d e0(0, -std::sin(zeta0 * kDeg), std::cos(zeta0 * kDeg));
    Eigen::Vector3d axis = continue_principal_axis(second_moment(X0, sphere_triangles(2)), e0);
    EXPECT_GT(axis.dot(e0), 1 - 1e-12);
    for (int k = 1; k <= 72; ++k) {
      const double theta = 5.0 * k;
      const Eigen::Matrix3d R = Eigen::AngleAxisd(theta * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
      axis = continue_principal_axis(second_moment(transformed(X0, R), sphere_triangles(2)), axis);
      EXPECT_GT(axis.dot(R * e0), 1 - 1e-12) << "a/b = " << aspect << ", theta = " << theta;
      EXPECT_NEAR(angle_to_vorticity_deg(axis), std::acos(std::abs(std::cos((zeta0 + theta) * kDeg))) / kDeg, 1e-6);
    }
  }
}

TEST(MotionTracking, SpheroidThroughAspectRatioOneKeepsItsRevolutionAxis) {
  // a/b goes 2 → 0.5 while the body turns 90° about n: the revolution axis R e_z starts as v1
  // (largest eigenvalue) and ends as v3 (smallest), so tracking by index would end on a
  // different physical axis; the continued axis must stay R e_z.
  const geo::Mesh sphere = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 0.5).normalized();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  const int steps = 61;  // odd: no step lands on a/b = 1 exactly
  int first_index = -1, last_index = -1;
  for (int k = 0; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps, aspect = std::pow(2.0, 1 - 2 * f);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(90 * f * kDeg, n).toRotationMatrix();
    const double b = std::cbrt(1 / aspect);
    const Eigen::Matrix3d F = R * Eigen::Vector3d(b, b, aspect * b).asDiagonal();
    const Eigen::Matrix3d M = second_moment(transformed(sphere.X, F), sphere.T);
    axis = continue_principal_axis(M, axis);
    EXPECT_GT(axis.dot(R * Eigen::Vector3d::UnitZ()), 1 - 1e-12) << "a/b = " << aspect;
    (k == 0 ? first_index : last_index) = eigen_index(M, axis);
  }
  EXPECT_EQ(first_index, 2);  // ascending eigenvalues: 2 = largest (v1)
  EXPECT_EQ(last_index, 0);   // smallest (v3)
}

TEST(MotionTracking, EllipsoidWhoseL1AndL2SwapKeepsThePhysicalAxis) {
  // Semi-axes (1.4 → 1.0, 1.0 → 1.4, 0.7) along R e_x, R e_y, R e_z while R turns 120° about n:
  // the tracked R e_x is v1 at the start and v2 at the end, passing the L1 = L2 crossing.
  const geo::Mesh sphere = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  const Eigen::Vector3d n = Eigen::Vector3d(-0.3, 1, 2).normalized();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  int first_index = -1, last_index = -1;
  const int steps = 41;
  for (int k = 0; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(120 * f * kDeg, n).toRotationMatrix();
    const Eigen::Matrix3d F = R * Eigen::Vector3d(1.4 - 0.4 * f, 1.0 + 0.4 * f, 0.7).asDiagonal();
    const Eigen::Matrix3d M = second_moment(transformed(sphere.X, F), sphere.T);
    axis = continue_principal_axis(M, axis);
    EXPECT_GT(axis.dot(R * Eigen::Vector3d::UnitX()), 1 - 1e-9) << "f = " << f;
    (k == 0 ? first_index : last_index) = eigen_index(M, axis);
  }
  EXPECT_EQ(first_index, 2);
  EXPECT_EQ(last_index, 1);
}

TEST(MotionTracking, RankOfTheRevolutionAxis) {
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  EXPECT_EQ(tracked_rank(Eigen::Vector3d(1.0, 1.0, 4.0).asDiagonal(), ez), TrackedRank::kLongest);
  EXPECT_EQ(tracked_rank(Eigen::Vector3d(1.0, 1.0, 0.25).asDiagonal(), ez), TrackedRank::kShortest);
  EXPECT_EQ(tracked_rank(Eigen::Matrix3d::Identity(), ez), TrackedRank::kContinued);
  EXPECT_EQ(tracked_rank(Eigen::Vector3d(0.5, 2.0, 1.0).asDiagonal(), ez), TrackedRank::kContinued);
  // A near-sphere within the hysteresis counts as a sphere.
  EXPECT_EQ(tracked_rank(Eigen::Vector3d(1.0, 1.0, 1.0 + 0.5 * kSwapGap).asDiagonal(), ez), TrackedRank::kContinued);
}

TEST(MotionTracking, NearTieKeepsTheTrackedAxisAndASphereKeepsItsAxis) {
  // L1 and L2 within the hysteresis: the tracked (continued) axis stays, whichever is larger;
  // past it, the longest takes over.
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d tie = Eigen::Vector3d(1.0, 1.0 + 0.5 * kSwapGap, 0.3).asDiagonal();
  EXPECT_GT(track_principal_axis(tie, ex, TrackedRank::kLongest).dot(ex), 1 - 1e-15);
  const Eigen::Matrix3d past = Eigen::Vector3d(1.0, 1.0 + 2 * kSwapGap, 0.3).asDiagonal();
  EXPECT_GT(std::abs(track_principal_axis(past, ex, TrackedRank::kLongest).dot(ey)), 1 - 1e-15);
  const Eigen::Vector3d prev = Eigen::Vector3d(0.2, -0.5, 0.7).normalized();
  EXPECT_LT((track_principal_axis(Eigen::Matrix3d::Identity(), prev, TrackedRank::kLongest) - prev).norm(), 1e-15);
}

TEST(MotionTracking, DegenerateEllipsoidKeepsThePreviousAxis) {
  // A sphere (isotropic second moment): any direction is principal, the axis stays put; a
  // prolate spheroid tracked from a direction in its degenerate (equatorial) plane stays on
  // that direction's projection.
  const Eigen::Vector3d prev = Eigen::Vector3d(0.2, -0.5, 0.7).normalized();
  const Eigen::Vector3d a = continue_principal_axis(Eigen::Matrix3d::Identity() * 0.2, prev);
  EXPECT_LT((a - prev).norm(), 1e-15);
  const Eigen::Matrix3d M = Eigen::Vector3d(1.0, 1.0, 4.0).asDiagonal();  // revolution axis e_z
  const Eigen::Vector3d equatorial = Eigen::Vector3d(0.6, 0.8, 0.01).normalized();
  const Eigen::Vector3d b = continue_principal_axis(M, equatorial);
  EXPECT_LT((b - Eigen::Vector3d(0.6, 0.8, 0).normalized()).norm(), 1e-15);
}

TEST(MotionTracking, RayHitsASpheroidAtOrderTwoFlatAndFasterCurved) {
  // Exact radius of (x/b)² + (y/b)² + (z/a)² = 1 along unit u: 1/√(u_x²/b² + u_y²/b² + u_z²/a²);
  // largest error over 100 directions (a Fibonacci lattice) at s = 2, 3, 4.
  const double aspect = 2, b = std::cbrt(1 / aspect), a = aspect * b;
  double flat[3] = {0, 0, 0}, curved[3] = {0, 0, 0};
  for (int s = 2; s <= 4; ++s) {
    const geo::Points X = spheroid(s, aspect, 0);
    const MotionSurface fs = make_motion_surface(X, sphere_triangles(s), false),
                        cs = make_motion_surface(X, sphere_triangles(s), true);
    for (int k = 0; k < 100; ++k) {
      const double z = 1 - (2 * k + 1) / 100.0, phi = k * std::numbers::pi * (3 - std::sqrt(5.0));
      const Eigen::Vector3d u(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
      const double exact = 1 / std::sqrt((u(0) * u(0) + u(1) * u(1)) / (b * b) + u(2) * u(2) / (a * a));
      flat[s - 2] = std::max(flat[s - 2], std::abs(intersect_ray(fs, Eigen::Vector3d::Zero(), u).distance - exact));
      const RayHit h = intersect_ray(cs, Eigen::Vector3d::Zero(), u);
      curved[s - 2] = std::max(curved[s - 2], std::abs(h.distance - exact));
      EXPECT_LT((h.x - h.distance * u).norm(), 1e-12);  // the hit lies on the ray
    }
  }
  // Flat: the chord sagitta, O(h²) (measured 2.4e-2, 5.3e-3, 1.4e-3: orders 2.2, 1.9). Curved
  // lift: O(h³) on a spheroid, whose vertex normals are O(h²) (exact only on a sphere): 2.2e-3,
  // 1.9e-4, 2.7e-5, orders 3.6, 2.8.
  EXPECT_NEAR(std::log2(flat[1] / flat[2]), 2.0, 0.25);
  EXPECT_GT(std::log2(curved[1] / curved[2]), 2.5);
  EXPECT_LT(curved[2], 0.05 * flat[2]);
}

TEST(MotionTracking, MaterialPointMovesWithTheNodes) {
  // Store (element, ξ, η) of the tip at t = 0; after a rigid motion x → R x + c of the nodes the
  // curved surface moves with them (the lift is rotation covariant), and under an affine map F
  // the flat facets' point is F x0 exactly.
  const geo::Points X0 = spheroid(2, 0.5, 40);
  const geo::Triangles& T = sphere_triangles(2);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.1, 0.3, 1).normalized();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  const Eigen::Vector3d c(0.3, -0.2, 0.5);
  const RayHit curved0 = intersect_ray(make_motion_surface(X0, T, true), Eigen::Vector3d::Zero(), dir);
  geo::Points X1 = transformed(X0, R);
  X1.rowwise() += c.transpose();
  EXPECT_LT((point_at(make_motion_surface(X1, T, true), curved0.at) - (R * curved0.x + c)).norm(), 1e-13);
  Eigen::Matrix3d F;
  F << 1, 0.7, 0, 0, 1, 0, 0.2, 0, 0.6;
  const RayHit flat0 = intersect_ray(make_motion_surface(X0, T, false), Eigen::Vector3d::Zero(), dir);
  EXPECT_LT((point_at(make_motion_surface(transformed(X0, F), T, false), flat0.at) - F * flat0.x).norm(), 1e-13);
}

TEST(MotionTracking, CapsuleFarFromTheOriginGivesTheSameTipFromItsCentroid) {
  // A capsule that drifted 500 (and 10⁴) radii along the unstable axis of an extensional flow: the
  // tip seen from its centroid is the tip of the same capsule at the origin, moved (the curved
  // lift's Newton test is relative to the capsule's size: in absolute coordinates it could not
  // pass there, and the ray "met no element").
  const geo::Points X0 = spheroid(3, 2.5, 30);
  const geo::Triangles& T = sphere_triangles(3);
  for (double far : {500.0, 1e4}) {
    const Eigen::Vector3d c = far * Eigen::Vector3d(1, 0.3, -0.2).normalized();
    geo::Points X1 = X0;
    X1.rowwise() += c.transpose();
    for (bool curved : {true, false}) {
      const MotionSurface s0 = make_motion_surface(X0, T, curved), s1 = make_motion_surface(X1, T, curved);
      for (int k = 0; k < 20; ++k) {
        const double z = 1 - (2 * k + 1) / 20.0, phi = k * std::numbers::pi * (3 - std::sqrt(5.0));
        const Eigen::Vector3d u(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
        const RayHit h0 = intersect_ray(s0, Eigen::Vector3d(0.01, 0, 0), u);
        const RayHit h1 = intersect_ray(s1, c + Eigen::Vector3d(0.01, 0, 0), u);
        // Translating the nodes rounds them by |c| ε: that much, no more.
        EXPECT_NEAR(h1.distance, h0.distance, 20 * far * 1.1e-16) << far << " " << curved << " " << k;
        EXPECT_LT((h1.x - c - h0.x).norm(), 40 * far * 1.1e-16) << far << " " << curved << " " << k;
      }
    }
  }
}

TEST(MotionTracking, RayFromOutsideIsAnError) {
  const geo::Points X = spheroid(1, 1, 0);
  const MotionSurface s = make_motion_surface(X, sphere_triangles(1), true);
  EXPECT_THROW(intersect_ray(s, Eigen::Vector3d(5, 0, 0), Eigen::Vector3d::UnitX()), std::invalid_argument);
  EXPECT_THROW(point_at(s, {999, 0, 0}), std::out_of_range);
}
