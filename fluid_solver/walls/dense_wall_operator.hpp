// The fixed wall's single layer −(1/8π) S_w as a dense matrix, assembled once (docs/walls.md
// "Speed"): the 12-point rule on every element (the kFull far rule of far_field.hpp, with P1
// shape functions on the flat or lifted surface) plus the singular and nearly singular
// correction blocks of the wall's own near field — the same operator as
// FarField::single_layer with kFull, entry by entry. A rigid wall never moves, so its operator
// and its LU factorisation are built at setup and every no-slip solve is a back-substitution.
#pragma once

#include <Eigen/Dense>

#include "fluid_solver/near_field.hpp"
#include "fluid_solver/surface_quadrature.hpp"
#include "geometry/quadrature/triangle_rule.hpp"

namespace capsim::fluid {

/// A (3N×3N, node-major: row 3i + r is component r at node i) with (A f)_i = −(1/8π)(S f)(x_i).
/// pts: the regular rule on every element, identity element order; nf: the wall's own
/// corrections at its nodes X (build_near_field). Rows are summed one target per thread.
Eigen::MatrixXd dense_single_layer(const SurfaceQuadrature& pts, const geo::Triangles& T, const geo::TriangleRule& rule,
                                   const geo::Points& X, const NearField& nf);

}  // namespace capsim::fluid
