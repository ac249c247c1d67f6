// Quadrature rules on the reference triangle {(ξ, η): ξ, η ≥ 0, ξ + η ≤ 1}, the one rule type of
// the tree (the Dunavant rules, the fluid's Duffy and subdivided rules, the wall's elements).
// Convention: weights in the reference measure dξ dη, Σ w = 1/2 (the reference triangle's
// area), so that a physical integral is ∫_e f dS ≈ Σ w_k jac(ξ_k, η_k) f(y(ξ_k, η_k)) with jac
// = |∂y/∂ξ × ∂y/∂η| (2 A_e on a flat element). Chosen over the mean convention (Σ w = 1)
// because every caller multiplied the mean weights by 1/2 first: the halving now happens once,
// where the Dunavant table is read (dunavant.cpp), and the products are bit for bit the same
// (a factor 1/2 is exact in binary floating point).
#pragma once

#include <vector>

namespace capsim::geo {

struct TriangleRule {
  int degree = 0;           ///< polynomials of total degree ≤ degree are integrated exactly (0: not stated)
  std::vector<double> xi;   ///< first barycentric coordinate ξ (shape function N1 = ξ)
  std::vector<double> eta;  ///< second barycentric coordinate η (N2 = η, N0 = 1 − ξ − η)
  std::vector<double> w;    ///< weights in dξ dη, Σ w = 1/2 over the whole triangle
  int size() const { return static_cast<int>(w.size()); }
  void clear() { xi.clear(), eta.clear(), w.clear(); }
  void add(double a, double b, double weight) { xi.push_back(a), eta.push_back(b), w.push_back(weight); }
};

/// Append the rule `base` (of the whole reference triangle) mapped onto the reference
/// sub-triangle with corners p0, p1, p2 (reference coordinates); the weights scale with its area.
void append_mapped(const TriangleRule& base, const double p0[2], const double p1[2], const double p2[2],
                   TriangleRule& out);

}  // namespace capsim::geo
