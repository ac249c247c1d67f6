// Verify that the linear MITC3 and MITC3+ shell triangles have a symmetric positive semidefinite stiffness
// (bubble condensed) whose null space is exactly the six rigid-body modes (flat element and warped element with
// nodal directors off the facet normal), that it passes the membrane and the bending patch
// tests on a distorted patch placed anywhere in space, and that its consistent surface load
// integrates the traction exactly.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <functional>
#include <random>

#include "shell_solver/elements/mitc3.hpp"
#include "shell_solver/linear_shell.hpp"

namespace capsim::wall {
namespace {

using V3 = Eigen::Vector3d;

const Mitc3Variant kVariants[] = {Mitc3Variant::kMitc3, Mitc3Variant::kMitc3Plus};
const char* name(Mitc3Variant v) { return v == Mitc3Variant::kMitc3 ? "MITC3" : "MITC3+"; }

Mitc3Material material(Mitc3Variant v) {
  Mitc3Material m{2.1e3, 0.3, 0.1};
  m.variant = v;
  return m;
}

Mitc3Geometry flat_element() {
  Mitc3Geometry g;
  g.X = {V3(0, 0, 0), V3(1.2, 0.1, 0), V3(0.3, 0.9, 0)};
  for (auto& f : g.frame) f = make_director_frame(V3::UnitZ());
  return g;
}

// A warped element: nodes off a plane, nodal directors tilted from the facet normal (as on a
// curved surface), frames with arbitrary in-plane orientation.
Mitc3Geometry warped_element(unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mitc3Geometry g;
  g.X = {V3(0, 0, 0), V3(1.0 + 0.2 * u(gen), 0.1 * u(gen), 0.2 * u(gen)),
         V3(0.2 * u(gen), 0.8 + 0.2 * u(gen), 0.2 * u(gen))};
  const V3 n = (g.X[1] - g.X[0]).cross(g.X[2] - g.X[0]).normalized();
  for (auto& f : g.frame) {
    const V3 vn = (n + 0.25 * V3(u(gen), u(gen), u(gen))).normalized();
    f = make_director_frame(vn, V3(u(gen), u(gen), u(gen)) + 2.0 * V3::UnitX());
  }
  return g;
}

// Rigid mode: translation c and rotation ω: u_a = c + ω × X_a, α = ω·v1, β = ω·v2.
Mitc3Vector rigid_mode(const Mitc3Geometry& g, const V3& c, const V3& w) {
  Mitc3Vector v;
  for (int a = 0; a < 3; ++a) {
    v.segment<3>(5 * a) = c + w.cross(g.X[a]);
    v(5 * a + 3) = w.dot(g.frame[a].v1);
    v(5 * a + 4) = w.dot(g.frame[a].v2);
  }
  return v;
}

void expect_six_rigid_modes(const Mitc3Geometry& g, Mitc3Variant v) {
  SCOPED_TRACE(name(v));
  const Mitc3Matrix K = mitc3_stiffness(g, material(v));
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  Eigen::SelfAdjointEigenSolver<Mitc3Matrix> eig(K);
  const auto& lam = eig.eigenvalues();
  const double lmax = lam.maxCoeff();
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(lam(i)), 1e-11 * lmax) << "eigenvalue " << i;
  // MITC3+: on a single element the in-plane curl of the rotations is stiffened only by the
  // ĉ correction of the tied shear, whose tying points are d = 1e-4 apart (energy ∝ d²); it is
  // positive, and assembled patches have exactly six zero modes (test below).
  const double floor = v == Mitc3Variant::kMitc3 ? 1e-6 : 1e-10;
  EXPECT_GT(lam(6), floor * lmax) << "a spurious zero-energy mode";
  for (int k = 0; k < 6; ++k) {
    const V3 c = k < 3 ? V3(V3::Unit(k)) : V3(V3::Zero());
    const V3 w = k < 3 ? V3(V3::Zero()) : V3(V3::Unit(k - 3));
    const Mitc3Vector v = rigid_mode(g, c, w);
    EXPECT_LT((K * v).norm(), 1e-11 * lmax * v.norm()) << "rigid mode " << k;
  }
}

TEST(Mitc3, FlatElementHasExactlySixRigidModes) {
  for (auto v : kVariants) expect_six_rigid_modes(flat_element(), v);
}

TEST(Mitc3, WarpedElementWithTiltedDirectorsHasExactlySixRigidModes) {
  for (auto v : kVariants)
    for (unsigned seed = 1; seed <= 5; ++seed) expect_six_rigid_modes(warped_element(seed), v);
}

TEST(Mitc3, StiffnessIsFrameIndependentUnderARigidPlacement) {
  // Energy of a deformation is invariant when element, frames and displacements are rotated together.
  const Mitc3Geometry g = warped_element(7);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.1, V3(1, -2, 0.5).normalized()).toRotationMatrix();
  Mitc3Geometry h = g;
  for (int a = 0; a < 3; ++a) {
    h.X[a] = Q * g.X[a] + V3(3, -1, 2);
    h.frame[a] = DirectorFrame{Q * g.frame[a].v1, Q * g.frame[a].v2, Q * g.frame[a].vn};
  }
  Mitc3Vector v = Mitc3Vector::Random(), w;
  for (int a = 0; a < 3; ++a) {
    w.segment<3>(5 * a) = Q * v.segment<3>(5 * a);
    w.segment<2>(5 * a + 3) = v.segment<2>(5 * a + 3);
  }
  for (auto var : kVariants) {
    const double e1 = v.dot(mitc3_stiffness(g, material(var)) * v), e2 = w.dot(mitc3_stiffness(h, material(var)) * w);
    EXPECT_NEAR(e1, e2, 1e-12 * std::abs(e1)) << name(var);
  }
}

