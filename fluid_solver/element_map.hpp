// Element geometry layer of the boundary integral solver: maps reference coordinates (ξ, η) of
// the triangle {ξ, η ≥ 0, ξ + η ≤ 1} to a point y on the wall, its area density
// |∂y/∂ξ × ∂y/∂η| (dS = jac dξ dη) and unit normal, and gives the shape functions that
// interpolate loads and velocities. P1: flat triangles, N = (1−ξ−η, ξ, η). P2: curved
// triangles, vertices then mid-edge nodes 0–1, 1–2, 2–0 (seed Eq. 3.4). Kernels and quadrature
// only see SurfacePoint, so other element types slot in here.
// Convention: nodes counter-clockwise seen from outside, so the normal points OUTWARD.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "geometry/mesh.hpp"

namespace capsim::fluid {

/// Maximum number of nodes of a supported element (P2).
inline constexpr int kMaxElementNodes = 6;

struct SurfacePoint {
  Eigen::Vector3d y;                         ///< position
  Eigen::Vector3d n;                         ///< unit outward normal
  double jac = 0.0;                          ///< area density, dS = jac dξ dη
  std::array<double, kMaxElementNodes> N{};  ///< shape functions of the element's nodes
};

/// Shape functions at (ξ, η) for `order` 1 or 2; N must hold 3·order values.
void shape_functions(int order, double xi, double eta, double* N);

/// Reference coordinates of local node `a` of an element of `order` 1 or 2.
Eigen::Vector2d reference_node(int order, int a);

/// Geometry of element `e` at (ξ, η). X: #nodes×3 positions, T: #elements×(3·order).
SurfacePoint map_point(const geo::Points& X, const geo::Triangles& T, int order, int e, double xi, double eta);

/// The wall as the integrals see it: a geometry (nodes Xg, connectivity Tg of order
/// geo_order) and the interpolation of q and v (connectivity T of order `order` over the
/// collocation nodes). geo_order > order is the superparametric case (P1 loads and velocities
/// on curved P2 geometry, see curved_geometry.hpp); otherwise Xg = the nodes and Tg = T.
struct Discretization {
  const geo::Points& Xg;     ///< #geometry nodes×3
  const geo::Triangles& Tg;  ///< #elements×(3·geo_order)
  int geo_order;
  const geo::Triangles& T;  ///< #elements×(3·order), indices of collocation nodes
  int order;
  int num_elements() const { return static_cast<int>(T.rows()); }
};

/// Geometry of element e at (ξ, η) from (Xg, Tg); N holds the 3·order interpolation functions.
SurfacePoint map_point(const Discretization& d, int e, double xi, double eta);

/// The map of one element in monomial form, y = c0 + c1 ξ + c2 η + c3 ξ² + c4 ξη + c5 η²
/// (c3..c5 = 0 for flat P1), for evaluating many points of the same element quickly.
class ElementMap {
 public:
  ElementMap(const Discretization& d, int e);
  /// Same result as map_point(d, e, xi, eta). with_normal = false leaves p.n unset.
  void eval(double xi, double eta, SurfacePoint& p, bool with_normal = true) const;
  /// Position y and a = ∂y/∂ξ × ∂y/∂η (|a| = jac, a/|a| = n) at (ξ, η), inline: the quadrature
  /// set-up calls it for every point of every element.
  void geometry(double xi, double eta, Eigen::Vector3d& y, Eigen::Vector3d& a) const {
    y = position(xi, eta);
    const Eigen::Vector3d a1 = c_[1] + 2 * xi * c_[3] + eta * c_[4];
    const Eigen::Vector3d a2 = c_[2] + xi * c_[4] + 2 * eta * c_[5];
    a = a1.cross(a2);
  }
  /// Monomial coefficient c_i (i = 0..5) of the map.
  const Eigen::Vector3d& coefficient(int i) const { return c_[i]; }
  Eigen::Vector3d position(double xi, double eta) const {
    return c_[0] + xi * (c_[1] + xi * c_[3] + eta * c_[4]) + eta * (c_[2] + eta * c_[5]);
  }

 private:
  Eigen::Vector3d c_[6];
  int order_;
  bool curved_;
};

}  // namespace capsim::fluid
