// Quadratic (P2) triangle shape functions of seed Eq. 3.4 and their derivatives, on the
// reference triangle {ξ, η ≥ 0, ξ + η ≤ 1} with λ0 = 1 − ξ − η.
// Node order (mesh.hpp): the three vertices, then the mid-edge nodes of edges 0–1, 1–2, 2–0.
#pragma once

#include <Eigen/Core>

namespace capsim::geo {

struct P2Shape {
  Eigen::Matrix<double, 6, 1> N;     ///< values at (ξ, η)
  Eigen::Matrix<double, 6, 1> dxi;   ///< ∂N/∂ξ
  Eigen::Matrix<double, 6, 1> deta;  ///< ∂N/∂η
};

inline P2Shape p2_shape(double xi, double eta) {
  const double l0 = 1.0 - xi - eta;
  P2Shape s;
  s.N << l0 * (2 * l0 - 1), xi * (2 * xi - 1), eta * (2 * eta - 1), 4 * l0 * xi, 4 * xi * eta, 4 * eta * l0;
  s.dxi << 1 - 4 * l0, 4 * xi - 1, 0, 4 * (l0 - xi), 4 * eta, -4 * eta;
  s.deta << 1 - 4 * l0, 0, 4 * eta - 1, -4 * xi, 4 * xi, 4 * (l0 - eta);
  return s;
}

}  // namespace capsim::geo
