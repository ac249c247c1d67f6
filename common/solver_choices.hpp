// The values of the solver choices that cross the wire, as the kernels take them: one enum per
// choice, below both the kernels (which use them in their options) and the protocol (whose
// tables, protocol/choices.hpp, bind each value to its scene spelling and its capsim.v1 value).
// The one mapping of a choice is its table: a service reads a request's value back with
// table.from_wire, the orchestrator sends table.wire; there is no switch beside it. No I/O,
// no Protobuf: every layer may include it.
#pragma once

namespace capsim::choices {

// ---- fluid kernel (fluid::BimOptions) ----

/// The iteration of the second-kind equation for λ ≠ 1: restarted GMRES or the seed's
/// relaxation (Eq. 3.23-3.25).
enum class IterativeMethod { kGmres, kRelaxation };
/// kTree: kAdaptive near the targets, a treecode (fluid_solver/tree_quadrature.hpp) for far
/// clusters in the single layer; kAdaptive switches to it at BimOptions::tree_min_nodes nodes.
enum class QuadratureMode { kFull, kAdaptive, kTree };
/// Integration surface of a P1 wall: the flat facets, or curved P2 triangles through the nodes
/// and normal-lifted mid-edge points (geometry/curved_geometry.hpp). P2 walls are always curved.
enum class WallGeometry { kFlat, kCurved };

// ---- wall kernel (wall::MembraneLaw) ----

/// The membrane's constitutive law (seed Eq. 2.15-2.17).
enum class Law { kNeoHookean, kSkalak, kHooke };
/// What the membrane does where the law would carry compression (docs/validation.md, "Membranes
/// under compression"): kNone keeps w_s everywhere; kTensionField replaces it by Pipkin's relaxed
/// energy (shell_solver/elements/membrane_point.hpp), taut / wrinkled / slack by the principal
/// stretches.
enum class Wrinkling { kNone, kTensionField };
/// The mass matrix M of the load solve M q = ∂W/∂x (wall::MembraneOptions): the consistent one
/// of the current surface (seed Eq. 3.7, P1 and P2), or a diagonal (P1 only): its row sums
/// (A_e/3 per vertex) or the mixed Voronoi areas (shell_solver/mass_matrix.hpp).
enum class MassMatrix { kConsistent, kRowSum, kVoronoi };

}  // namespace capsim::choices
