// Verify that the W-methods keep their order on the coupled capsule problem with the W the runs
// use: a P1 s = 1 sphere, stretched into an ellipsoid, relaxing under its Skalak membrane
// (Ca_s = 0.2) in simple shear, v(x) = v∞(x) − S[q(x)]/(8π) through the real membrane and
// boundary integral solvers, stepped at fixed h with ROS2 and ROS34PW2 and W_loc = −G H built once
// at t = 0 from the tangent's stable part and the near field's self blocks
// (orchestrator/stepping/stage_system.hpp, LocalStageSystem), turned with the capsule
// (RotatedStageSystem). Against a reference of ROS34PW2 at 4 times its finest step (its error,
// by the order observed, at least 20 times below the finest compared), the observed
// order log2(e(h)/e(h/2)) is 2 for ROS2 and 3 for ROS34PW2 (each within 0.2), although W is
// neither exact nor current: a W-method's order holds for any W.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fluid_solver/bim_solver.hpp"
#include "fluid_solver/near_operator.hpp"
#include "geometry/icosphere.hpp"
#include "orchestrator/stepping/integrator.hpp"
#include "orchestrator/stepping/stage_system.hpp"
#include "orchestrator/stepping/w_method.hpp"
#include "shell_solver/membrane_solver.hpp"
#include "shell_solver/membrane_tangent.hpp"

using namespace capsim;
using namespace capsim::orch;

namespace {

template <class Blocks>
Eigen::SparseMatrix<double> sparse_of(const Blocks& b, int block_size, int n) {
  const int s = block_size == 9 ? 3 : 1;
  std::vector<Eigen::Triplet<double>> t;
  for (size_t q = 0; q < b.row.size(); ++q)
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j)
        t.emplace_back(s * b.row[q] + i, s * b.col[q] + j, b.values[q * block_size + s * i + j]);
  Eigen::SparseMatrix<double> m(s * n, s * n);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

struct Coupled {
  geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  wall::MembraneOptions wall_options() const {
    wall::MembraneOptions o;
    o.law = wall::Law::kSkalak;
    o.shear_modulus = 1.0 / 0.2;
    return o;
  }
  wall::MembraneSolver membrane{mesh, wall_options()};
  fluid::BoundaryIntegralSolver fluid{mesh, physics::BackgroundFlow{}, fluid::BimOptions{}};

  StageFunction f() const {
    return [this](double t, const geo::Points& X, const std::vector<double>& s, const geo::Points&) {
      Stage st;
      st.wall.load = membrane.evaluate(X).load;
      st.wall.state = s;
      st.velocity = fluid.evaluate(t, X, st.wall.load).velocity;
      return st;
    };
  }
  geo::Points start() const {
    geo::Points X = mesh.X;
    X.col(0) *= 1.15, X.col(1) *= 0.9, X.col(2) /= 1.15 * 0.9;
    return X;
  }
  WallFluidJacobian jacobian(const geo::Points& X) const {
    const int n = mesh.num_nodes();
    const wall::MembraneTangent tangent(mesh, wall_options());
    const fluid::NearFieldOperator near(mesh, fluid::BimOptions{});
    return {sparse_of(near.blocks(X, 1e-3), 9, n), sparse_of(tangent.tangent(X, true), 9, n),
            sparse_of(tangent.mass(X), 1, n)};
  }
};

geo::Points step_rosw(const Coupled& c, const WTableau& m, double T, int steps) {
  const StageFunction f = c.f();
  geo::Points X = c.start();
  const geo::Points X0 = X;
  const double h = T / steps;
  LocalStageSystem local(c.jacobian(X0), m.local_w_scale);  // the scale the runs use
  EXPECT_TRUE(local.factor(m.gamma * h).ok());
  for (int k = 0; k < steps; ++k) {
    const RotatedStageSystem turned(local, best_rotation(X0, X));
    X = advance_rosw(m, f, turned, k * h, h, X, f(k * h, X, {}, {})).X;
  }
  return X;
}

}  // namespace

TEST(WMethodCoupled, KeepsItsOrderWithTheLaggedLocalW) {
  const Coupled c;
  const double T = 0.2;
  // The reference: ROS34PW2 at 64 steps, 4 times below its finest step here; its own error is
  // then e(16 steps)/4³ by the order measured below, checked to stay 20 times below the finest
  // compared. ROS2 from 16 steps: on the stiff problem its order shows at smaller steps than
  // ROS34PW2's (from 8 steps it is 1.6).
  const geo::Points ref = step_rosw(c, ros34pw2_tableau(), T, 64);
  double e34_finest = 0.0;
  for (const auto& [m, coarsest] : {std::pair{&ros34pw2_tableau(), 4}, std::pair{&ros2_tableau(), 16}}) {
    std::vector<double> e;
    for (const int steps : {coarsest, 2 * coarsest, 4 * coarsest})
      e.push_back((step_rosw(c, *m, T, steps) - ref).cwiseAbs().maxCoeff());
    const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
    SCOPED_TRACE(std::string(m->name) + ": errors " + std::to_string(e[0]) + " " + std::to_string(e[1]) + " " +
                 std::to_string(e[2]));
    std::printf("%s: max errors %.3e %.3e %.3e, observed orders %.2f %.2f\n", m->name, e[0], e[1], e[2], p1, p2);
    EXPECT_NEAR(p2, m->order, 0.2);
    EXPECT_GT(p1, m->order - 0.6);
    if (m->order == 3) e34_finest = e[2];
    EXPECT_GT(e[2], 20 * e34_finest / 64) << "the finest error must stand above the reference's";
  }
}
