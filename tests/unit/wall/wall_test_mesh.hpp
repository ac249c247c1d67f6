// Test meshes of the wall tests: the icosahedron subdivided s times and projected on the unit
// sphere (geo::make_sphere, seed section 3.2, N_E = 20·4^s), and a few helpers (random rotations, smooth deformations)
// shared by the test files.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "geometry/icosphere.hpp"
#include "geometry/mesh.hpp"

namespace capsim::wall::testing {

/// The icosphere of geo::make_sphere (nodes on the unit sphere, N_E = 20·4^s).
inline geo::Mesh icosphere(int subdivisions) { return geo::make_sphere(geo::BaseSolid::kIcosahedron, subdivisions, 1); }

/// P2 version: projected mid-edge nodes after the vertices, rows v0 v1 v2 m01 m12 m20.
inline geo::Mesh icosphere_p2(int subdivisions) {
  return geo::make_sphere(geo::BaseSolid::kIcosahedron, subdivisions, 2);
}

/// A reproducible pseudo-random rotation.
inline Eigen::Matrix3d random_rotation(unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd;
  Eigen::Quaterniond q(nd(gen), nd(gen), nd(gen), nd(gen));
  return q.normalized().toRotationMatrix();
}

/// A smooth, finite, non-isotropic deformation of the unit sphere mesh (stretch up to ~40 %,
/// shear and twist): x = A X + twist, used where a "generic deformed state" is needed.
inline geo::Points deform(const geo::Points& X) {
  geo::Points x(X.rows(), 3);
  for (int i = 0; i < X.rows(); ++i) {
    const Eigen::Vector3d p = X.row(i).transpose();
    Eigen::Vector3d y(1.3 * p.x() + 0.2 * p.y(), 0.8 * p.y() + 0.1 * p.z() * p.z(),
                      0.95 * p.z() + 0.15 * p.x() * p.y());
    const double th = 0.4 * p.z();
    y = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()) * y;
    x.row(i) = y.transpose();
  }
  return x;
}

}  // namespace capsim::wall::testing
