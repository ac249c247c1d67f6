// The bending + transverse-shear MITC3 element of the shear–membrane–bending shell (seed
// Eq. 2.48–2.54) in closed form, for the capsule wall's Newton on the rotations (Eq. 3.19–3.22):
// energy, internal force and the rotation–rotation tangent, the same quantities as
// mitc3_bending_shear (elements/mitc3.hpp, the reference implementation) to round-off, at a
// fraction of the cost. What makes it cheap, for a flat three-node triangle
//   g_α(t) = a_α + t b_α,  a_α = x_α − x_0,  b_α = (h/2)(V_α − V_0)   (α = r, s: nodes 1, 2),
// constant over the element, and g_t = (h/2) Σ h_a V_a:
//   - the bending strain χ_αβ = (e_αβ(1) − e_αβ(−1))/h = (a_α·b_β + b_α·a_β − ½ΔG_αβ)/h
//     (ΔG the same difference of the reference metric), one value and one variation per
//     element instead of a face evaluation per Gauss point;
//   - the tied shear strains e_αt = ½(a_α·g_t − G_αt) at the four MITC3 tying points;
//   - the second variations of all these strains with respect to the rotations are diagonal
//     per node (δ²V_a = −|θ_a|² V_a, and no rotation–rotation product survives: a is
//     independent of the rotations, and b_β, g_t are linear in each director), so the
//     geometric tangent is one scalar per node; the material tangent is Eᵀ M E with E the 7
//     strain variations on the 6 rotations and M = Σ_q w_q Cᵀ D C (7×7).
#pragma once

#include <Eigen/Core>

#include "shell_solver/elements/mitc3.hpp"

namespace capsim::wall {

using Mitc3RotationMatrix = Eigen::Matrix<double, 6, 6>;

/// What the Newton on the rotations and the load need of one element.
struct Mitc3RotationResponse {
  double energy = 0.0;                                        ///< W_bs of the element
  Mitc3Vector gradient = Mitc3Vector::Zero();                 ///< ∂W_bs/∂(u, α, β), DOF 5a + k
  Mitc3RotationMatrix hessian = Mitc3RotationMatrix::Zero();  ///< ∂²W_bs/∂θ², rotation 2a + i (symmetric)
};

/// Energy and gradient of mitc3_bending_shear at `current` (plain MITC3, m.thickness equal to
/// the reference's: the caller's contract, unchecked here); with `with_hessian`, also the
/// rotation–rotation tangent (else `out.hessian` is not written).
void mitc3_rotation_response(const Mitc3BendingReference& reference, const Mitc3Geometry& current,
                             const Mitc3Material& m, bool with_hessian, Mitc3RotationResponse& out);

}  // namespace capsim::wall
