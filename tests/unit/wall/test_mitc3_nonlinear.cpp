// Verify that the geometrically nonlinear MITC3 element reduces to the linear element at the
// reference, that a rigid motion with a large rotation (any angle) costs no energy and no
// force, and that its internal force and tangent are the exact first and second derivatives
// of its energy (central finite differences over displacements and director rotations).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "mitc3_test_elements.hpp"
#include "shell_solver/elements/mitc3.hpp"

namespace capsim::wall {
namespace {

using V3 = Eigen::Vector3d;

Mitc3Material material() {
  Mitc3Material m{2.0e3, 0.3, 0.08};
  m.variant = Mitc3Variant::kMitc3;
  return m;
}

using testing::fd_gradient;
using testing::fd_hessian;
using testing::perturb;
using testing::warped_element;

double energy(const Mitc3Geometry& ref, const Mitc3Geometry& cur, const Mitc3Vector& q) {
  return mitc3_nonlinear(ref, perturb(cur, q), material()).energy;
}

TEST(Mitc3Nonlinear, ReducesToTheLinearElementAtTheReference) {
  const Mitc3Geometry g = warped_element(2);
  const Mitc3NonlinearResponse r = mitc3_nonlinear(g, g, material());
  const Mitc3Matrix K = mitc3_stiffness(g, material());
  EXPECT_LT(std::abs(r.energy), 1e-20);
  EXPECT_LT(r.gradient.norm(), 1e-12);
  EXPECT_LT((r.hessian - K).norm(), 1e-10 * K.norm());
}

TEST(Mitc3Nonlinear, LargeRigidRotationsCostNothing) {
  const Mitc3Geometry g = warped_element(4);
  const double scale = mitc3_stiffness(g, material()).norm();
  for (double angle : {0.5, 3.0, 20.0, 1000.0}) {  // many full turns, as a tank-treading wall
    const V3 axis = V3(0.3, -1.0, 0.7).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    Mitc3Geometry cur = g;
    for (int a = 0; a < 3; ++a) {
      cur.X[a] = R * g.X[a] + V3(5, -2, 1);
      cur.frame[a] = rotate_frame(g.frame[a], angle * axis);
    }
    const Mitc3NonlinearResponse r = mitc3_nonlinear(g, cur, material());
    EXPECT_LT(std::abs(r.energy), 1e-20 * scale + 1e-18) << angle;
    EXPECT_LT(r.gradient.norm(), 1e-11 * scale) << angle;
  }
}

TEST(Mitc3Nonlinear, ForceAndTangentAreExactDerivativesOfTheEnergy) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mitc3Geometry ref = warped_element(6);
  // A large deformation: displacements ~0.15, director rotations ~0.6 rad.
  Mitc3Vector q0;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 3; ++i) q0(5 * a + i) = 0.15 * u(gen);
    q0(5 * a + 3) = 0.6 * u(gen);
    q0(5 * a + 4) = 0.6 * u(gen);
  }
  const Mitc3Geometry cur = perturb(ref, q0);
  const Mitc3NonlinearResponse r = mitc3_nonlinear(ref, cur, material());
  const auto e_of = [&](const Mitc3Vector& q) { return energy(ref, cur, q); };
  const Mitc3Vector fd = fd_gradient(e_of, 1e-5);
  EXPECT_LT((fd - r.gradient).norm(), 1e-6 * r.gradient.norm());
  const Mitc3Matrix H = fd_hessian(e_of, 1e-4);
  EXPECT_LT((H - r.hessian).norm(), 1e-5 * r.hessian.norm());
  EXPECT_LT((r.hessian - r.hessian.transpose()).norm(), 1e-12 * r.hessian.norm());
}

TEST(Mitc3Nonlinear, RejectsMitc3Plus) {
  Mitc3Material m = material();
  m.variant = Mitc3Variant::kMitc3Plus;
  const Mitc3Geometry g = warped_element(1);
  EXPECT_THROW(mitc3_nonlinear(g, g, m), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
