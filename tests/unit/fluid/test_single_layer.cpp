// Verify that the λ = 1 boundary integral velocity (single layer only, seed Eq. 2.74 with
// λ = 1) reproduces the exact Stokes solutions of a unit sphere on icosphere meshes s = 2, 3, 4
// with observed order ≥ 1.9 in the mean edge length h, and the s = 4 error targets of fluid_solver/README.md.
// Exact solutions (μ = 1, unit sphere, n = x, q = load of the fluids on the wall):
//   translation  q = −(3/2) U        → v = U          (Stokes drag 6πU; Pozrikidis 1992 §2)
//   rotation     q = −3 Ω×n          → v = Ω×x        (torque 8πΩ)
//   strain       q = A·n, A = Aᵀ, tr A = 0 → v = −A·x/(3+2λ)  (Lamb's solution, degree 2;
//                derivation in fluid_solver/README.md; −A·x/5 at λ = 1)
//   held sphere  v∞ = E·x (planar hyperbolic), q = 5 E·n → v = 0  (rigid sphere in strain)
//   pressure     q = p n              → v = 0          (∫ J·n dS = 0 on a closed surface)
// Two integration surfaces: curved (the default: P2 triangles through the nodes and
// normal-lifted mid-edge points) and flat facets (the seed's scheme). The errors are those of
// the geometry and of the P1 interpolation of q (quadrature errors are below 1e-6, see
// test_kernels and the identity test). The s = 4 targets apply to the default.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "fluid_solver/surface_quadrature.hpp"
#include "fluid_test_support.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid::testing {
namespace {

struct Study {
  double h[3], e[3];
};

class Geometry : public ::testing::TestWithParam<WallGeometry> {
 protected:
  bool curved() const { return GetParam() == WallGeometry::kCurved; }
  BimResult run(const geo::Mesh& m, const physics::BackgroundFlow& f, const geo::Points& q) const {
    BimOptions o;
    o.geometry = GetParam();
    return solve(m, f, q, o);
  }
};

template <class Case>
Study study(Case&& run) {
  Study st{};
  for (int k = 0; k < 3; ++k) {
    const geo::Mesh& m = sphere(k + 2);
    st.h[k] = mean_edge(m);
    st.e[k] = run(m);
  }
  return st;
}

void expect_order(const char* name, const Study& st, double target_s4) {
  const double r1 = order(st.e[0], st.e[1], st.h[0], st.h[1]);
  const double r2 = order(st.e[1], st.e[2], st.h[1], st.h[2]);
  const bool curved = ::testing::UnitTest::GetInstance()->current_test_info()->value_param() ==
                      ::testing::PrintToString(WallGeometry::kCurved);
  std::printf("%-7s %-12s s=2 %.3e  s=3 %.3e  s=4 %.3e  orders %.2f %.2f\n", curved ? "curved" : "flat", name, st.e[0],
              st.e[1], st.e[2], r1, r2);
  EXPECT_GT(r1, 1.9) << name;
  EXPECT_GT(r2, 1.9) << name;
  EXPECT_LT(st.e[2], target_s4) << name;
}

TEST_P(Geometry, TranslatingSphere) {
  const Eigen::Vector3d U(0.3, -0.5, 0.8);
  const Study st = study([&](const geo::Mesh& m) {
    geo::Points q(m.num_nodes(), 3), ref(m.num_nodes(), 3);
    q.rowwise() = (-1.5 * U).transpose();
    ref.rowwise() = U.transpose();
    return max_rel_error(run(m, quiescent(), q).velocity, ref);
  });
  // Flat facets lie inside the sphere: v ≈ (1 − c h²) U with c ≈ 0.19. Curved: O(h⁴).
  expect_order("translation", st, curved() ? 1e-5 : 1.2e-3);
}

TEST_P(Geometry, RotatingSphere) {
  const Eigen::Vector3d W(0.2, 0.7, -0.4);
  const Study st = study([&](const geo::Mesh& m) {
    return max_rel_error(run(m, quiescent(), cross(-3.0 * W, normals(m.X))).velocity, cross(W, m.X));
  });
  expect_order("rotation", st, curved() ? 1e-3 : 1.8e-3);
}

TEST_P(Geometry, StrainMode) {
  const Eigen::Matrix3d A = strain_matrix();
  const Study st = study([&](const geo::Mesh& m) {
    return max_rel_error(run(m, quiescent(), apply(A, normals(m.X))).velocity, apply(-A / 5.0, m.X));
  });
  expect_order("strain", st, curved() ? 2e-3 : 2.5e-3);
}

TEST_P(Geometry, SphereHeldInPlanarHyperbolicFlow) {
  physics::BackgroundFlow hyp;
  hyp.kind = physics::FlowKind::kHyperbolic;
  const Eigen::Matrix3d E = hyp.linear_part();  // v∞ = (x, −y, 0): E = diag(1, −1, 0)
  const Study st = study([&](const geo::Mesh& m) {
    // error relative to the scale of v∞ on the sphere (max |E·x| = 1)
    return run(m, hyp, apply(5.0 * E, normals(m.X))).velocity.rowwise().norm().maxCoeff();
  });
  expect_order("held sphere", st, curved() ? 2e-3 : 2.5e-3);
}

TEST_P(Geometry, UniformPressureGivesNoMotion) {
  const Study st = study([&](const geo::Mesh& m) {
    const geo::Points q = 2.0 * normals(m.X);  // p = 2; error relative to |q|·(2/3) scale
    return run(m, quiescent(), q).velocity.rowwise().norm().maxCoeff() / 2.0;
  });
  expect_order("pressure", st, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Fluid, Geometry, ::testing::Values(WallGeometry::kCurved, WallGeometry::kFlat),
                         [](const auto& info) { return info.param == WallGeometry::kCurved ? "curved" : "flat"; });

TEST(SingleLayer, BackgroundFlowIsAddedUnchangedWithoutLoad) {
  const geo::Mesh& m = sphere(2);
  for (physics::FlowKind k : {physics::FlowKind::kShear, physics::FlowKind::kHyperbolic, physics::FlowKind::kQuiescent,
                              physics::FlowKind::kLinear, physics::FlowKind::kPoiseuille}) {
    physics::BackgroundFlow f;
    f.kind = k;
    f.gradient << 0.1, 0.5, 0.0, -0.2, 0.3, 0.1, 0.0, 0.4, -0.4;  // traceless, kLinear only
    const BimResult r = solve(m, f, geo::Points::Zero(m.num_nodes(), 3));
    ASSERT_EQ(r.status, BimStatus::kOk);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_LT((r.velocity - f.velocity(m.X)).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(SingleLayer, LinearInTheLoadAndTranslationInvariant) {
  const geo::Mesh& m = sphere(2);
  const geo::Points q1 = apply(strain_matrix(), normals(m.X));
  geo::Points q2(m.num_nodes(), 3);
  q2.rowwise() = Eigen::RowVector3d(0.1, 0.2, -0.3);
  const geo::Points v1 = solve(m, quiescent(), q1).velocity;
  const geo::Points v2 = solve(m, quiescent(), q2).velocity;
  const geo::Points v12 = solve(m, quiescent(), 2.0 * q1 - q2).velocity;
  EXPECT_LT((v12 - (2.0 * v1 - v2)).cwiseAbs().maxCoeff(), 1e-13);
  geo::Mesh shifted = m;
  shifted.X.rowwise() += Eigen::RowVector3d(5.0, -3.0, 2.0);
  BoundaryIntegralSolver s(shifted, quiescent(), {});
  const geo::Points vs = s.evaluate(0.0, shifted.X, q1).velocity;
  EXPECT_LT((vs - v1).cwiseAbs().maxCoeff(), 1e-12);
}

// P2 walls (curved six-node triangles, all nodes collocated, seed Eq. 3.4): the same element
// layer and kernels, observed order ≈ 4 on the exact solutions (s = 1, 2, 3; s = 3 has 2562
// nodes like P1 s = 4).
TEST(SingleLayer, P2WallsConvergeAtFourthOrder) {
  const Eigen::Vector3d W(0.2, 0.7, -0.4);
  const Eigen::Matrix3d A = strain_matrix();
  for (double lambda : {1.0, 5.0}) {
    double e[3], h[3];
    for (int k = 0; k < 3; ++k) {
      const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, k + 1, 2);
      const geo::Points n = normals(m.X);
      BimOptions o;
      o.viscosity_ratio = lambda;
      const BimResult r = solve(m, quiescent(), apply(A, n) + cross(-3.0 * W, n), o);
      ASSERT_EQ(r.status, BimStatus::kOk) << r.message;
      e[k] = max_rel_error(r.velocity, apply(-A / (3 + 2 * lambda), m.X) + cross(W, m.X));
      geo::Mesh p1 = m;  // h of the vertex mesh
      p1.order = 1;
      p1.T = m.T.leftCols(3);
      h[k] = mean_edge(p1);
    }
    const double r1 = order(e[0], e[1], h[0], h[1]), r2 = order(e[1], e[2], h[1], h[2]);
    std::printf("P2 λ=%g rotation+strain: s=1 %.3e  s=2 %.3e  s=3 %.3e  orders %.2f %.2f\n", lambda, e[0], e[1], e[2],
                r1, r2);
    EXPECT_GT(r2, 3.5);
    EXPECT_LT(e[2], 2e-5);
  }
}

// Distorted walls: nodes of s = 3 moved tangentially by up to 35% of h (re-projected on the
// sphere), then the whole wall mapped to a prolate spheroid a/b = 3 (geo::map_to_spheroid):
// elongated, irregular elements next to each other. The quadrature error of the default
// settings, against a converged quadrature (near_ratio 3, 8 levels, Duffy 4 × 24), must stay
// far below the discretisation error (with the seed's 6 angular points it is 7e-5 here, and
// 4e-3 without the asinh angular variable of quadrature/singular.hpp).
TEST(SingleLayer, QuadratureStaysAccurateOnDistortedMeshes) {
  geo::Mesh m = sphere(3);
  const double h = mean_edge(m);
  for (int i = 0; i < m.num_nodes(); ++i) {
    const Eigen::Vector3d x = m.X.row(i).transpose();
    Eigen::Vector3d t = Eigen::Vector3d(std::sin(7.0 * i), std::cos(11.0 * i), std::sin(5.0 * i + 1));
    t -= t.dot(x) * x;
    m.X.row(i) = (x + 0.35 * h * t.normalized() * std::abs(std::sin(3.0 * i))).normalized().transpose();
  }
  geo::map_to_spheroid(m.X, 3.0, 30.0);
  const geo::Points q = apply(strain_matrix(), normals(m.X)) + 0.5 * normals(m.X);
  BimOptions ref;
  ref.near_ratio = 3.0;
  ref.max_subdivision = 8;
  ref.singular_radial = 4;
  ref.singular_angular = 24;
  const geo::Points vref = solve(m, quiescent(), q, ref).velocity;
  const double e_default = max_rel_error(solve(m, quiescent(), q).velocity, vref);
  BimOptions none;
  none.near_ratio = 0.0;
  const double e_none = max_rel_error(solve(m, quiescent(), q, none).velocity, vref);
  BimOptions adaptive;
  adaptive.quadrature = QuadratureMode::kAdaptive;
  const double e_adaptive = max_rel_error(solve(m, quiescent(), q, adaptive).velocity, vref);
  std::printf(
      "distorted spheroid: quadrature error default %.2e, adaptive %.2e, "
      "no near subdivision %.2e\n",
      e_default, e_adaptive, e_none);
  EXPECT_LT(e_default, 1e-5);
  EXPECT_LT(e_adaptive, 1e-5);
  EXPECT_LT(e_none, 1e-4);
  BimOptions seed;
  seed.singular_angular = 6;
  const double e_seed = max_rel_error(solve(m, quiescent(), q, seed).velocity, vref);
  std::printf("distorted spheroid: with 6 angular Duffy points %.2e\n", e_seed);
  EXPECT_LT(e_default, e_seed);
}

// The regular rule refuses a wall with zero-area elements by naming one; with several, on any
// thread count, always the same one (the lowest-numbered), so that the message of a failed
// run can be compared and searched for.
TEST(SurfaceQuadrature, NamesTheLowestDegenerateElementOnAnyThreadCount) {
  const geo::Mesh& m = sphere(3);
  geo::Points X = m.X;
  const int ne = m.num_elements();
  // Collapse the first edge of an element near each end of the numbering: both elements on
  // that edge lose their area.
  for (int e : {7, ne - 5}) X.row(m.T(e, 1)) = X.row(m.T(e, 0));
  int lowest = ne;
  for (int e = 0; e < ne; ++e) {
    const Eigen::Vector3d a = X.row(m.T(e, 0)), b = X.row(m.T(e, 1)), c = X.row(m.T(e, 2));
    if ((b - a).cross(c - a).norm() == 0.0) lowest = std::min(lowest, e);
  }
  ASSERT_LE(lowest, 7);
  const Discretization d{X, m.T, 1, m.T, 1};
  std::set<std::string> messages;
  for (int threads : {1, 2, 3, 4})
    for (int repeat = 0; repeat < 5; ++repeat) {
      const ThreadCount scope(threads);
      try {
        SurfaceQuadrature sq(d, geo::dunavant(6));
        ADD_FAILURE() << "a degenerate wall was accepted";
      } catch (const std::invalid_argument& e) {
        messages.insert(e.what());
      }
    }
  ASSERT_EQ(messages.size(), 1u) << "different elements named on different runs";
  EXPECT_NE(messages.begin()->find("element " + std::to_string(lowest) + " "), std::string::npos) << *messages.begin();
}

}  // namespace
}  // namespace capsim::fluid::testing
