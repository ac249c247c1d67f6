// The far field of the layer potentials at the collocation nodes: the regular rule on every
// element (seed Eq. 2.64 for the single layer, Eq. 2.70 for the double layer), to which the
// near field's singular and nearly singular corrections (near_field.hpp) are added. One of
// three rules, chosen once when the solver is built (BimOptions::quadrature):
//   kFull      the seed's 12-point rule on every element (surface_quadrature.hpp),
//   kAdaptive  12/6/3 points per element by distance (adaptive_quadrature.hpp),
//   kTree      kAdaptive near the targets, cluster proxies far from them (tree_quadrature.hpp;
//              its double layer keeps the adaptive rule).
// Each evaluation: update(surfaces) with the new positions, then single_layer(q) once and, for
// λ ≠ 1, double_layer(v) once per iteration.
#pragma once

#include <memory>

#include "fluid_solver/bim_solver.hpp"
#include "fluid_solver/element_map.hpp"
#include "fluid_solver/near_field.hpp"
#include "geometry/mesh.hpp"

namespace capsim::fluid {

/// The surfaces of one evaluation (the Discretizations refer to positions that must live
/// until the next update()).
struct LayerSurfaces {
  Discretization single;     ///< the single layer's (the lifted P2 surface of a curved P1 wall)
  Discretization dl;         ///< the double layer's: its flat facets when `separate` (bim_solver.cpp says why)
  const geo::Points& X;      ///< the targets: the collocation nodes
  const NearField& near;     ///< corrections of the single layer (and of the double layer unless separate)
  const NearField& near_dl;  ///< corrections of the double layer: `near` itself unless separate
  bool double_layer;         ///< λ ≠ 1: double_layer() will be applied
  bool separate;             ///< λ ≠ 1 on a surface of its own (dl, near_dl), with a quadrature of its own
};

class FarField {
 public:
  virtual ~FarField() = default;
  /// New positions of the same wall; must precede single_layer() and double_layer().
  virtual void update(const LayerSurfaces& s) = 0;
  /// (S q)_i = ∫ J(y − x_i)·q dS at every node (far sums plus the corrections). q: #nodes×3.
  virtual geo::Points single_layer(const geo::Points& q) = 0;
  /// (S q)(x_t) = ∫ J(y − x_t)·q dS at points `targets` off this surface (another surface's
  /// nodes), with `near` their corrections (build_near_field_at on the surface of the last
  /// update). The kTree rule sums these with its adaptive rule, without the proxies (its
  /// target tree is built for the own nodes). q: #nodes×3.
  virtual geo::Points single_layer_at(const geo::Points& targets, const NearField& near, const geo::Points& q) = 0;
  /// (D v)_i = PV ∫ (v(y) − v(x_i))·K(y − x_i)·n dS at every node. v: #nodes×3.
  virtual geo::Points double_layer(const geo::Points& v) = 0;
};

/// The near-field settings of `options` (subdivision, Duffy points); both layers, all surfaces.
NearFieldOptions near_field_options(const QuadratureOptions& options);

/// The rule `options.quadrature` names (as resolved: QuadratureOptions::resolved),
/// set up for the topology and reference positions of `reference` (P1 vertices or P2 nodes).
std::unique_ptr<FarField> make_far_field(const QuadratureOptions& options, const geo::Mesh& reference);

}  // namespace capsim::fluid
