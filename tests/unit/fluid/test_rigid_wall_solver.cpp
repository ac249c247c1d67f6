// Verify that the rigid wall solve (fluid_solver/walls/rigid_wall_solver.hpp) recovers the
// exact tractions of a rigid sphere used as the wall: translating with U, f = −(3/2)(μ/a) U
// (Stokes: drag 6πμaU; Pozrikidis 1992, §2.2), and rotating with Ω, f = −3μ Ω×n (torque 8πμa³Ω),
// with observed orders in h on icospheres s = 2, 3, 4; that the completion fixes the pressure
// level on a closed wall (∫ n·f dS = 0) and reports inconsistent data; that the near-field
// preconditioner changes the iteration count and not the solution; and that a warm start from
// the solution converges at once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "fluid_solver/walls/rigid_wall_solver.hpp"
#include "fluid_test_support.hpp"
#include "geometry/walls/conduit_flows.hpp"
#include "geometry/walls/conduit_meshes.hpp"

namespace capsim::fluid::testing {
namespace {

constexpr double kPi = std::numbers::pi;

geo::RigidWallMesh sphere_wall(int s) {
  geo::RigidWallMesh w;
  w.mesh = sphere(s);
  w.side = geo::FluidSide::kOutside;
  w.part.assign(w.mesh.num_elements(), geo::WallPart::kBody);
  return w;
}

geo::Points constant(int n, const Eigen::Vector3d& v) {
  geo::Points P(n, 3);
  P.rowwise() = v.transpose();
  return P;
}

Eigen::Vector3d integral(const RigidWallSolver& s, const geo::Points& f) {
  return (f.array().colwise() * s.node_areas().array()).colwise().sum().transpose();
}

struct Solve {
  double h, err, drag_err;
  int iterations;
};

// dense: the default dense direct solve on these small walls; false: GMRES (iterations counted).
Solve translate(int s, WallGeometry geometry, WallPreconditioner pc = WallPreconditioner::kNearField,
                bool dense = true) {
  RigidWallOptions o;
  o.geometry = geometry;
  o.preconditioner = pc;
  if (!dense) o.dense_max_nodes = 0;
  const RigidWallSolver solver(sphere_wall(s), o);
  const Eigen::Vector3d U(0.3, -1.0, 0.6);
  const int n = solver.num_nodes();
  const RigidWallResult r = solver.solve(constant(n, U));
  EXPECT_EQ(r.status, BimStatus::kOk) << r.message;
  EXPECT_LT(r.residual, 1e-8);
  EXPECT_LT(r.flux_mismatch, 1e-12);
  const double drag_err = (integral(solver, r.traction) + 6 * kPi * U).norm() / (6 * kPi * U.norm());
  return {mean_edge(sphere(s)), max_rel_error(r.traction, constant(n, -1.5 * U)), drag_err, r.iterations};
}

TEST(RigidWallSolver, TranslatingSphereCarriesStokesTraction) {
  // Lifted geometry (the default): nodal traction errors 6.1e-4, 5.1e-5, 1.0e-5 (orders 3.6,
  // 2.4), drag 6.0e-5, 3.7e-6, 2.2e-7 (order 4.1, the lift's O(h⁴)). Flat facets: nodal
  // 6.3e-2, 1.5e-2 (order 2.05), drag 5.4e-3, 1.4e-3 (order 1.98).
  Solve curved[3], flat[2];
  for (int s = 2; s <= 4; ++s) curved[s - 2] = translate(s, WallGeometry::kCurved);
  for (int s = 2; s <= 3; ++s) flat[s - 2] = translate(s, WallGeometry::kFlat);
  for (const Solve& r : curved)
    std::printf("curved h %.4f traction %.3e drag %.3e GMRES %d\n", r.h, r.err, r.drag_err, r.iterations);
  for (const Solve& r : flat)
    std::printf("flat   h %.4f traction %.3e drag %.3e GMRES %d\n", r.h, r.err, r.drag_err, r.iterations);
  EXPECT_LT(curved[2].err, 1.5e-5);
  EXPECT_LT(curved[2].drag_err, 3e-7);
  EXPECT_GT(order(curved[0].err, curved[1].err, curved[0].h, curved[1].h), 3.3);
  EXPECT_GT(order(curved[1].err, curved[2].err, curved[1].h, curved[2].h), 2.2);
  EXPECT_GT(order(curved[1].drag_err, curved[2].drag_err, curved[1].h, curved[2].h), 3.8);
  EXPECT_GT(order(flat[0].err, flat[1].err, flat[0].h, flat[1].h), 1.9);
  EXPECT_GT(order(flat[0].drag_err, flat[1].drag_err, flat[0].h, flat[1].h), 1.9);
  EXPECT_LT(flat[1].drag_err, 1.6e-3);
}

TEST(RigidWallSolver, RotatingSphereCarriesTheRotletTraction) {
  // f = −3 Ω×n; errors 1.20e-2, 3.28e-3 at s = 2, 3 (order 1.9, as the capsule solver's
  // rotation, fluid_solver/README.md); the torque ∫ x×f dS = −8πΩ.
  double err[2], h[2];
  for (int s = 2; s <= 3; ++s) {
    const RigidWallSolver solver(sphere_wall(s), RigidWallOptions{});
    const Eigen::Vector3d W(0.4, 0.9, -0.2);
    const geo::Points& X = sphere(s).X;
    const RigidWallResult r = solver.solve(cross(W, X));
    ASSERT_EQ(r.status, BimStatus::kOk);
    err[s - 2] = max_rel_error(r.traction, -3.0 * cross(W, normals(X)));
    h[s - 2] = mean_edge(sphere(s));
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    for (int i = 0; i < solver.num_nodes(); ++i)
      torque += solver.node_areas()[i] * Eigen::Vector3d(X.row(i)).cross(Eigen::Vector3d(r.traction.row(i)));
    EXPECT_LT((torque + 8 * kPi * W).norm() / (8 * kPi * W.norm()), 2 * err[s - 2]);
  }
  EXPECT_LT(err[1], 3.5e-3);
  EXPECT_GT(order(err[0], err[1], h[0], h[1]), 1.8);
}

TEST(RigidWallSolver, PreconditionerChangesIterationsNotTheSolution) {
  // On this quasi-uniform smooth wall the near-field preconditioner costs iterations (measured
  // 12 against 7 at s = 3); it pays in a tube (test_rigid_wall_tube: 38 against 58).
  const Solve with = translate(3, WallGeometry::kCurved, WallPreconditioner::kNearField, false);
  const Solve without = translate(3, WallGeometry::kCurved, WallPreconditioner::kNone, false);
  const Solve direct = translate(3, WallGeometry::kCurved);
  EXPECT_NEAR(direct.err, with.err, 1e-6);
  EXPECT_EQ(direct.iterations, 0);
  std::printf("sphere s = 3: GMRES %d preconditioned, %d not\n", with.iterations, without.iterations);
  EXPECT_NEAR(with.err, without.err, 1e-6);
  EXPECT_GT(with.iterations, without.iterations);
}

// The dense direct solve (RigidWallOptions::dense_max_nodes) factorises the operator GMRES
// iterates on (the kFull rule plus the near corrections): a sphere translating in a capped tube
// (two closed components, curved lift, sharp rims) gets the same traction from both to the GMRES
// tolerance, and its own residual is round-off.
TEST(RigidWallSolver, DenseSolveIsTheGmresSolveOfTheSameOperator) {
  geo::RigidWallMesh ball = sphere_wall(2);
  const geo::RigidWallMesh tube = geo::make_tube({2.0, -4.0, 4.0, true, {0.4, 0.0, 0.0, 0.4}});
  const geo::RigidWallMesh wall = geo::merge_walls(tube, ball, geo::FluidSide::kInside);
  RigidWallOptions o;
  o.tolerance = 1e-12;
  const ThreadCount one(1);
  const RigidWallSolver direct(wall, o);
  o.dense_max_nodes = 0;
  const RigidWallSolver iterative(wall, o);
  ASSERT_TRUE(direct.dense());
  ASSERT_FALSE(iterative.dense());
  EXPECT_EQ(direct.dense_bytes(), sizeof(double) * 9 * direct.num_nodes() * direct.num_nodes());
  EXPECT_EQ(iterative.dense_bytes(), 0u);
  const int nt = tube.mesh.num_nodes(), n = direct.num_nodes();
  geo::Points g = geo::Points::Zero(n, 3);
  g.bottomRows(n - nt).col(0).setOnes();
  g.bottomRows(n - nt).col(2).setConstant(0.3);
  const RigidWallResult a = direct.solve(g), b = iterative.solve(g);
  ASSERT_EQ(a.status, BimStatus::kOk) << a.message;
  ASSERT_EQ(b.status, BimStatus::kOk) << b.message;
  const double diff = max_rel_error(a.traction, b.traction);
  std::printf("%d nodes: dense vs GMRES (%d iterations) %.2e, dense residual %.1e\n", n, b.iterations, diff,
              a.residual);
  EXPECT_EQ(a.iterations, 0);
  EXPECT_LT(a.residual, 1e-12);  // the factorisation's, on the setup's probe: measured 1.8e-14
  EXPECT_LT(diff, 2e-11);        // measured 2.6e-12
  // Assembly (one target per thread) and the serial LU: the same bits on 1 and 2 threads.
  geo::Points two;
  {
    const ThreadCount threads(2);
    o.dense_max_nodes = 2000;
    two = RigidWallSolver(wall, o).solve(g).traction;
  }
  EXPECT_EQ((two - a.traction).cwiseAbs().maxCoeff(), 0.0);
}

TEST(RigidWallSolver, CompletionFixesThePressureLevelAndFlagsInconsistentData) {
  const RigidWallSolver solver(sphere_wall(2), RigidWallOptions{});
  EXPECT_EQ(solver.closed_components(), 1);
  const int n = solver.num_nodes();
  const Eigen::Vector3d U(0.0, 0.0, 1.0);
  const RigidWallResult plain = solver.solve(constant(n, U));
  // A warm start carrying a uniform pressure (the single layer's null mode) still ends at the
  // solution with ∫ n·f dS = 0, and a warm start at the solution needs no iteration.
  const geo::Points nodes_n = normals(sphere(2).X);
  const RigidWallResult shifted = solver.solve(constant(n, U), plain.traction + 5.0 * nodes_n);
  EXPECT_LT(max_rel_error(shifted.traction, plain.traction), 1e-6);
  const RigidWallResult again = solver.solve(constant(n, U), plain.traction);
  EXPECT_EQ(again.iterations, 0);
  double pressure = 0.0;
  for (int i = 0; i < n; ++i) pressure += solver.node_areas()[i] * nodes_n.row(i).dot(plain.traction.row(i));
  EXPECT_LT(std::abs(pressure), 1e-8 * 4 * kPi);
  // Radial outflow through a rigid closed wall has no solution: the mismatch says so.
  EXPECT_LT(plain.flux_mismatch, 1e-12);
  EXPECT_GT(solver.solve(nodes_n).flux_mismatch, 0.95);  // 0.989: node normals vs the lifted surface
}

TEST(RigidWallSolver, RejectsBadInput) {
  geo::RigidWallMesh w = sphere_wall(1);
  RigidWallOptions o;
  o.tolerance = 0.0;
  EXPECT_THROW(RigidWallSolver(w, o), std::invalid_argument);
  w.side = geo::FluidSide::kInside;  // normals disagree with the side
  EXPECT_THROW(RigidWallSolver(w, RigidWallOptions{}), std::invalid_argument);
  const RigidWallSolver solver(sphere_wall(1), RigidWallOptions{});
  EXPECT_THROW(solver.solve(geo::Points::Zero(3, 3)), std::invalid_argument);
  geo::Points g = geo::Points::Zero(solver.num_nodes(), 3);
  g(0, 0) = NAN;
  EXPECT_THROW(solver.solve(g), std::invalid_argument);
}

struct DuctRun {
  double h, err, pressure_err;
  int iterations;
};

// The closed square duct |y|, |z| ≤ 1, x ∈ [−2, 2], with the duct's Poiseuille profile given on
// its caps and no slip on its sides: the exact flow inside is that Poiseuille flow, at any length.
DuctRun empty_duct(double h0) {
  const geo::RigidWallMesh wall = geo::make_duct({1.0, 1.0, -2.0, 2.0, true, {h0, 0.0, 0.0, h0}});
  const geo::DuctPoiseuille flow{1.0, 1.0, 1.0};
  const RigidWallSolver solver(wall, RigidWallOptions{});
  const int n = solver.num_nodes();
  geo::Points g = geo::Points::Zero(n, 3);
  for (int i = 0; i < n; ++i)
    if (std::abs(std::abs(wall.mesh.X(i, 0)) - 2.0) < 1e-12)
      g.row(i) = flow.velocity(Eigen::Vector3d(wall.mesh.X.row(i))).transpose();
  const RigidWallResult r = solver.solve(g);
  EXPECT_EQ(r.status, BimStatus::kOk) << r.message;
  EXPECT_LT(r.flux_mismatch, 1e-3);  // P1 fluxes of the two caps on the lifted surface
  geo::Points P(6, 3);
  P << 0, 0, 0, 0.3, 0.5, 0, -0.4, 0.5, 0.5, 0.8, -0.7, 0.3, 0, 0.9, 0, 0.5, 0.2, -0.8;
  const geo::Points u = solver.velocity_at(P, r.traction);
  double err = 0.0;
  for (int k = 0; k < P.rows(); ++k)
    err = std::max(err, (Eigen::Vector3d(u.row(k)) - flow.velocity(Eigen::Vector3d(P.row(k)))).norm());
  // Pressure drop: f = σ·n with n into the fluid, so f_x = −p_in on the inlet cap (n = +e_x)
  // and +p_out on the outlet cap; cap means over the cap elements (P1 f, flat facets).
  double in = 0, out = 0, a_in = 0, a_out = 0;
  for (int e = 0; e < wall.mesh.num_elements(); ++e) {
    if (wall.part[e] == geo::WallPart::kLateral) continue;
    const Eigen::Vector3d a = wall.mesh.X.row(wall.mesh.T(e, 0)), b = wall.mesh.X.row(wall.mesh.T(e, 1)),
                          c = wall.mesh.X.row(wall.mesh.T(e, 2));
    const double A = 0.5 * (b - a).cross(c - a).norm();
    const double fx =
        (r.traction(wall.mesh.T(e, 0), 0) + r.traction(wall.mesh.T(e, 1), 0) + r.traction(wall.mesh.T(e, 2), 0)) / 3;
    (wall.part[e] == geo::WallPart::kInletCap ? in : out) += A * fx;
    (wall.part[e] == geo::WallPart::kInletCap ? a_in : a_out) += A;
  }
  const double drop = -in / a_in - out / a_out, exact = flow.pressure_gradient() * 4.0;
  std::printf(
      "duct h0 %.3f: %d nodes, velocity error %.3e (of u_max 2.096), pressure drop %.5f (exact %.5f), GMRES %d\n", h0,
      n, err, drop, exact, r.iterations);
  return {h0, err, std::abs(drop - exact) / exact, r.iterations};
}

// Measured: velocity error (max over six interior points, one at 0.1 from a side) 0.132, 0.067
// at h0 = 0.25, 0.18 (order 2.1, of u_max = 2.096). The caps' mean normal tractions give a
// "pressure drop" 28.81, 30.57 against G L = 28.45: it does not converge. With inflow/outflow
// caps the single-layer density is not the physical traction (the double layer of the prescribed
// cap velocity is left out of these data; InflowCapsNeedTheirDoubleLayer puts it in): the
// velocity of this representation is verified here, its density is not a traction.
TEST(RigidWallSolver, EmptyDuctCarriesTheSeriesPoiseuilleFlow) {
  const DuctRun coarse = empty_duct(0.25), fine = empty_duct(0.18);
  EXPECT_LT(fine.err, 0.075);
  EXPECT_GT(order(coarse.err, fine.err, coarse.h, fine.h), 1.8);
}

// With the double layer of the cap velocity in the data (boundary_velocity_term), f is the
// physical traction: on a side, f_x = −μ ∂u/∂y at y = 1 (mid-face node x = 0, z = 0) and the caps'
// mean normal tractions differ by G L. Measured at h0 = 0.25, 0.18: side 4.4851, 4.6169 against
// 4.8038, 4.7792 (the node's z shifts; errors 6.6e-2, 3.4e-2, order 2.0), the cap drop 23.12,
// 24.91 against 28.45 (errors 0.19, 0.125, order 1.2; 25.99 at h0 = 0.125 in a scratch run: the
// rims' corner flow converges slowly).
TEST(RigidWallSolver, InflowCapsNeedTheirDoubleLayer) {
  double side_err[2], drop_err[2];
  const double h0[2] = {0.25, 0.18};
  for (int k = 0; k < 2; ++k) {
    const geo::RigidWallMesh wall = geo::make_duct({1.0, 1.0, -2.0, 2.0, true, {h0[k], 0.0, 0.0, h0[k]}});
    const geo::DuctPoiseuille flow{1.0, 1.0, 1.0};
    RigidWallOptions o;
    o.geometry = WallGeometry::kFlat;
    const RigidWallSolver solver(wall, o);
    const int n = solver.num_nodes();
    geo::Points u = geo::Points::Zero(n, 3);
    for (int i = 0; i < n; ++i)
      if (std::abs(std::abs(wall.mesh.X(i, 0)) - 2.0) < 1e-12)
        u.row(i) = flow.velocity(Eigen::Vector3d(wall.mesh.X.row(i))).transpose();
    const RigidWallResult r = solver.solve(solver.boundary_velocity_term(u));
    ASSERT_EQ(r.status, BimStatus::kOk) << r.message;
    int mid = 0;
    for (int i = 1; i < n; ++i)
      if ((wall.mesh.X.row(i) - Eigen::RowVector3d(0, 1, 0)).norm() <
          (wall.mesh.X.row(mid) - Eigen::RowVector3d(0, 1, 0)).norm())
        mid = i;
    const Eigen::Vector3d xm = wall.mesh.X.row(mid).transpose(), in(0, -1e-5, 0);
    const double shear =
        -(flow.velocity(Eigen::Vector3d(xm + in)).x() - flow.velocity(Eigen::Vector3d(xm + 2 * in)).x()) / 1e-5;
    side_err[k] = std::abs(r.traction(mid, 0) - shear) / shear;
    double p_in = 0, p_out = 0, a_in = 0, a_out = 0;
    for (int e = 0; e < wall.mesh.num_elements(); ++e) {
      if (wall.part[e] == geo::WallPart::kLateral) continue;
      const Eigen::Vector3d a = wall.mesh.X.row(wall.mesh.T(e, 0)), b = wall.mesh.X.row(wall.mesh.T(e, 1)),
                            c = wall.mesh.X.row(wall.mesh.T(e, 2));
      const double A = 0.5 * (b - a).cross(c - a).norm();
      const double fx =
          (r.traction(wall.mesh.T(e, 0), 0) + r.traction(wall.mesh.T(e, 1), 0) + r.traction(wall.mesh.T(e, 2), 0)) / 3;
      const bool inlet = wall.part[e] == geo::WallPart::kInletCap;
      (inlet ? p_in : p_out) += inlet ? -A * fx : A * fx;
      (inlet ? a_in : a_out) += A;
    }
    const double drop = p_in / a_in - p_out / a_out, exact = flow.pressure_gradient() * 4.0;
    drop_err[k] = std::abs(drop - exact) / exact;
    std::printf("inflow caps h0 %.2f: side traction %.4f (exact %.4f), drop %.4f (exact %.4f), GMRES %d\n", h0[k],
                r.traction(mid, 0), shear, drop, exact, r.iterations);
  }
  EXPECT_LT(side_err[1], 0.045);
  EXPECT_GT(order(side_err[0], side_err[1], h0[0], h0[1]), 1.4);
  EXPECT_LT(drop_err[1], drop_err[0]);
  EXPECT_GT(order(drop_err[0], drop_err[1], h0[0], h0[1]), 0.9);
}

TEST(RigidWallSolver, BoundaryVelocityTermOfRigidDataIsTheData) {
  // Sphere translating inside a closed capped tube (one bounded fluid): −D̃[u]/8π = u on both.
  geo::RigidWallMesh ball = sphere_wall(2);
  const geo::RigidWallMesh tube = geo::make_tube({2.0, -4.0, 4.0, true, {0.4, 0.0, 0.0, 0.4}});
  RigidWallOptions o;
  o.geometry = WallGeometry::kFlat;
  const RigidWallSolver solver(geo::merge_walls(tube, ball, geo::FluidSide::kInside), o);
  const int nt = tube.mesh.num_nodes(), n = solver.num_nodes();
  geo::Points u = geo::Points::Zero(n, 3);
  u.bottomRows(n - nt).col(0).setOnes();
  const geo::Points term = solver.boundary_velocity_term(u);
  const double err = (term - u).rowwise().norm().maxCoeff();
  std::printf("rigid data: max |term - u| %.3e\n", err);
  EXPECT_LT(err, 1e-7);  // measured 2.0e-9: flat facets annihilate rigid motions exactly
}

}  // namespace
}  // namespace capsim::fluid::testing
