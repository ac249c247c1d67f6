// P1 and P2 triangle maps (see element_map.hpp).
#include "fluid_solver/element_map.hpp"

#include <Eigen/Geometry>
#include <stdexcept>

namespace capsim::fluid {
namespace {

// Shape function derivatives dN/dξ, dN/dη.
void shape_derivatives(int order, double xi, double eta, double* dxi, double* deta) {
  if (order == 1) {
    dxi[0] = -1, dxi[1] = 1, dxi[2] = 0;
    deta[0] = -1, deta[1] = 0, deta[2] = 1;
    return;
  }
  const double l0 = 1.0 - xi - eta;
  // N0 = l0(2l0−1), N1 = ξ(2ξ−1), N2 = η(2η−1), N3 = 4 l0 ξ, N4 = 4 ξ η, N5 = 4 η l0.
  dxi[0] = -(4 * l0 - 1), dxi[1] = 4 * xi - 1, dxi[2] = 0;
  dxi[3] = 4 * (l0 - xi), dxi[4] = 4 * eta, dxi[5] = -4 * eta;
  deta[0] = -(4 * l0 - 1), deta[1] = 0, deta[2] = 4 * eta - 1;
  deta[3] = -4 * xi, deta[4] = 4 * xi, deta[5] = 4 * (l0 - eta);
}

}  // namespace

void shape_functions(int order, double xi, double eta, double* N) {
  const double l0 = 1.0 - xi - eta;
  if (order == 1) {
    N[0] = l0, N[1] = xi, N[2] = eta;
    return;
  }
  N[0] = l0 * (2 * l0 - 1), N[1] = xi * (2 * xi - 1), N[2] = eta * (2 * eta - 1);
  N[3] = 4 * l0 * xi, N[4] = 4 * xi * eta, N[5] = 4 * eta * l0;
}

Eigen::Vector2d reference_node(int order, int a) {
  static const double r[6][2] = {{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}};
  if (a < 0 || a >= 3 * order) throw std::logic_error("reference_node: bad local node");
  return {r[a][0], r[a][1]};
}

SurfacePoint map_point(const geo::Points& X, const geo::Triangles& T, int order, int e, double xi, double eta) {
  SurfacePoint p;
  const int m = 3 * order;
  double dxi[kMaxElementNodes], deta[kMaxElementNodes];
  shape_functions(order, xi, eta, p.N.data());
  shape_derivatives(order, xi, eta, dxi, deta);
  Eigen::Vector3d y = Eigen::Vector3d::Zero(), a1 = Eigen::Vector3d::Zero(), a2 = Eigen::Vector3d::Zero();
  for (int a = 0; a < m; ++a) {
    const Eigen::Vector3d xa = X.row(T(e, a)).transpose();
    y += p.N[a] * xa;
    a1 += dxi[a] * xa;
    a2 += deta[a] * xa;
  }
  const Eigen::Vector3d c = a1.cross(a2);
  p.y = y;
  p.jac = c.norm();
  p.n = p.jac > 0 ? Eigen::Vector3d(c / p.jac) : Eigen::Vector3d::Zero();
  return p;
}

SurfacePoint map_point(const Discretization& d, int e, double xi, double eta) {
  SurfacePoint p = map_point(d.Xg, d.Tg, d.geo_order, e, xi, eta);
  if (d.order != d.geo_order) {
    p.N.fill(0.0);
    shape_functions(d.order, xi, eta, p.N.data());
  }
  return p;
}

ElementMap::ElementMap(const Discretization& d, int e) : order_(d.order), curved_(d.geo_order == 2) {
  auto x = [&](int a) -> Eigen::Vector3d { return d.Xg.row(d.Tg(e, a)).transpose(); };
  const Eigen::Vector3d x0 = x(0), x1 = x(1), x2 = x(2);
  c_[0] = x0;
  if (!curved_) {
    c_[1] = x1 - x0, c_[2] = x2 - x0;
    c_[3] = c_[4] = c_[5] = Eigen::Vector3d::Zero();
    return;
  }
  const Eigen::Vector3d x3 = x(3), x4 = x(4), x5 = x(5);
  c_[1] = -3 * x0 - x1 + 4 * x3;
  c_[2] = -3 * x0 - x2 + 4 * x5;
  c_[3] = 2 * x0 + 2 * x1 - 4 * x3;
  c_[4] = 4 * (x0 - x3 + x4 - x5);
  c_[5] = 2 * x0 + 2 * x2 - 4 * x5;
}

void ElementMap::eval(double xi, double eta, SurfacePoint& p, bool with_normal) const {
  Eigen::Vector3d c;
  geometry(xi, eta, p.y, c);
  p.jac = c.norm();
  if (with_normal) p.n = p.jac > 0 ? Eigen::Vector3d(c / p.jac) : Eigen::Vector3d::Zero();
  shape_functions(order_, xi, eta, p.N.data());
}

}  // namespace capsim::fluid
