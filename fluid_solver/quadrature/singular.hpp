// Quadrature of weakly singular integrands on the element that holds the collocation point
// (seed section 3.4): the reference triangle is split into sub-triangles with a corner at the
// singular point s, and each is mapped from the unit square by the Duffy (polar-like) map
//   (ξ, η) = s + u ((p_k − s) + w (p_{k+1} − p_k)),  dξ dη = 2 A_k u du dw,
// whose Jacobian vanishes like the distance r, cancelling the 1/r of the Stokeslet.
// Gauss–Legendre with n_radial × n_angular points per sub-triangle (the seed: 6 × 6).
// Given the element's corner positions, the angular variable is replaced by
// t = asinh(distance along the far edge from the foot of the perpendicular / height), which
// makes the 1/r of a flat triangle exactly smooth in t: without it, elongated or obtuse
// triangles (the far edge much longer than the height) need many times more angular points.
#pragma once

#include <Eigen/Core>

#include "geometry/quadrature/triangle_rule.hpp"

namespace capsim::fluid {

/// Duffy rule on the reference triangle for a singularity at reference point (s_xi, s_eta)
/// (a vertex, a mid-edge node, or an interior point). Degenerate sub-triangles are skipped.
/// Weights in the reference measure (Σ w = 1/2, geometry/quadrature/triangle_rule.hpp).
geo::TriangleRule duffy_rule(double s_xi, double s_eta, int n_radial, int n_angular);

/// The same with the asinh angular substitution for the element whose reference corners
/// (0,0), (1,0), (0,1) lie at c0, c1, c2 (the flat triangle through them sets the substitution).
geo::TriangleRule duffy_rule(double s_xi, double s_eta, int n_radial, int n_angular, const Eigen::Vector3d& c0,
                             const Eigen::Vector3d& c1, const Eigen::Vector3d& c2);

/// The same rule appended to `out` (reuses its storage: no allocation once warm).
void append_duffy_rule(double s_xi, double s_eta, int n_radial, int n_angular, const Eigen::Vector3d& c0,
                       const Eigen::Vector3d& c1, const Eigen::Vector3d& c2, geo::TriangleRule& out);

}  // namespace capsim::fluid
