// Weighted kernel entries at the points of the singular and nearly singular corrections
// (near_field.cpp), all points of one target in one vectorised pass. For point p with
// r_p = y_p − x (x the target), a_p = ∂y/∂ξ × ∂y/∂η (normal times area density) and reference
// weight W_p (signed: the regular rule enters with −W):
//   single layer  J_p = W_p |a_p| (I/r + r⊗r/r³)            (Stokeslet × 8π, seed Eq. 2.64)
//   double layer  K_p = −6 W_p (r·a_p) r⊗r / r⁵              (stresslet contracted with n dS)
// Both symmetric, stored as (xx, yy, zz, xy, yz, xz) in j[0..5], k[0..5]. 1/r as in the batch
// sums (hardware estimate + two Newton steps, ~1e-16 relative); |a| by an exact square root.
#pragma once

#include <cstddef>

namespace capsim::fluid {

/// Entries for points [0, n), n a multiple of kBatchPad (stokeslet_batch.hpp); padding points
/// need r ≠ 0 and W = 0. j (k) null: the single (double) layer entries are not computed.
void correction_entries(std::ptrdiff_t n, const double* rx, const double* ry, const double* rz, const double* ax,
                        const double* ay, const double* az, const double* W, double* const* j, double* const* k);

}  // namespace capsim::fluid
