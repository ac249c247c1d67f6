// Curved geometry lift of P1 walls (see curved_geometry.hpp).
#include "geometry/curved_geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>

namespace capsim::geo {

EdgeTopology::EdgeTopology(const Triangles& T) {
  std::map<std::pair<int, int>, int> index;
  element_edges.resize(static_cast<std::size_t>(T.rows()) * 3);
  for (Eigen::Index e = 0; e < T.rows(); ++e)
    for (int k = 0; k < 3; ++k) {
      const int a = T(e, k), b = T(e, (k + 1) % 3);
      const auto key = std::minmax(a, b);
      auto [it, inserted] = index.emplace(key, static_cast<int>(edges.size()));
      if (inserted) edges.push_back(key);
      element_edges[3 * e + k] = it->second;
    }
}

Points vertex_normals(const Points& X, const Triangles& T) {
  Points N = Points::Zero(X.rows(), 3);
  for (Eigen::Index e = 0; e < T.rows(); ++e)
    for (int k = 0; k < 3; ++k) {
      const int v = T(e, k);
      const Eigen::Vector3d e1 = X.row(T(e, (k + 1) % 3)) - X.row(v);
      const Eigen::Vector3d e2 = X.row(T(e, (k + 2) % 3)) - X.row(v);
      N.row(v) += (e1.cross(e2) / (e1.squaredNorm() * e2.squaredNorm())).transpose();
    }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double n = N.row(i).norm();
    if (n > 0) N.row(i) /= n;
  }
  return N;
}

Points lift_to_p2(const Points& X, const Triangles& T, const EdgeTopology& topo, Triangles& Tg) {
  const Points N = vertex_normals(X, T);
  const Eigen::Index nn = X.rows(), ned = static_cast<Eigen::Index>(topo.edges.size());
  Points Xg(nn + ned, 3);
  Xg.topRows(nn) = X;
  for (Eigen::Index k = 0; k < ned; ++k) {
    const auto [a, b] = topo.edges[k];
    const Eigen::Vector3d xa = X.row(a), xb = X.row(b), na = N.row(a), nb = N.row(b);
    Eigen::Vector3d nm = na + nb;
    const double len = nm.norm();
    Eigen::Vector3d m = 0.5 * (xa + xb);
    if (len > 1e-12) m += ((xb - xa).dot(nb - na) / 8.0) * (nm / len);
    Xg.row(nn + k) = m.transpose();
  }
  Tg.resize(T.rows(), 6);
  for (Eigen::Index e = 0; e < T.rows(); ++e) {
    for (int k = 0; k < 3; ++k) Tg(e, k) = T(e, k);
    for (int k = 0; k < 3; ++k) Tg(e, 3 + k) = static_cast<int>(nn + topo.element_edges[3 * e + k]);
  }
  return Xg;
}

}  // namespace capsim::geo
