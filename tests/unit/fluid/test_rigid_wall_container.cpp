// Verify that the rigid wall solve gives the exact drag of a sphere (radius a = 1) translating
// with U at the centre of a fixed spherical container (radius b, λ = a/b), a confined flow with
// an exact solution, and with it that the discretisation holds a strong confinement (λ = 0.5,
// the largest Haberman & Sayre case, docs/walls.md "Verification"): it separates the
// discretisation's error from a reference's.
// Exact solution (Stokes' stream function, derived here, not quoted): ψ = sin²θ F(r) with
// E⁴ψ = 0 gives F = A r⁴ + B r² + C r + D/r; u_r = 2F cosθ/r², u_θ = −F' sinθ/r. No slip,
// u = U e_z at r = a and 0 at r = b: F(a) = Ua²/2, F'(a) = Ua, F(b) = F'(b) = 0. Only the
// Stokeslet term C r carries force, F_z = −8πμC on the sphere (unbounded: C = (3/4)Ua, the
// drag 6πμaU), so K = C/((3/4)Ua). The 4 × 4 system is solved below; it reduces to
// K = (1 − λ⁵)/(1 − (9/4)λ + (5/2)λ³ − (9/4)λ⁵ + λ⁶) (checked to round-off: 7.29412 at λ = 0.5).
// Meshes: icospheres, the container at the sphere's spacing (inner s, outer s + 1 at b = 2).
// The container's force balances the sphere's (the fluid is in equilibrium).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "fluid_solver/walls/rigid_wall_solver.hpp"
#include "fluid_test_support.hpp"

namespace capsim::fluid::testing {
namespace {

constexpr double kPi = std::numbers::pi;

// K from the stream function's boundary conditions (a = U = 1).
double container_drag(double lambda) {
  const double b = 1.0 / lambda;
  Eigen::Matrix4d M;
  Eigen::Vector4d rhs(0.5, 1.0, 0.0, 0.0);
  auto row = [](double r) { return Eigen::RowVector4d(r * r * r * r, r * r, r, 1 / r); };
  auto drow = [](double r) { return Eigen::RowVector4d(4 * r * r * r, 2 * r, 1, -1 / (r * r)); };
  M << row(1.0), drow(1.0), row(b), drow(b);
  return M.partialPivLu().solve(rhs)(2) / 0.75;
}

double container_closed_form(double l) {
  return (1 - std::pow(l, 5)) / (1 - 2.25 * l + 2.5 * std::pow(l, 3) - 2.25 * std::pow(l, 5) + std::pow(l, 6));
}

struct Drag {
  double K, balance, h;
};

Drag sphere_in_container(double lambda, int s, int outer_s) {
  geo::RigidWallMesh ball, cell;
  ball.mesh = sphere(s);
  ball.side = geo::FluidSide::kOutside;
  ball.part.assign(ball.mesh.num_elements(), geo::WallPart::kBody);
  cell.mesh = sphere(outer_s);
  cell.mesh.X /= lambda;
  geo::flip_orientation(cell.mesh);  // normals into the fluid, inward
  cell.side = geo::FluidSide::kInside;
  cell.part.assign(cell.mesh.num_elements(), geo::WallPart::kBody);
  RigidWallOptions o;
  o.quadrature = QuadratureMode::kAdaptive;
  o.dense_max_nodes = 0;  // one solve: GMRES is cheaper than the LU
  const RigidWallSolver solver(geo::merge_walls(cell, ball, geo::FluidSide::kInside), o);
  EXPECT_EQ(solver.closed_components(), 2);
  const int nc = cell.mesh.num_nodes(), n = solver.num_nodes();
  geo::Points g = geo::Points::Zero(n, 3);
  g.bottomRows(n - nc).col(2).setOnes();
  const RigidWallResult r = solver.solve(g);
  EXPECT_EQ(r.status, BimStatus::kOk) << r.message;
  double F_ball = 0.0, F_cell = 0.0;
  for (int i = 0; i < n; ++i) (i < nc ? F_cell : F_ball) += solver.node_areas()[i] * r.traction(i, 2);
  const double K = -F_ball / (6 * kPi);
  std::printf("lambda %.2f inner s = %d, outer s = %d: %d nodes, K %.5f (exact %.5f), error %.2e, GMRES %d\n", lambda,
              s, outer_s, n, K, container_drag(lambda), std::abs(K / container_drag(lambda) - 1), r.iterations);
  return {K, std::abs(F_ball + F_cell) / std::abs(F_ball), mean_edge(sphere(s))};
}

TEST(SphereInContainer, StreamFunctionGivesTheClosedForm) {
  for (double l : {0.1, 0.3, 0.5, 0.7})
    EXPECT_NEAR(container_drag(l), container_closed_form(l), 1e-12 * container_drag(l));
  EXPECT_NEAR(container_drag(1e-4), 1.0, 3e-4);  // Stokes' drag when the container recedes
}

TEST(SphereInContainer, DragConvergesToTheExactValueAtHalfRadius) {
  const double exact = container_drag(0.5);
  const Drag coarse = sphere_in_container(0.5, 2, 3), fine = sphere_in_container(0.5, 3, 4);
  const double e0 = std::abs(coarse.K - exact) / exact, e1 = std::abs(fine.K - exact) / exact;
  std::printf("orders: %.2f; force balance %.1e, %.1e\n", order(e0, e1, coarse.h, fine.h), coarse.balance,
              fine.balance);
  EXPECT_LT(e1, 1e-3);
  EXPECT_GT(order(e0, e1, coarse.h, fine.h), 1.8);
  EXPECT_LT(fine.balance, 1e-3);
}

}  // namespace
}  // namespace capsim::fluid::testing
