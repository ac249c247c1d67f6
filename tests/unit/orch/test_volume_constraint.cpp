// Verify that the VolumeConstraint's flux removal makes the polyhedral volume stationary
// (Σ v·∂V/∂x = 0) and reports the mean normal velocity it removed, leaves a volume-preserving
// velocity as it is, that its projection puts a uniformly dilated sphere back onto V0 with the
// residual of one Newton step (relative ε²/3, derived below), and that a volume error above the
// limit is refused with X unchanged.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"
#include "orchestrator/stepping/volume_constraint.hpp"

using namespace capsim;
using namespace capsim::orch;

namespace {
const geo::Mesh& sphere() {
  static const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 3);
  return m;
}
double volume(const geo::Points& X) { return geo::enclosed_volume(X, sphere().T); }
}  // namespace

TEST(VolumeConstraint, FluxRemovalMakesTheVolumeStationaryAndReportsTheRemovedNormalVelocity) {
  const geo::Mesh& m = sphere();
  const double V0 = volume(m.X);
  const VolumeConstraint c(m.T, V0, true, 0.05);
  // v = x: a uniform dilatation, dV/dt = Σ v·G; its mean normal velocity is that over the area.
  geo::Points v = m.X;
  const geo::Points G = geo::volume_gradient(m.X, m.T);
  const double flux = (v.array() * G.array()).sum(), area = geo::surface_area(m.X, m.T);
  EXPECT_NEAR(flux, 3 * V0, 1e-12 * V0);  // Euler's theorem: V is homogeneous of degree 3 in x
  EXPECT_DOUBLE_EQ(c.remove_flux(m.X, v), flux / area);
  EXPECT_NEAR((v.array() * G.array()).sum(), 0.0, 1e-13 * flux);
  // A traceless linear flow maps the polyhedron with det = 1 to first order: nothing to remove.
  geo::Points shear = geo::Points::Zero(m.X.rows(), 3);
  shear.col(0) = m.X.col(1);
  const geo::Points before = shear;
  EXPECT_NEAR(c.remove_flux(m.X, shear), 0.0, 1e-15);
  EXPECT_LT((shear - before).cwiseAbs().maxCoeff(), 1e-15);
  // Disabled: nothing removed, v as it was.
  const VolumeConstraint off(m.T, V0, false, 0.05);
  geo::Points w = m.X;
  EXPECT_EQ(off.remove_flux(m.X, w), 0.0);
  EXPECT_EQ(w, m.X);
}

TEST(VolumeConstraint, ProjectionLeavesTheResidualOfOneNewtonStep) {
  // A sphere of radius r dilated to V = (1 + ε) V0. G = ∂V/∂x is the outward normal times the
  // nodes' area shares, so the projection moves the wall inwards by δ = ΔV/A; the volume's
  // second-order term 4πr δ² is what remains: relative (4πr δ²)/V0 = 3δ²/r² = ε²/3.
  const geo::Mesh& m = sphere();
  const double V0 = volume(m.X);
  const VolumeConstraint c(m.T, V0, true, 0.05);
  for (const double eps : {1e-2, 1e-3}) {
    geo::Points X = std::cbrt(1 + eps) * m.X;
    ASSERT_TRUE(c.check_and_project(X, 1.0).ok());
    const double residual = (volume(X) - V0) / V0;
    EXPECT_NEAR(residual, eps * eps / 3, 2 * eps * (eps * eps / 3)) << eps;  // the next term is O(ε³)
  }
  // Disabled: checked, not moved.
  const VolumeConstraint off(m.T, V0, false, 0.05);
  geo::Points X = std::cbrt(1.01) * m.X;
  const geo::Points X1 = X;
  EXPECT_TRUE(off.check_and_project(X, 1.0).ok());
  EXPECT_EQ(X, X1);
}

TEST(VolumeConstraint, AVolumeErrorAboveTheLimitIsRefusedAndXKept) {
  const geo::Mesh& m = sphere();
  const VolumeConstraint c(m.T, volume(m.X), true, 0.05);
  geo::Points X = 1.1 * m.X;  // relative error 1.1³ − 1 = 0.331
  const geo::Points X1 = X;
  const std::string why = c.check_and_project(X, 2.5).message();
  EXPECT_NE(why.find("relative volume error 0.331"), std::string::npos) << why;
  EXPECT_NE(why.find("exceeds time.max_volume_error = 0.05"), std::string::npos) << why;
  EXPECT_NE(why.find("at t = 2.5"), std::string::npos) << why;
  EXPECT_EQ(X, X1);
}
