// Verify that the double layer with singularity subtraction (seed Eq. 2.68–2.70) and the
// second-kind equation of λ ≠ 1 (Eq. 2.74, solved by GMRES) reproduce exact Stokes solutions
// on the unit sphere with observed order ≥ 1.9 (s = 2, 3, 4), and that the quadrature
// reproduces the double-layer identity −(1/4π) PV∫ K·n dS at every node.
// Default discretisation: curved single layer, flat-facet double layer (bim_solver.cpp).
// Exact solutions for viscosity ratio λ (μ = 1, n = x; derivations in fluid_solver/README.md):
//   rigid translation q = −(3/2)U → v = U, rigid rotation q = −3Ω×n → v = Ω×x (any λ: rigid
//   motions are annihilated by the subtracted double layer);
//   strain load q = A·n → v = −A·x/(3+2λ)          (Lamb's solution, degree-2 harmonics);
//   clean spherical drop in v∞ = E·x, q = 0 → v = 5E·x/(3+2λ)  (the same eigenmode; the
//   initial deformation rate of a drop, Rallison 1984);
//   rigid sphere held in v∞ = E·x, q = 5E·n → v = 0.
#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "fluid_solver/double_layer.hpp"
#include "fluid_test_support.hpp"

namespace capsim::fluid::testing {
namespace {

// Interior solid angle of the polyhedral cone at node i (van Oosterom & Strackee 1983,
// summed over the fan of facets around the node, seen from the inward direction).
double interior_solid_angle(const geo::Mesh& m, const geo::NodeIncidence& inc, int i) {
  const Eigen::Vector3d x = m.X.row(i).transpose(), c = -x.normalized();
  double om = 0;
  for (int k = inc.offset[i]; k < inc.offset[i + 1]; ++k) {
    const auto [e, a] = inc.element_local[k];
    const Eigen::Vector3d u1 = (Eigen::Vector3d(m.X.row(m.T(e, (a + 1) % 3))) - x).normalized();
    const Eigen::Vector3d u2 = (Eigen::Vector3d(m.X.row(m.T(e, (a + 2) % 3))) - x).normalized();
    om += 2 * std::atan2(c.dot(u1.cross(u2)), 1 + c.dot(u1) + u1.dot(u2) + u2.dot(c));
  }
  return std::abs(om);
}

TEST(DoubleLayerIdentity, MatchesTheSolidAngleAtEveryNodeAndTendsToIdentity) {
  double dev[3], h[3];
  for (int k = 0; k < 3; ++k) {
    const geo::Mesh& m = sphere(k + 2);
    const geo::NodeIncidence inc(m.T, m.num_nodes());
    const std::vector<Eigen::Matrix3d> D = double_layer_identity(m);
    double tr_err = 0, asym = 0;
    dev[k] = 0;
    for (int i = 0; i < m.num_nodes(); ++i) {
      // trace: (3/2π)∫(r·n)/r³ dS = 3 Ω_int/(2π), exact for the polyhedron
      tr_err =
          std::max(tr_err, std::abs(D[i].trace() - 3.0 * interior_solid_angle(m, inc, i) / (2 * std::numbers::pi)));
      asym = std::max(asym, (D[i] - D[i].transpose()).cwiseAbs().maxCoeff());
      dev[k] = std::max(dev[k], (D[i] - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
    }
    h[k] = mean_edge(m);
    std::printf("identity s=%d: max|tr D − 3Ω/2π| %.2e, max|D − I| %.3e\n", k + 2, tr_err, dev[k]);
    EXPECT_LT(tr_err, 1e-5);
    EXPECT_LT(asym, 1e-14);
  }
  // At a vertex of flat facets the interior solid angle is 2π(1 − O(h)), so D − I = O(h):
  // first order, unlike the smooth surface's exact identity (which the subtraction enforces).
  EXPECT_GT(order(dev[0], dev[1], h[0], h[1]), 0.9);
  EXPECT_GT(order(dev[1], dev[2], h[1], h[2]), 0.9);
}

struct Case {
  const char* name;
  double target_s4;
  std::function<geo::Points(const geo::Mesh&)> load;
  std::function<geo::Points(const geo::Mesh&)> exact;
  physics::BackgroundFlow flow;
};

void run_study(const Case& c, double lambda) {
  double h[3], e[3];
  BimOptions o;
  o.viscosity_ratio = lambda;
  for (int k = 0; k < 3; ++k) {
    const geo::Mesh& m = sphere(k + 2);
    const BimResult r = solve(m, c.flow, c.load(m), o);
    ASSERT_EQ(r.status, BimStatus::kOk) << r.message;
    const geo::Points ref = c.exact(m);
    h[k] = mean_edge(m);
    e[k] = ref.cwiseAbs().maxCoeff() > 0 ? max_rel_error(r.velocity, ref) : r.velocity.rowwise().norm().maxCoeff();
    if (k == 2) std::printf("  (s=4: %d GMRES iterations, residual %.1e)\n", r.iterations, r.residual);
  }
  const double r1 = order(e[0], e[1], h[0], h[1]), r2 = order(e[1], e[2], h[1], h[2]);
  std::printf("λ=%-4g %-12s s=2 %.3e  s=3 %.3e  s=4 %.3e  orders %.2f %.2f\n", lambda, c.name, e[0], e[1], e[2], r1,
              r2);
  EXPECT_GT(r1, 1.9) << c.name << " λ=" << lambda;
  EXPECT_GT(r2, 1.9) << c.name << " λ=" << lambda;
  EXPECT_LT(e[2], c.target_s4) << c.name << " λ=" << lambda;
}

physics::BackgroundFlow hyperbolic() {
  physics::BackgroundFlow f;
  f.kind = physics::FlowKind::kHyperbolic;
  return f;
}

class ViscosityRatio : public ::testing::TestWithParam<double> {};

TEST_P(ViscosityRatio, RigidTranslationAndRotation) {
  const double lambda = GetParam();
  const Eigen::Vector3d U(0.3, -0.5, 0.8), W(0.2, 0.7, -0.4);
  run_study({"translation", 1e-5,
             [&](const geo::Mesh& m) {
               geo::Points q(m.num_nodes(), 3);
               q.rowwise() = (-1.5 * U).transpose();
               return q;
             },
             [&](const geo::Mesh& m) {
               geo::Points v(m.num_nodes(), 3);
               v.rowwise() = U.transpose();
               return v;
             },
             quiescent()},
            lambda);
  run_study({"rotation", 1e-3, [&](const geo::Mesh& m) { return cross(-3.0 * W, normals(m.X)); },
             [&](const geo::Mesh& m) { return cross(W, m.X); }, quiescent()},
            lambda);
}

TEST_P(ViscosityRatio, StrainLoadAndCleanDropInHyperbolicFlow) {
  const double lambda = GetParam();
  const Eigen::Matrix3d A = strain_matrix(), E = hyperbolic().linear_part();
  run_study({"strain load", 2e-3, [&](const geo::Mesh& m) { return apply(A, normals(m.X)); },
             [&](const geo::Mesh& m) { return apply(-A / (3 + 2 * lambda), m.X); }, quiescent()},
            lambda);
  run_study({"clean drop", 1.5e-3, [&](const geo::Mesh& m) { return geo::Points(geo::Points::Zero(m.num_nodes(), 3)); },
             [&](const geo::Mesh& m) { return apply(5.0 * E / (3 + 2 * lambda), m.X); }, hyperbolic()},
            lambda);
  run_study({"held sphere", 2e-3, [&](const geo::Mesh& m) { return apply(5.0 * E, normals(m.X)); },
             [&](const geo::Mesh& m) { return geo::Points(geo::Points::Zero(m.num_nodes(), 3)); }, hyperbolic()},
            lambda);
}

INSTANTIATE_TEST_SUITE_P(Fluid, ViscosityRatio, ::testing::Values(0.2, 5.0));

}  // namespace
}  // namespace capsim::fluid::testing
