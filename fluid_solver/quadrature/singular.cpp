// Duffy rules for singular elements (see singular.hpp).
#include "fluid_solver/quadrature/singular.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "geometry/quadrature/gauss_legendre.hpp"

namespace capsim::fluid {
namespace {

// Gauss–Legendre rules of 1..64 points, built once (thread-safe static initialisation).
const geo::LineRule& gauss(int n) {
  static const std::vector<geo::LineRule> rules = [] {
    std::vector<geo::LineRule> r(65);
    for (int k = 1; k <= 64; ++k) r[k] = geo::gauss_legendre(k);
    return r;
  }();
  return n >= 1 && n <= 64 ? rules[n] : (throw std::invalid_argument("duffy_rule: 1..64 points"), rules[1]);
}

}  // namespace

geo::TriangleRule duffy_rule(double s_xi, double s_eta, int n_radial, int n_angular, const Eigen::Vector3d& c0,
                             const Eigen::Vector3d& c1, const Eigen::Vector3d& c2) {
  geo::TriangleRule out;
  append_duffy_rule(s_xi, s_eta, n_radial, n_angular, c0, c1, c2, out);
  return out;
}

void append_duffy_rule(double s_xi, double s_eta, int n_radial, int n_angular, const Eigen::Vector3d& c0,
                       const Eigen::Vector3d& c1, const Eigen::Vector3d& c2, geo::TriangleRule& out) {
  const geo::LineRule& gu = gauss(n_radial);
  const geo::LineRule& gt = gauss(n_angular);
  const double corner[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  auto phys = [&](double xi, double eta) -> Eigen::Vector3d { return c0 + xi * (c1 - c0) + eta * (c2 - c0); };
  const Eigen::Vector3d S = phys(s_xi, s_eta);
  for (int k = 0; k < 3; ++k) {
    const double* p = corner[k];
    const double* q = corner[(k + 1) % 3];
    const double ax = p[0] - s_xi, ay = p[1] - s_eta;
    const double ex = q[0] - p[0], ey = q[1] - p[1];
    const double two_area = std::abs(ax * ey - ay * ex);
    if (two_area < 1e-14) continue;
    // Far edge P→Q in physical space: w ∈ [0, 1] ↦ P + w E; foot of S at w0, height h.
    const Eigen::Vector3d P = phys(p[0], p[1]), E = phys(q[0], q[1]) - P;
    const double L2 = E.squaredNorm(), L = std::sqrt(L2);
    const double w0 = -(P - S).dot(E) / L2;
    const double h = ((P - S) + w0 * E).norm();
    if (!(h > 1e-12 * L)) continue;
    const double t1 = std::asinh(-w0 * L / h), t2 = std::asinh((1.0 - w0) * L / h);
    const int nr = gu.size(), na = gt.size();
    const std::size_t base = out.xi.size();
    for (auto* v : {&out.xi, &out.eta, &out.w}) v->resize(base + std::size_t(nr) * na);
    double* oxi = out.xi.data() + base;
    double* oeta = out.eta.data() + base;
    double* oW = out.w.data() + base;
    for (int j = 0; j < na; ++j) {
      const double t = t1 + (t2 - t1) * gt.x[j];
      // sinh and cosh from one exponential (|t| ≤ asinh(L/h): no overflow; the absolute
      // error of sinh near t = 0 is ~1e-16, i.e. a shift of the point by 1e-16 (h/L)).
      const double et = std::exp(t), eti = 1.0 / et;
      const double w = w0 + (h / L) * (0.5 * (et - eti));
      const double dw = (h / L) * (0.5 * (et + eti)) * (t2 - t1) * gt.w[j];
      for (int i = 0; i < nr; ++i) {
        const double u = gu.x[i];
        oxi[j * nr + i] = s_xi + u * (ax + w * ex);
        oeta[j * nr + i] = s_eta + u * (ay + w * ey);
        oW[j * nr + i] = gu.w[i] * dw * two_area * u;
      }
    }
  }
}

geo::TriangleRule duffy_rule(double s_xi, double s_eta, int n_radial, int n_angular) {
  const geo::LineRule& gu = gauss(n_radial);
  const geo::LineRule& gw = gauss(n_angular);
  const double corner[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  geo::TriangleRule out;
  for (int k = 0; k < 3; ++k) {
    const double* p = corner[k];
    const double* q = corner[(k + 1) % 3];
    const double ax = p[0] - s_xi, ay = p[1] - s_eta;
    const double ex = q[0] - p[0], ey = q[1] - p[1];
    const double two_area = std::abs(ax * ey - ay * ex);  // |(p−s) × (q−p)| = 2 A_k
    if (two_area < 1e-14) continue;
    for (int i = 0; i < gu.size(); ++i) {
      const double u = gu.x[i];
      for (int j = 0; j < gw.size(); ++j) {
        const double w = gw.x[j];
        out.add(s_xi + u * (ax + w * ex), s_eta + u * (ay + w * ey), gu.w[i] * gw.w[j] * two_area * u);
      }
    }
  }
  return out;
}

}  // namespace capsim::fluid
