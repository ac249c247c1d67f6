// Verify that the rigid wall solve reproduces the drag of a rigid sphere translating on the
// axis of a circular tube of fluid at rest (no net flow), F = −6πμaU K(λ), λ = a/R, against the
// issue's published values of Haberman & Sayre's correction factor, K = 2.370 at λ = 0.3 and
// 5.870 at λ = 0.5 (H&S 1958, David Taylor Model Basin Report 1143; their closed form, which
// gives both to the 4 digits, is
//   K = (1 − 0.75857 λ⁵) / (1 − 2.1050 λ + 2.0865 λ³ − 1.7068 λ⁵ + 0.72603 λ⁶)),
// with observed orders in the tube's spacing h0, and which part of the tube carries its error.
// The sphere (icosphere s = 3, a = 1) and the capped tube (R = a/λ, x ∈ [−L, L], uniform
// spacing h0) form one closed wall; the sphere moves (g = U e_x on its nodes), the tube is held.
// Far from the sphere the fluid is at rest, so how the tube is closed does not enter K (up to the
// exponentially small truncation); but a flat disc cap meets the tube at a right-angled rim,
// where one continuous P1 traction cannot be −p n on both faces: its spurious rim flow is the
// disc-capped tube's largest error (7.1e-3 at λ = 0.3, h0 = 0.5, against 5.9e-4 with
// hemispherical caps, geo::TubeCaps). Measured (kAdaptive, near-field preconditioner):
//   hemispheres, λ = 0.3, L = 8.5, h0 = 0.5, 0.35, 0.25: K = 2.36860, 2.36958, 2.36990,
//     self-convergence order 3.3, extrapolated 2.37006: the published 2.370;
//   hemispheres, λ = 0.5, L = 6, h0 = 0.35, 0.25, 0.18: K = 5.92698, 5.93994, 5.94433,
//     order 3.3, extrapolated 5.9466; disc caps: 5.75361, 5.84341, 5.89190, order 1.9,
//     extrapolated 5.949: the two closures agree, 1.3 % above the published 5.870 — the closed
//     form's own error at this confinement (the sphere in a spherical container, an exact
//     solution at the same λ, converges to 2.3e-4 at order 3.2: test_rigid_wall_container.cpp).
// L = 5, 6, 8 at λ = 0.5, h0 = 0.25 (discs): K = 5.84356, 5.84341, 5.84308. CI runs λ = 0.3
// at h0 = 0.5, 0.35; the rest is labelled slow (executable fluid_rigid_wall_tube_slow).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "fluid_solver/walls/rigid_wall_solver.hpp"
#include "fluid_test_support.hpp"
#include "geometry/walls/conduit_meshes.hpp"

