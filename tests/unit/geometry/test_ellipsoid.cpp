// Verify that inertia_ellipsoid recovers the semi-axes and axes of ellipsoids, and that
// taylor_parameters gives D_ij (seed Eq. 4.6, 6.7), Dxy and θ matching analytic ellipsoids:
// stretched, sheared and tilted spheres.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "geometry/ellipsoid.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"

namespace capsim::geo {
namespace {

// Moments of the solid ellipsoid with semi-axes L along the columns of Q (orthonormal).
VolumeMoments ellipsoid_moments(const Eigen::Vector3d& L, const Eigen::Matrix3d& Q) {
  VolumeMoments m;
  m.volume = 4 * std::numbers::pi / 3 * L.prod();
  m.centroid = Eigen::Vector3d(0.1, 0.2, 0.3);
  m.second_moment = m.volume / 5 * Q * L.cwiseAbs2().asDiagonal() * Q.transpose();
  return m;
}

// Fine icosphere (s = 4) mapped by x → F x. Its second moment is isotropic (icosahedral
// symmetry), so the mapped mesh's inertia ellipsoid is exactly that of the continuous image
// F·(unit ball), up to the overall scale L0 ≈ 1 − O(h²): Dxy and θ are then exact to round-off.
InertiaEllipsoid mapped_sphere(const Eigen::Matrix3d& F) {
  static const Mesh m = make_sphere(BaseSolid::kIcosahedron, 4);
  const Points X = m.X * F.transpose();
  return inertia_ellipsoid(volume_moments(X, m.T));
}

TEST(InertiaEllipsoid, RecoversRotatedEllipsoid) {
  const Eigen::Vector3d L(2.0, 1.2, 0.5);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  // Feed the axes in a scrambled order: the result must still be sorted.
  Eigen::Matrix3d Qs;
  Qs << Q.col(2), Q.col(0), Q.col(1);
  const InertiaEllipsoid e = inertia_ellipsoid(ellipsoid_moments(Eigen::Vector3d(L(2), L(0), L(1)), Qs));
  EXPECT_LT((e.L - L).norm(), 1e-13);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(e.v.col(i).dot(Q.col(i))), 1.0, 1e-13);
  EXPECT_LT((e.v.transpose() * e.v - Eigen::Matrix3d::Identity()).norm(), 1e-13);
  EXPECT_NEAR(e.v.determinant(), 1.0, 1e-13);  // right-handed
}

TEST(InertiaEllipsoid, RejectsNonPositiveVolume) {
  VolumeMoments m = ellipsoid_moments(Eigen::Vector3d(1, 1, 1), Eigen::Matrix3d::Identity());
  m.volume = -m.volume;
  EXPECT_THROW(inertia_ellipsoid(m), std::invalid_argument);
}

TEST(TaylorParameters, SeedSpheroidInitialValues) {
  // Seed after Eq. 6.7: D23⁰ = 0, D12⁰ = D13⁰ = (a − b)/(a + b) = 1/3 (a/b = 2), 1/2 (a/b = 3).
  for (const double r : {2.0, 3.0}) {
    const Mesh m = make_sphere(BaseSolid::kIcosahedron, 3);
    Points X = m.X;
    map_to_spheroid(X, r, 0.0);
    const TaylorParameters t = taylor_parameters(inertia_ellipsoid(volume_moments(X, m.T)));
    EXPECT_NEAR(t.D12, (r - 1) / (r + 1), 1e-12);
    EXPECT_NEAR(t.D13, (r - 1) / (r + 1), 1e-12);
    EXPECT_NEAR(t.D23, 0.0, 1e-12);
    EXPECT_NEAR(t.Dxy, 0.0, 1e-12);  // revolution axis on e_z: the shear-plane section is a circle
  }
}

TEST(TaylorParameters, TiltedSpheroidInShearPlane) {
  // ζ0 = 90°: the revolution axis e_z turns to −e_y, which lies in the shear plane: the
  // in-plane pair is (a, b), Dxy = (a − b)/(a + b), θ = 90° (−90° folds to +90°).
  const Mesh m = make_sphere(BaseSolid::kIcosahedron, 3);
  Points X = m.X;
  map_to_spheroid(X, 2.0, 90.0);
  const TaylorParameters t = taylor_parameters(inertia_ellipsoid(volume_moments(X, m.T)));
  EXPECT_NEAR(t.Dxy, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(t.theta_deg, 90.0, 1e-9);
}

TEST(TaylorParameters, StretchedSphereGivesTanh) {
  // x → (e^t x, e^−t y, z): a continuous ellipsoid with L = (e^t, 1, e^−t) has
  // D12 = tanh(t/2), D13 = tanh t, Dxy = (e^t − e^−t)/(e^t + e^−t) = tanh t, θ = 0.
  for (const double t : {0.05, 0.3, 0.8}) {
    const InertiaEllipsoid e = mapped_sphere(Eigen::Vector3d(std::exp(t), std::exp(-t), 1.0).asDiagonal());
    const TaylorParameters p = taylor_parameters(e);
    EXPECT_NEAR(p.Dxy, std::tanh(t), 1e-12) << "t = " << t;
    EXPECT_NEAR(p.D13, std::tanh(t), 1e-12);
    EXPECT_NEAR(p.D12, std::tanh(t / 2), 1e-12);
    EXPECT_NEAR(p.theta_deg, 0.0, 1e-9);
    // The mesh scale L0 is the only discretisation error (O(h²), h ≈ 0.075 at s = 4).
    EXPECT_NEAR(e.L(0), std::exp(t), 0.005 * std::exp(t));
  }
}

TEST(TaylorParameters, ShearedSphereMatchesAnalyticEllipse) {
  // x → F x with F = [[1, g, 0], [0, 1, 0], [0, 0, 1]] maps the unit ball onto the ellipsoid
  // xᵀ (F Fᵀ)⁻¹ x ≤ 1: semi-axes sqrt(eig(F Fᵀ)) along its eigenvectors. In the shear plane,
  // F Fᵀ = [[1 + g², g], [g, 1]], tan 2θ = 2/g, so θ = atan2(2, g)/2 ∈ (0°, 45°].
  for (const double g : {0.1, 0.5, 1.0, 3.0}) {
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    F(0, 1) = g;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(F * F.transpose());
    // Eigen sorts ascending; the in-plane pair excludes the e_z eigenvector (eigenvalue 1).
    double lmax = 0, lmin = 1e9;
    Eigen::Vector3d vmax = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      if (std::abs(eig.eigenvectors()(2, i)) > 0.5) continue;
      const double L = std::sqrt(eig.eigenvalues()(i));
      if (L > lmax) lmax = L, vmax = eig.eigenvectors().col(i);
      lmin = std::min(lmin, L);
    }
    const double Dxy = (lmax - lmin) / (lmax + lmin);
    double theta = std::atan(vmax(1) / vmax(0)) * 180 / std::numbers::pi;
    EXPECT_NEAR(theta, 0.5 * std::atan2(2.0, g) * 180 / std::numbers::pi, 1e-10);  // closed form agrees

    const TaylorParameters p = taylor_parameters(mapped_sphere(F));
    EXPECT_NEAR(p.Dxy, Dxy, 1e-12) << "g = " << g;
    EXPECT_NEAR(p.theta_deg, theta, 1e-9) << "g = " << g;
  }
}

TEST(TaylorParameters, ThetaFoldsIntoHalfOpenInterval) {
  // Long in-plane axis at 100° (or, equivalently, −80°) from e_x: θ = −80°.
  for (const double phi_deg : {100.0, -80.0, 280.0}) {
    const double phi = phi_deg * std::numbers::pi / 180;
    Eigen::Matrix3d Q;
    Q.col(0) << std::cos(phi), std::sin(phi), 0;
    Q.col(1) << -std::sin(phi), std::cos(phi), 0;
    Q.col(2) << 0, 0, 1;
    const TaylorParameters t = taylor_parameters(inertia_ellipsoid(ellipsoid_moments(Eigen::Vector3d(2, 1, 0.5), Q)));
    EXPECT_NEAR(t.theta_deg, -80.0, 1e-9);
    EXPECT_NEAR(t.Dxy, 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(t.D23, 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(t.D13, 0.6, 1e-12);
  }
}

TEST(TaylorParameters, InPlanePairSkipsVorticityAxisWhateverItsLength) {
  // The vorticity-direction (e_z) axis is the longest: Dxy still uses the two xy axes.
  Eigen::Matrix3d Q;
  Q << 0, 1, 0, 0, 0, 1, 1, 0, 0;  // L1 along e_z, L2 along e_x, L3 along e_y
  const TaylorParameters t = taylor_parameters(inertia_ellipsoid(ellipsoid_moments(Eigen::Vector3d(3, 2, 1), Q)));
  EXPECT_NEAR(t.Dxy, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(t.theta_deg, 0.0, 1e-9);
  EXPECT_NEAR(t.D12, 0.2, 1e-12);
}

TEST(TaylorParameters, RigidRotationAboutEzShiftsTheta) {
  // Rotating the body by β about e_z keeps every D and adds β to θ.
  const Eigen::Matrix3d F = Eigen::Vector3d(1.3, 0.8, 1.0 / (1.3 * 0.8)).asDiagonal();
  const TaylorParameters p0 = taylor_parameters(mapped_sphere(F));
  const double beta = 35.0;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(beta * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const TaylorParameters p = taylor_parameters(mapped_sphere(R * F));
  EXPECT_NEAR(p.Dxy, p0.Dxy, 1e-12);
  EXPECT_NEAR(p.D12, p0.D12, 1e-12);
  EXPECT_NEAR(p.D13, p0.D13, 1e-12);
  EXPECT_NEAR(p.theta_deg, p0.theta_deg + beta, 1e-9);
}

TEST(InertiaEllipsoid, RigidMotionInvariance) {
  // A rotated and translated tilted spheroid mesh keeps L and every D_ij; its axes rotate.
  const Mesh m = make_sphere(BaseSolid::kOctahedron, 3);
  Points X = m.X;
  map_to_spheroid(X, 0.5, 40.0);  // tilted oblate spheroid,
  X.col(0) *= 1.2;                // stretched along e_x so that L1 > L2 > L3 (unique axes)
  const InertiaEllipsoid e0 = inertia_ellipsoid(volume_moments(X, m.T));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(-0.3, 1.0, 0.8).normalized()).toRotationMatrix();
  Points Y = X * R.transpose();
  Y.rowwise() += Eigen::RowVector3d(5.0, -1.0, 0.25);
  const InertiaEllipsoid e = inertia_ellipsoid(volume_moments(Y, m.T));
  EXPECT_LT((e.L - e0.L).norm(), 1e-13);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(e.v.col(i).dot(R * e0.v.col(i))), 1.0, 1e-12);
  const TaylorParameters t0 = taylor_parameters(e0), t = taylor_parameters(e);
  EXPECT_NEAR(t.D12, t0.D12, 1e-13);
  EXPECT_NEAR(t.D13, t0.D13, 1e-13);
  EXPECT_NEAR(t.D23, t0.D23, 1e-13);
}

}  // namespace
}  // namespace capsim::geo
