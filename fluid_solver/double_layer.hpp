// Double-layer potential at the collocation nodes with singularity subtraction (Eq. 2.70):
//   (D v)_i = PV ∫_S (v(y) − v(x_i))·K(y − x_i)·n(y) dS,   K(r) = −6 r⊗r⊗r/r⁵,
// and the identity −(1/4π) PV ∫ K·n dS = I (Eq. 2.69) evaluated by the same quadrature.
// n is the OUTWARD normal; the equation of the wall velocity is v = b + (1−λ)/(8π) D v.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fluid_solver/adaptive_quadrature.hpp"
#include "fluid_solver/near_field.hpp"
#include "fluid_solver/surface_quadrature.hpp"
#include "geometry/mesh.hpp"

namespace capsim::fluid {

/// D v at every node. X: #nodes×3 targets (the mesh nodes), v: #nodes×3. `sq` gets v loaded;
/// `nf` must hold the stresslet blocks. subtract = false drops the −v(x_i) term (then the
/// integral is the plain PV integral of v·K·n).
geo::Points apply_double_layer(SurfaceQuadrature& sq, const NearField& nf, const geo::Points& X, const geo::Points& v,
                               bool subtract = true);

/// The same with the distance-adaptive regular rule (adaptive_quadrature.hpp).
geo::Points apply_double_layer(AdaptiveQuadrature& aq, const NearField& nf, const geo::Points& X, const geo::Points& v,
                               bool subtract = true);

/// −(1/4π) PV ∫ K(y − x_i)·n dS at every node i of `mesh` (3×3 each), with the solver's
/// quadrature (NearFieldOptions defaults). On a smooth closed surface this is I (Eq. 2.69); on
/// flat facets it is (3/2π)∫ n⊗n dΩ over the interior solid angle at the vertex.
std::vector<Eigen::Matrix3d> double_layer_identity(const geo::Mesh& mesh, const NearFieldOptions& options = {});

}  // namespace capsim::fluid
