// Verify that the rigid wall solve reproduces the drag of a rigid sphere translating normal to a
// plane wall, F = −6πμaU λ(h/a), against Brenner's exact series (Brenner 1961, Chem. Eng. Sci.
// 16:242, Table 1): λ = 3.0361 at h/a = cosh 1 = 1.5431, 9.2518 at h/a = cosh 0.5 = 1.1276 (h: the
// centre's distance from the wall). The wall is the open disc patch z = 0 of radius 10 graded from
// the point under the sphere (h(r) = min(h0 (1 + 0.3 r), 1.5)), the sphere an icosphere (a = 1):
// one open and one closed component. Observed (kAdaptive): h/a = 1.5431, (h0, s) = (0.3, 2),
// (0.15, 3): λ = 3.03163 (the dense solve), 3.03551, errors 1.47e-3, 1.94e-4 relative (order 2.9, both meshes
// halved). The square patch of half-side 10 (PlaneShape::kSquare, CI): 3.03304, 3.03570, errors
// 1.01e-3, 1.31e-4 (order 2.94); its truncation, at (0.3, 2): half-side 7 → 10 changes λ by
// 9.8e-5, 10 → 14 by 8.9e-6 relative. The slow part: the disc, its radius 15 instead of 10
// (3.03558), and the closer sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "fluid_solver/walls/rigid_wall_solver.hpp"
#include "fluid_test_support.hpp"
#include "geometry/walls/conduit_meshes.hpp"

namespace capsim::fluid::testing {
namespace {

constexpr double kPi = std::numbers::pi;

// λ of the unit sphere (icosphere s) at height hc above the patch z = 0 (radius R, spacing h0).
double brenner_lambda(double hc, double h0, int s, double R = 10.0, geo::PlaneShape shape = geo::PlaneShape::kDisc) {
  geo::RigidWallMesh ball;
  ball.mesh = sphere(s);
  ball.mesh.X.col(2).array() += hc;
  ball.side = geo::FluidSide::kOutside;
  ball.part.assign(ball.mesh.num_elements(), geo::WallPart::kBody);
  geo::PlaneSpec spec{R, 0.0, 0.0, h0, 0.3, 1.5};
  spec.shape = shape;
  const geo::RigidWallMesh plane = geo::make_plane_patch(spec);
  RigidWallOptions o;
  o.quadrature = QuadratureMode::kAdaptive;
  const RigidWallSolver solver(geo::merge_walls(plane, ball, geo::FluidSide::kOpen), o);
  EXPECT_EQ(solver.closed_components(), 1);  // the sphere; the open patch has no completion
  const int np = plane.mesh.num_nodes(), n = solver.num_nodes();
  geo::Points g = geo::Points::Zero(n, 3);
  g.bottomRows(n - np).col(2).setOnes();
  const RigidWallResult r = solver.solve(g);
  EXPECT_EQ(r.status, BimStatus::kOk) << r.message;
  double F = 0.0;
  for (int i = np; i < n; ++i) F += solver.node_areas()[i] * r.traction(i, 2);
  const double lambda = -F / (6 * kPi);
  std::printf("h/a %.4f h0 %.2f s %d %s R %.0f: %d nodes, lambda %.5f, GMRES %d\n", hc, h0, s,
              shape == geo::PlaneShape::kDisc ? "disc" : "square", R, n, lambda, r.iterations);
  return lambda;
}

TEST(BrennerSlow, SphereNormalToADiscPatchConverges) {
  const double exact = 3.0361, hc = std::cosh(1.0);
  const double coarse = std::abs(brenner_lambda(hc, 0.3, 2) - exact) / exact;
  const double fine = std::abs(brenner_lambda(hc, 0.15, 3) - exact) / exact;
  EXPECT_LT(fine, 3e-4);
  EXPECT_GT(std::log(coarse / fine) / std::log(2.0), 2.0);  // both meshes halved
}

// The square patch of half-side 10 (the outline a scene's plane wall would state): Brenner's λ
// at second order or better, and its truncation measured against half-sides 7 and 14 at the
// coarse mesh (the open patch's disturbance traction decays fast).
TEST(Brenner, SquarePatchConvergesAndItsTruncationIsMeasured) {
  const double exact = 3.0361, hc = std::cosh(1.0);
  const auto square = geo::PlaneShape::kSquare;
  const double coarse = brenner_lambda(hc, 0.3, 2, 10.0, square), fine = brenner_lambda(hc, 0.15, 3, 10.0, square);
  const double smaller = brenner_lambda(hc, 0.3, 2, 7.0, square), larger = brenner_lambda(hc, 0.3, 2, 14.0, square);
  const double e0 = std::abs(coarse - exact) / exact, e1 = std::abs(fine - exact) / exact;
  std::printf("square: errors %.2e, %.2e (order %.2f); truncation 7 -> 10: %.1e, 10 -> 14: %.1e\n", e0, e1,
              std::log(e0 / e1) / std::log(2.0), std::abs(coarse - smaller) / exact, std::abs(larger - coarse) / exact);
  EXPECT_LT(e1, 3e-4);
  EXPECT_GT(std::log(e0 / e1) / std::log(2.0), 2.0);
  EXPECT_LT(std::abs(larger - coarse), 0.5 * std::abs(coarse - smaller));  // truncation falls with the size
  EXPECT_LT(std::abs(larger - coarse), 2e-5 * exact);                      // measured 8.9e-6
}

TEST(BrennerSlow, PatchTruncationIsSmall) {
  const double hc = std::cosh(1.0);
  EXPECT_NEAR(brenner_lambda(hc, 0.15, 3, 15.0), brenner_lambda(hc, 0.15, 3, 10.0), 1e-4 * 3.0361);
}

// Measured: 9.17353, 9.20407, 9.24276 at (h0, s) = (0.15, 3), (0.10, 3), (0.07, 4): errors
// 0.85 %, 0.52 %, 0.10 % (the gap, 0.128, must be resolved by the plane's spacing).
TEST(BrennerSlow, CloserSphereConverges) {
  const double exact = 9.2518, hc = std::cosh(0.5);
  double e[3];
  const double h0[3] = {0.15, 0.10, 0.07};
  const int s[3] = {3, 3, 4};
  for (int k = 0; k < 3; ++k) e[k] = std::abs(brenner_lambda(hc, h0[k], s[k]) - exact) / exact;
  EXPECT_LT(e[1], e[0]);
  EXPECT_LT(e[2], e[1]);
  EXPECT_LT(e[2], 1.5e-3);
}

}  // namespace
}  // namespace capsim::fluid::testing
