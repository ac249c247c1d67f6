#include "geometry/quadrature/dunavant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace capsim::geo {
namespace {

// Orbits of the symmetric rules, given as barycentric triples (a, b, c) and one weight as
// Dunavant tabulates it (the mean convention, Σ = 1), stored halved (triangle_rule.hpp: Σ w = 1/2).
void add_orbit(TriangleRule& r, double a, double b, double c, double mean_weight) {
  const double w = 0.5 * mean_weight;
  // All distinct permutations of (a, b, c); only ξ = second, η = third coordinate are stored.
  const double p[6][3] = {{a, b, c}, {a, c, b}, {b, a, c}, {b, c, a}, {c, a, b}, {c, b, a}};
  for (int i = 0; i < 6; ++i) {
    bool seen = false;
    for (int k = 0; k < r.size(); ++k)
      if (std::abs(r.xi[k] - p[i][1]) < 1e-15 && std::abs(r.eta[k] - p[i][2]) < 1e-15 && r.w[k] == w) seen = true;
    if (seen) continue;
    r.xi.push_back(p[i][1]);
    r.eta.push_back(p[i][2]);
    r.w.push_back(w);
  }
}

TriangleRule make(int degree) {
  TriangleRule r;
  r.degree = degree;
  switch (degree) {
    case 1:
      add_orbit(r, 1.0 / 3, 1.0 / 3, 1.0 / 3, 1.0);
      break;
    case 2:
      add_orbit(r, 2.0 / 3, 1.0 / 6, 1.0 / 6, 1.0 / 3);
      break;
    case 4:
      add_orbit(r, 0.108103018168070, 0.445948490915965, 0.445948490915965, 0.223381589678011);
      add_orbit(r, 0.816847572980459, 0.091576213509771, 0.091576213509771, 0.109951743655322);
      break;
    case 5:
      add_orbit(r, 1.0 / 3, 1.0 / 3, 1.0 / 3, 0.225);
      add_orbit(r, 0.059715871789770, 0.470142064105115, 0.470142064105115, 0.132394152788506);
      add_orbit(r, 0.797426985353087, 0.101286507323456, 0.101286507323456, 0.125939180544827);
      break;
    case 6:
      add_orbit(r, 0.501426509658179, 0.249286745170910, 0.249286745170910, 0.116786275726379);
      add_orbit(r, 0.873821971016996, 0.063089014491502, 0.063089014491502, 0.050844906370207);
      add_orbit(r, 0.053145049844817, 0.310352451033784, 0.636502499121399, 0.082851075618374);
      break;
    default:
      throw std::invalid_argument("dunavant: no rule of degree " + std::to_string(degree) +
                                  " (available: 1, 2, 4, 5, 6)");
  }
  return r;
}

}  // namespace

const TriangleRule& dunavant(int degree) {
  static const TriangleRule r1 = make(1), r2 = make(2), r4 = make(4), r5 = make(5), r6 = make(6);
  switch (degree) {
    case 1:
      return r1;
    case 2:
      return r2;
    case 4:
      return r4;
    case 5:
      return r5;
    case 6:
      return r6;
    default:
      throw std::invalid_argument("dunavant: no rule of degree " + std::to_string(degree) +
                                  " (available: 1, 2, 4, 5, 6)");
  }
}

}  // namespace capsim::geo
