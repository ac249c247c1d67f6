// Shared helpers of the fluid tests: sphere meshes, exact Stokes solutions on the unit sphere,
// error norms and observed orders.
#pragma once

#include <omp.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "fluid_solver/bim_solver.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/mesh.hpp"

namespace capsim::fluid::testing {

/// OpenMP team size of the calling thread for one scope (the servers set it once at start).
class ThreadCount {
 public:
  explicit ThreadCount(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(saved_); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;

 private:
  int saved_;
};

/// Unit icosphere, s subdivisions, cached (nodes on |x| = 1).
inline const geo::Mesh& sphere(int s) {
  static std::map<int, geo::Mesh> cache;
  auto it = cache.find(s);
  if (it == cache.end()) it = cache.emplace(s, geo::make_sphere(geo::BaseSolid::kIcosahedron, s)).first;
  return it->second;
}

/// Mean edge length of the P1 mesh (the h of the observed orders).
inline double mean_edge(const geo::Mesh& m) {
  double sum = 0;
  for (int e = 0; e < m.num_elements(); ++e)
    for (int a = 0; a < 3; ++a) sum += (m.X.row(m.T(e, a)) - m.X.row(m.T(e, (a + 1) % 3))).norm();
  return sum / (3.0 * m.num_elements());
}

/// Exact outward normal of the unit sphere at each node: n = x/|x|.
inline geo::Points normals(const geo::Points& X) { return X.rowwise().normalized(); }

/// Apply a 3×3 matrix to every row: out_i = A·p_i.
inline geo::Points apply(const Eigen::Matrix3d& A, const geo::Points& P) { return P * A.transpose(); }

/// Ω × p for every row.
inline geo::Points cross(const Eigen::Vector3d& w, const geo::Points& P) {
  geo::Points out(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) out.row(i) = w.cross(Eigen::Vector3d(P.row(i))).transpose();
  return out;
}

/// max_i |v_i − v_ref,i| / max_i |v_ref,i|  (or absolute when the reference is 0).
inline double max_rel_error(const geo::Points& v, const geo::Points& ref) {
  const double scale = ref.rowwise().norm().maxCoeff();
  const double err = (v - ref).rowwise().norm().maxCoeff();
  return scale > 0 ? err / scale : err;
}

inline double order(double e1, double e2, double h1, double h2) { return std::log(e1 / e2) / std::log(h1 / h2); }

/// A symmetric traceless matrix (a generic strain), fixed.
inline Eigen::Matrix3d strain_matrix() {
  Eigen::Matrix3d A;
  A << 0.7, 0.3, -0.2,  //
      0.3, -0.4, 0.5,   //
      -0.2, 0.5, -0.3;
  return A;
}

inline BimResult solve(const geo::Mesh& mesh, const physics::BackgroundFlow& flow, const geo::Points& q,
                       BimOptions o = {}) {
  BoundaryIntegralSolver s(mesh, flow, o);
  return s.evaluate(0.0, mesh.X, q);
}

inline physics::BackgroundFlow quiescent() {
  physics::BackgroundFlow f;
  f.kind = physics::FlowKind::kQuiescent;
  return f;
}

}  // namespace capsim::fluid::testing