TEST(Mitc3, SurfaceLoadIntegratesTheTraction) {
  const Mitc3Geometry g = warped_element(3);
  const V3 q(0.3, -1.0, 2.0);
  const Mitc3Vector f = mitc3_surface_load(g, q);
  V3 total = V3::Zero();
  for (int a = 0; a < 3; ++a) {
    total += f.segment<3>(5 * a);
    EXPECT_EQ(f(5 * a + 3), 0.0);
    EXPECT_EQ(f(5 * a + 4), 0.0);
  }
  EXPECT_LT((total - mitc3_area(g) * q).norm(), 1e-14);
}

TEST(Mitc3, MaterialValidationNamesTheField) {
  EXPECT_THROW((Mitc3Material{0.0, 0.3, 0.1}.validate()), std::invalid_argument);
  EXPECT_THROW((Mitc3Material{1.0, 0.6, 0.1}.validate()), std::invalid_argument);
  EXPECT_THROW((Mitc3Material{1.0, 0.3, -1.0}.validate()), std::invalid_argument);
  EXPECT_NO_THROW(material(Mitc3Variant::kMitc3).validate());
}

// Distorted patch of the unit-ish square: 4 corner nodes, 4 boundary mid-nodes, 2 interior
// nodes at irregular places (MacNeal–Harder-style), placed in space by Q, c.
struct Patch {
  ShellModel model;
  std::vector<int> interior;
  Eigen::Matrix3d Q;
  V3 c;
};

Patch make_patch(const Eigen::Matrix3d& Q, const V3& c, double thickness, Mitc3Variant v) {
  const std::vector<Eigen::Vector2d> p = {{0, 0},    {1, 0},    {1, 1},   {0, 1},      {0.5, 0},
                                          {1, 0.45}, {0.55, 1}, {0, 0.6}, {0.3, 0.35}, {0.68, 0.6}};
  const std::vector<std::array<int, 3>> t = {{0, 4, 8}, {4, 1, 5}, {4, 5, 9}, {4, 9, 8}, {5, 2, 9},
                                             {9, 2, 6}, {9, 6, 7}, {8, 9, 7}, {0, 8, 7}, {7, 6, 3}};
  Patch patch;
  patch.Q = Q;
  patch.c = c;
  patch.model.material = Mitc3Material{1.0e4, 0.25, thickness};
  patch.model.material.variant = v;
  patch.model.X.resize(p.size(), 3);
  for (size_t i = 0; i < p.size(); ++i) {
    patch.model.X.row(i) = (Q * V3(p[i].x(), p[i].y(), 0) + c).transpose();
    patch.model.frames.push_back(make_director_frame(Q * V3::UnitZ(), Q * V3::UnitX()));
  }
  patch.model.triangles.resize(t.size(), 3);
  for (size_t e = 0; e < t.size(); ++e) patch.model.triangles.row(e) << t[e][0], t[e][1], t[e][2];
  patch.interior = {8, 9};
  return patch;
}

