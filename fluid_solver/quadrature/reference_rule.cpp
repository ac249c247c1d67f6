// Reference-measure triangle rules (see reference_rule.hpp).
#include "fluid_solver/quadrature/reference_rule.hpp"

#include <cmath>

#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid {

ReferenceRule reference_dunavant(int degree) {
  const geo::TriangleRule& r = geo::dunavant(degree);
  ReferenceRule out;
  for (int k = 0; k < r.size(); ++k) out.add(r.xi[k], r.eta[k], 0.5 * r.w[k]);
  return out;
}

void append_mapped(const ReferenceRule& base, const double p0[2], const double p1[2], const double p2[2],
                   ReferenceRule& out) {
  const double ax = p1[0] - p0[0], ay = p1[1] - p0[1];
  const double bx = p2[0] - p0[0], by = p2[1] - p0[1];
  const double det = std::abs(ax * by - ay * bx);  // = 2 · sub-triangle area / (2 · 1/2)
  for (int k = 0; k < base.size(); ++k) {
    const double s = base.xi[k], t = base.eta[k];
    out.add(p0[0] + s * ax + t * bx, p0[1] + s * ay + t * by, base.W[k] * det);
  }
}

}  // namespace capsim::fluid
