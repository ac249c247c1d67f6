// Free-space Stokes kernels of the boundary integral equation (seed Eq. 2.64), scalar form.
//   single layer  J(r) = I/r + r⊗r/r³            (the Stokeslet times 8π)
//   double layer  K(r) = −6 r⊗r⊗r/r⁵             (the stresslet times 8π)
// with r = y − x from the collocation point x to the integration point y. Contracted with an
// outward normal n(y): (v·K·n)_j = −6 (v·r)(r·n) r_j / r⁵, i.e. the symmetric 3×3 matrix
// M(r, n) = −6 (r·n)/r⁵ r⊗r applied to v. The SoA batch sums live in stokeslet_batch.hpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace capsim::fluid {

/// J(r)·f = f/r + r (r·f)/r³.
inline Eigen::Vector3d stokeslet_apply(const Eigen::Vector3d& r, const Eigen::Vector3d& f) {
  const double r2 = r.squaredNorm();
  const double ri = 1.0 / std::sqrt(r2);
  return f * ri + r * (r.dot(f) * ri * ri * ri);
}

/// J(r) as a 3×3 matrix.
inline Eigen::Matrix3d stokeslet_matrix(const Eigen::Vector3d& r) {
  const double ri = 1.0 / r.norm();
  return Eigen::Matrix3d::Identity() * ri + r * r.transpose() * (ri * ri * ri);
}

/// M(r, n) = −6 (r·n)/r⁵ r⊗r, so that v·K(r)·n = M(r, n)·v.
inline Eigen::Matrix3d stresslet_normal_matrix(const Eigen::Vector3d& r, const Eigen::Vector3d& n) {
  const double r2 = r.squaredNorm();
  const double ri = 1.0 / std::sqrt(r2);
  const double ri5 = ri * ri * ri * ri * ri;
  return r * r.transpose() * (-6.0 * r.dot(n) * ri5);
}

/// v·K(r)·n = −6 (v·r)(r·n) r / r⁵.
inline Eigen::Vector3d stresslet_apply(const Eigen::Vector3d& r, const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
  const double r2 = r.squaredNorm();
  const double ri = 1.0 / std::sqrt(r2);
  const double ri5 = ri * ri * ri * ri * ri;
  return r * (-6.0 * r.dot(v) * r.dot(n) * ri5);
}

}  // namespace capsim::fluid
