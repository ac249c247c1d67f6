// One step of x' = λx from x = 1 with W = λ/r (z = hλ) in the W-form of WTableau
// (w_method.hpp: (I − γhW) k_i = h v(x + Σ α_ij k_j) + hW Σ γ_ij k_j, x_1 = x + Σ b_i k_i), written
// out for a scalar independently of advance_rosw's transformed form:
// (1 − γ_ii z/r) k_i = z (1 + Σ_{j<i} α_ij k_j) + (z/r) Σ_{j<i} γ_ij k_j. The tests of the W-methods
// derive their expected stability factors from it.
#pragma once

#include "orchestrator/stepping/w_method.hpp"

namespace capsim::test {

inline double w_form_factor(const orch::WTableau& t, double z, double r) {
  double k[4] = {}, x1 = 1.0;
  for (int i = 0; i < t.stages; ++i) {
    double xi = 1.0, gk = 0.0;
    for (int j = 0; j < i; ++j) xi += t.alpha[i][j] * k[j], gk += t.Gamma[i][j] * k[j];
    k[i] = (z * xi + (z / r) * gk) / (1.0 - t.Gamma[i][i] * z / r);
    x1 += t.b[i] * k[i];
  }
  return x1;
}

}  // namespace capsim::test