namespace capsim::fluid::testing {
namespace {

constexpr double kPi = std::numbers::pi;

constexpr double kPublished03 = 2.370, kPublished05 = 5.870;  // the values
constexpr double kRounding03 = 5e-4 / 2.370;                  // their last digit, relative

double haberman_sayre(double l) {
  return (1 - 0.75857 * std::pow(l, 5)) /
         (1 - 2.1050 * l + 2.0865 * std::pow(l, 3) - 1.7068 * std::pow(l, 5) + 0.72603 * std::pow(l, 6));
}

struct Drag {
  double K;
  int iterations;
  double balance;   ///< |F_sphere + F_tube| / |F_sphere| (0 for a fluid in equilibrium)
  double rim_flow;  ///< |u|/U at x = L − 0.15 R, r = 0.85 R: fluid there is at rest
};

// K of the unit sphere on the axis of the capped tube R = 1/λ, x ∈ [−L, L], spacing h0.
Drag sphere_in_tube(double lambda, double h0, double L, geo::TubeCaps caps = geo::TubeCaps::kHemisphere,
                    WallPreconditioner pc = WallPreconditioner::kNearField, double growth = 0.0, double h_max = 0.0) {
  geo::RigidWallMesh ball;
  ball.mesh = sphere(3);
  ball.side = geo::FluidSide::kOutside;
  ball.part.assign(ball.mesh.num_elements(), geo::WallPart::kBody);
  geo::TubeSpec spec{1.0 / lambda, -L, L, true, {h0, 0.0, growth, std::max(h0, h_max)}};
  spec.caps = caps;
  const geo::RigidWallMesh tube = geo::make_tube(spec);
  RigidWallOptions o;
  o.quadrature = QuadratureMode::kAdaptive;
  o.preconditioner = pc;
  o.dense_max_nodes = 0;  // one solve: GMRES costs less than the LU
  const RigidWallSolver solver(geo::merge_walls(tube, ball, geo::FluidSide::kInside), o);
  EXPECT_EQ(solver.closed_components(), 2);
  const int nt = tube.mesh.num_nodes(), n = solver.num_nodes();
  geo::Points g = geo::Points::Zero(n, 3);
  g.bottomRows(n - nt).col(0).setOnes();
  const RigidWallResult r = solver.solve(g);
  EXPECT_EQ(r.status, BimStatus::kOk) << r.message;
  double F = 0.0, F_tube = 0.0;
  for (int i = 0; i < n; ++i) (i < nt ? F_tube : F) += solver.node_areas()[i] * r.traction(i, 0);
  const double R = 1.0 / lambda;
  const geo::Points probe = (geo::Points(1, 3) << L - 0.15 * R, 0.85 * R, 0.0).finished();
  const double rim = solver.velocity_at(probe, r.traction).row(0).norm();
  std::printf(
      "lambda %.2f %s caps h0 %.3f growth %.2f h_max %.2f L %.1f: %d nodes, K %.5f, GMRES %d, force balance %.1e, "
      "rim flow %.1e\n",
      lambda, caps == geo::TubeCaps::kDisc ? "disc" : "hemisphere", h0, growth, std::max(h0, h_max), L, n,
      -F / (6 * kPi), r.iterations, std::abs(F + F_tube) / std::abs(F), rim);
  return {-F / (6 * kPi), r.iterations, std::abs(F + F_tube) / std::abs(F), rim};
}

// Successive differences of three meshes shrink as an O(h^p) error: p from their ratio, and the
// Richardson limit.
struct Limit {
  double order, value;
};
Limit extrapolate(const double K[3], const double h[3]) {
  const double p = std::log((K[1] - K[0]) / (K[2] - K[1])) / std::log(h[1] / h[2]);
  return {p, K[2] + (K[2] - K[1]) / (std::pow(h[1] / h[2], p) - 1)};
}

TEST(HabermanSayre, ClosedFormGivesThePublishedValues) {
  EXPECT_NEAR(haberman_sayre(0.3), kPublished03, 5e-4);
  EXPECT_NEAR(haberman_sayre(0.5), kPublished05, 5e-4);
}

TEST(HabermanSayre, CiHemisphereCappedTubeGivesThePublishedDragAndTheDiscRimCarriesTheError) {
  const double h[2] = {0.5, 0.35};
  double K[2];
  K[1] = sphere_in_tube(0.3, h[1], 8.5).K;
  const Drag dome = sphere_in_tube(0.3, h[0], 8.5), flat = sphere_in_tube(0.3, h[0], 8.5, geo::TubeCaps::kDisc);
  const double disc = flat.K;
  K[0] = dome.K;
  const double e = std::abs(K[1] - kPublished03) / kPublished03;
  std::printf("hemispheres: K %.5f, %.5f (published %.3f: %.1e off); disc caps at h0 = 0.5: %.5f\n", K[0], K[1],
              kPublished03, e, disc);
  EXPECT_LT(e, kRounding03);                        // measured 1.8e-4: within the published last digit
  EXPECT_LT(std::abs(K[1] - K[0]), 1.2e-3 * K[1]);  // measured 4.1e-4 (order on three meshes: slow)
  // The disc's rim: 7.1e-3 below at h0 = 0.5, against 5.9e-4 for the hemispheres.
  EXPECT_GT(std::abs(disc - kPublished03), 8 * std::abs(K[0] - kPublished03));
  // Its leak: flow inside the rim where the fluid is at rest (measured 1.1e-2 against 9.7e-5),
  // and forces out of balance (1.0e-3 against 4.2e-5).
  EXPECT_GT(flat.rim_flow, 50 * dome.rim_flow);  // measured 113×
  EXPECT_GT(flat.balance, 10 * dome.balance);    // measured 24×
}

TEST(HabermanSayreSlow, HemisphereCappedTubeConvergesToThePublishedDrag) {
  const double h[3] = {0.5, 0.35, 0.25};
  double K[3];
  for (int k = 0; k < 3; ++k) K[k] = sphere_in_tube(0.3, h[k], 8.5).K;
  const Limit l = extrapolate(K, h);
  std::printf("lambda 0.3: order %.2f, extrapolated K %.5f (published %.3f)\n", l.order, l.value, kPublished03);
  EXPECT_GT(l.order, 2.5);                                         // measured 3.3
  EXPECT_NEAR(l.value, kPublished03, kRounding03 * kPublished03);  // measured 2.37006
}

// λ = 0.5: both closures converge to one drag, 1.3 % above the published 5.870. The discretisation
// holds λ = 0.5 to 2.3e-4 on an exact solution (the spherical container), so the difference is the
// closed form's: it asserts the difference as measured, and fails if either side moves.
TEST(HabermanSayreSlow, HalfRadiusSphereConvergesAboveTheClosedForm) {
  const double h[3] = {0.35, 0.25, 0.18};
  double dome[3], disc[3];
  for (int k = 0; k < 3; ++k) dome[k] = sphere_in_tube(0.5, h[k], 6.0).K;
  for (int k = 0; k < 3; ++k) disc[k] = sphere_in_tube(0.5, h[k], 6.0, geo::TubeCaps::kDisc).K;
  const Limit a = extrapolate(dome, h), b = extrapolate(disc, h);
  std::printf("lambda 0.5: hemispheres order %.2f, K %.4f; discs order %.2f, K %.4f (published %.3f)\n", a.order,
              a.value, b.order, b.value, kPublished05);
  EXPECT_GT(a.order, 2.5);                        // measured 3.3 (discs: 1.9)
  EXPECT_NEAR(a.value, b.value, 1e-3 * a.value);  // measured 5.9466 and 5.949
  const double above = a.value / kPublished05 - 1;
  EXPECT_GT(above, 0.010);  // measured 1.31 %
  EXPECT_LT(above, 0.016);
}

TEST(HabermanSayreSlow, PreconditionerCutsTheIterationsNotTheDrag) {
  const Drag with = sphere_in_tube(0.5, 0.35, 6.0, geo::TubeCaps::kDisc),
             without = sphere_in_tube(0.5, 0.35, 6.0, geo::TubeCaps::kDisc, WallPreconditioner::kNone);
  EXPECT_NEAR(with.K, without.K, 1e-6 * with.K);
  EXPECT_LT(with.iterations, 0.8 * without.iterations);  // measured 38 against 58
}

// Axially stretched elements (graded to h_max = 4 h0 towards the caps) cost a disc-capped tube
// accuracy out of proportion to their spacing: measured 5.8236 at growth 0.1, h_max = 0.3 and
// 5.569 at growth 0.3, h_max = 1.0, against 5.84341 uniform — the grading coarsens the rims,
// whose leak dominates that tube. With hemispherical caps the same gradings cost 7.7e-5 and
// 2.9e-4 (5.93948, 5.93824 against 5.93994 uniform): grading is sound once the rims are gone.
TEST(HabermanSayreSlow, GradingCostsTheDiscRimsNotTheHemispheres) {
  const auto disc = geo::TubeCaps::kDisc, dome = geo::TubeCaps::kHemisphere;
  const auto pc = WallPreconditioner::kNearField;
  const double uniform = sphere_in_tube(0.5, 0.25, 6.0, disc).K;
  const double gentle = sphere_in_tube(0.5, 0.25, 6.0, disc, pc, 0.1, 0.3).K;
  const double stretched = sphere_in_tube(0.5, 0.25, 6.0, disc, pc, 0.3, 1.0).K;
  EXPECT_NEAR(gentle, uniform, 0.005 * uniform);
  EXPECT_LT(stretched, 0.97 * uniform);
  const double dome_uniform = sphere_in_tube(0.5, 0.25, 6.0, dome).K;
  EXPECT_NEAR(sphere_in_tube(0.5, 0.25, 6.0, dome, pc, 0.1, 0.3).K, dome_uniform, 2e-4 * dome_uniform);
  EXPECT_NEAR(sphere_in_tube(0.5, 0.25, 6.0, dome, pc, 0.3, 1.0).K, dome_uniform, 6e-4 * dome_uniform);
}

}  // namespace
}  // namespace capsim::fluid::testing
