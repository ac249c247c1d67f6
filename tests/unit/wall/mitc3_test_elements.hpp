// Element fixtures shared by the nonlinear MITC3 tests: a warped element (a facet off a plane,
// directors tilted from its normal, as on a curved shell) and the configuration update of a
// 15-DOF increment (displacements, rotations about the current v1, v2).
#pragma once

#include <random>

#include "shell_solver/elements/mitc3.hpp"

namespace capsim::wall::testing {

inline Mitc3Geometry warped_element(unsigned seed) {
  using V3 = Eigen::Vector3d;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mitc3Geometry g;
  g.X = {V3(0, 0, 0), V3(1.0 + 0.2 * u(gen), 0.1 * u(gen), 0.2 * u(gen)),
         V3(0.2 * u(gen), 0.8 + 0.2 * u(gen), 0.2 * u(gen))};
  const V3 n = (g.X[1] - g.X[0]).cross(g.X[2] - g.X[0]).normalized();
  for (auto& f : g.frame) f = make_director_frame((n + 0.2 * V3(u(gen), u(gen), u(gen))).normalized(), V3::UnitX());
  return g;
}

inline Mitc3Geometry perturb(const Mitc3Geometry& cur, const Mitc3Vector& q) {
  Mitc3Geometry g = cur;
  for (int a = 0; a < 3; ++a) {
    g.X[a] += q.segment<3>(5 * a);
    g.frame[a] = rotate_frame(cur.frame[a], q(5 * a + 3) * cur.frame[a].v1 + q(5 * a + 4) * cur.frame[a].v2);
  }
  return g;
}

}  // namespace capsim::wall::testing
