#include "geometry/quadrature/triangle_rule.hpp"

#include <cmath>

namespace capsim::geo {

void append_mapped(const TriangleRule& base, const double p0[2], const double p1[2], const double p2[2],
                   TriangleRule& out) {
  const double ax = p1[0] - p0[0], ay = p1[1] - p0[1];
  const double bx = p2[0] - p0[0], by = p2[1] - p0[1];
  const double det = std::abs(ax * by - ay * bx);  // = sub-triangle area / (reference area 1/2)
  for (int k = 0; k < base.size(); ++k) {
    const double s = base.xi[k], t = base.eta[k];
    out.add(p0[0] + s * ax + t * bx, p0[1] + s * ay + t * by, base.w[k] * det);
  }
}

}  // namespace capsim::geo
