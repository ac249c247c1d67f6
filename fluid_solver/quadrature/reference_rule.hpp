// Quadrature points on the reference triangle {ξ, η ≥ 0, ξ + η ≤ 1} with weights W in the
// reference measure dξ dη (Σ W = 1/2 for the whole triangle; NOT the mean convention of
// geo::TriangleRule). A physical integral is ∫_e f dS ≈ Σ W_k jac(ξ_k, η_k) f(y(ξ_k, η_k)).
#pragma once

#include <vector>

namespace capsim::fluid {

struct ReferenceRule {
  std::vector<double> xi, eta, W;
  int size() const { return static_cast<int>(W.size()); }
  void clear() { xi.clear(), eta.clear(), W.clear(); }
  void add(double a, double b, double w) { xi.push_back(a), eta.push_back(b), W.push_back(w); }
};

/// The Dunavant rule of `degree` as a ReferenceRule (weights halved).
ReferenceRule reference_dunavant(int degree);

/// Append the Dunavant rule `base` (a ReferenceRule of the whole triangle) mapped onto the
/// reference sub-triangle with corners p0, p1, p2 (reference coordinates).
void append_mapped(const ReferenceRule& base, const double p0[2], const double p1[2], const double p2[2],
                   ReferenceRule& out);

}  // namespace capsim::fluid
