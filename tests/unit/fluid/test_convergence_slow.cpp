// Verify that the observed order stays ≥ 1.9 on the finer icosphere s = 5 (10 242 nodes) for
// the exact solutions of test_single_layer and test_double_layer (λ = 1 and λ = 5), for the
// default (curved single layer, full 12-point rule) and the adaptive quadrature. Label `slow`.
#include <gtest/gtest.h>

#include <cstdio>

#include "fluid_test_support.hpp"

namespace capsim::fluid::testing {
namespace {

void check(const char* name, double lambda, QuadratureMode mode,
           const std::function<geo::Points(const geo::Mesh&)>& load,
           const std::function<geo::Points(const geo::Mesh&)>& exact) {
  double e[2], h[2];
  for (int k = 0; k < 2; ++k) {
    const geo::Mesh& m = sphere(4 + k);
    BimOptions o;
    o.viscosity_ratio = lambda;
    o.quadrature = mode;
    const BimResult r = solve(m, quiescent(), load(m), o);
    ASSERT_EQ(r.status, BimStatus::kOk) << r.message;
    e[k] = max_rel_error(r.velocity, exact(m));
    h[k] = mean_edge(m);
  }
  const double rate = order(e[0], e[1], h[0], h[1]);
  std::printf("%-10s λ=%g %s: s=4 %.3e  s=5 %.3e  order %.2f\n", name, lambda,
              mode == QuadratureMode::kFull ? "full" : "adaptive", e[0], e[1], rate);
  EXPECT_GT(rate, 1.9);
}

TEST(ConvergenceSlow, RotationAndStrainToS5) {
  const Eigen::Vector3d W(0.2, 0.7, -0.4);
  const Eigen::Matrix3d A = strain_matrix();
  for (QuadratureMode mode : {QuadratureMode::kFull, QuadratureMode::kAdaptive}) {
    check(
        "rotation", 1.0, mode, [&](const geo::Mesh& m) { return cross(-3.0 * W, normals(m.X)); },
        [&](const geo::Mesh& m) { return cross(W, m.X); });
    for (double lambda : {1.0, 5.0})
      check(
          "strain", lambda, mode, [&](const geo::Mesh& m) { return apply(A, normals(m.X)); },
          [&](const geo::Mesh& m) { return apply(-A / (3 + 2 * lambda), m.X); });
  }
}

}  // namespace
}  // namespace capsim::fluid::testing