// Solve with the exact field prescribed on the boundary nodes; compare every DOF with it.
void check_patch(const Patch& patch, const std::function<Eigen::Matrix<double, 5, 1>(double, double)>& exact) {
  const ShellModel& m = patch.model;
  Eigen::VectorXd ue(m.num_dofs());
  DofConstraints c(m.num_dofs());
  for (int i = 0; i < m.num_nodes(); ++i) {
    const V3 local = patch.Q.transpose() * (m.X.row(i).transpose() - patch.c);
    Eigen::Matrix<double, 5, 1> v = exact(local.x(), local.y());
    ue.segment<3>(5 * i) = patch.Q * v.head<3>();
    ue.segment<2>(5 * i + 3) = v.tail<2>();
    const bool inner = std::find(patch.interior.begin(), patch.interior.end(), i) != patch.interior.end();
    if (!inner)
      for (int k = 0; k < 5; ++k) c.fix(5 * i + k, ue(5 * i + k));
  }
  const auto K = assemble_mitc3_stiffness(m);
  const LinearSolveResult r = solve_linear_static(K, Eigen::VectorXd::Zero(m.num_dofs()), c);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_LT((r.u - ue).lpNorm<Eigen::Infinity>(), 1e-9 * ue.lpNorm<Eigen::Infinity>());
  // Equilibrium of the exact field at the interior nodes: zero nodal residual.
  const Eigen::VectorXd res = K * ue;
  for (int i : patch.interior) EXPECT_LT(res.segment<5>(5 * i).norm(), 1e-9 * (K * ue).norm() + 1e-12);
}

Eigen::Matrix3d some_rotation() { return Eigen::AngleAxisd(0.7, V3(1, 2, 3).normalized()).toRotationMatrix(); }

TEST(Mitc3, MembranePatchTestRecoversLinearDisplacements) {
  auto membrane = [](double x, double y) {
    Eigen::Matrix<double, 5, 1> v;
    v << 1e-3 * (2 * x + 0.5 * y) + 0.1, 1e-3 * (-0.7 * x + 1.3 * y) - 0.2, 0.0, 0.0, 0.0;
    return v;
  };
  for (auto v : kVariants) {
    SCOPED_TRACE(name(v));
    check_patch(make_patch(Eigen::Matrix3d::Identity(), V3::Zero(), 0.05, v), membrane);
    check_patch(make_patch(some_rotation(), V3(1, -2, 0.5), 0.05, v), membrane);
  }
}

TEST(Mitc3, BendingPatchTestRecoversConstantCurvature) {
  // w = ½(k1 x² + k2 y²) + k12 x y + linear; director increment d = −∇w (no transverse shear):
  // δV = −α v2 + β v1 with v1 = e_x, v2 = e_y  ⇒  β = −w_x, α = w_y.
  const double k1 = 2e-3, k2 = -1e-3, k12 = 0.7e-3;
  auto bending = [&](double x, double y) {
    const double w = 0.5 * (k1 * x * x + k2 * y * y) + k12 * x * y + 1e-3 * (0.3 * x - 0.2 * y + 1);
    const double wx = k1 * x + k12 * y + 0.3e-3, wy = k2 * y + k12 * x - 0.2e-3;
    Eigen::Matrix<double, 5, 1> v;
    v << 0.0, 0.0, w, wy, -wx;
    return v;
  };
  for (auto v : kVariants)
    for (double t : {0.1, 1e-3}) {
      SCOPED_TRACE(name(v));
      check_patch(make_patch(Eigen::Matrix3d::Identity(), V3::Zero(), t, v), bending);
      check_patch(make_patch(some_rotation(), V3(-1, 0.5, 2), t, v), bending);
    }
}

TEST(Mitc3, AssembledStiffnessIsSymmetricPositiveSemidefinite) {
  for (auto v : kVariants) {
    SCOPED_TRACE(name(v));
    Patch patch = make_patch(some_rotation(), V3(0.2, 0.1, -0.3), 0.02, v);
    const Eigen::MatrixXd K(assemble_mitc3_stiffness(patch.model));
    EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(K);
    const double lmax = eig.eigenvalues().maxCoeff();
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-11 * lmax);
    int zeros = 0;
    for (int i = 0; i < K.rows(); ++i) zeros += std::abs(eig.eigenvalues()(i)) < 1e-11 * lmax ? 1 : 0;
    EXPECT_EQ(zeros, 6);
  }
}

}  // namespace
}  // namespace capsim::wall
