// Verify the closed-form bending + transverse-shear element of the rotation Newton
// (elements/mitc3_rotations.hpp) against the reference implementation mitc3_bending_shear
// (itself checked against finite differences in test_shell_wall_element.cpp): the same energy,
// gradient and rotation–rotation tangent on warped, finitely deformed elements, from a plate
// thickness of the element size down to the capsule walls' (h = 0.01 on a 0.03 element, s = 5).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "mitc3_test_elements.hpp"
#include "shell_solver/elements/mitc3.hpp"
#include "shell_solver/elements/mitc3_rotations.hpp"

namespace capsim::wall {
namespace {

using V3 = Eigen::Vector3d;

Mitc3Material material(double h) {
  Mitc3Material m{3.0e2, 0.45, h};
  m.shear_factor = 1.0;
  m.variant = Mitc3Variant::kMitc3;
  return m;
}

// The warped fixture scaled by `size`, then moved by random displacements (du × size) and
// rotations (dth).
std::pair<Mitc3Geometry, Mitc3Geometry> element(unsigned seed, double size, double du, double dth) {
  Mitc3Geometry ref = testing::warped_element(seed);
  for (auto& X : ref.X) X *= size;
  std::mt19937 gen(seed + 100);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mitc3Vector q;
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 3; ++k) q(5 * a + k) = du * size * u(gen);
    for (int k = 3; k < 5; ++k) q(5 * a + k) = dth * u(gen);
  }
  return {ref, testing::perturb(ref, q)};
}

TEST(Mitc3Rotations, MatchesTheReferenceElement) {
  // Measured worst relative differences over the 20 elements (this build): energy 1.8e-15,
  // gradient 1.2e-15, tangent 4.6e-16, at every thickness. Bound 1e-14: a few times that
  // round-off (room for FMA contraction), far below any Newton tolerance.
  for (const auto& [size, h] : {std::pair{1.0, 0.08}, std::pair{1.0, 0.5}, std::pair{0.03, 0.01}}) {
    double worst[3] = {0.0, 0.0, 0.0};
    for (unsigned seed = 1; seed <= 20; ++seed) {
      const auto [ref, cur] = element(seed, size, 0.1, 0.3);
      const Mitc3Material m = material(h);
      const Mitc3BendingReference br = mitc3_bending_reference(ref, h);
      const Mitc3NonlinearResponse full = mitc3_bending_shear(br, cur, m, Mitc3Tangent::kFull);
      Mitc3RotationResponse fast;
      mitc3_rotation_response(br, cur, m, true, fast);
      Mitc3RotationMatrix Hr;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) Hr.block<2, 2>(2 * a, 2 * b) = full.hessian.block<2, 2>(5 * a + 3, 5 * b + 3);
      ASSERT_GT(full.energy, 0.0);
      worst[0] = std::max(worst[0], std::abs(fast.energy - full.energy) / full.energy);
      worst[1] = std::max(worst[1], (fast.gradient - full.gradient).norm() / full.gradient.norm());
      worst[2] = std::max(worst[2], (fast.hessian - Hr).norm() / Hr.norm());
      EXPECT_EQ((fast.hessian - fast.hessian.transpose()).norm(), 0.0);
      // Without the tangent: the same energy and gradient, bitwise.
      Mitc3RotationResponse plain;
      plain.hessian.setConstant(7.0);
      mitc3_rotation_response(br, cur, m, false, plain);
      EXPECT_EQ(plain.energy, fast.energy);
      EXPECT_EQ((plain.gradient - fast.gradient).norm(), 0.0);
      EXPECT_EQ(plain.hessian(0, 0), 7.0);
    }
    std::printf("size %.2f h %.2f: max relative difference energy %.1e, gradient %.1e, rotation tangent %.1e\n", size,
                h, worst[0], worst[1], worst[2]);
    EXPECT_LT(worst[0], 1e-14) << "energy, h = " << h;
    EXPECT_LT(worst[1], 1e-14) << "gradient, h = " << h;
    EXPECT_LT(worst[2], 1e-14) << "tangent, h = " << h;
  }
}

TEST(Mitc3Rotations, RigidMotionCostsNothing) {
  // Against the same element deformed (displacements 0.1 of its size, rotations 0.3): a rigid
  // motion of 2.5 rad leaves energy and force at round-off of those.
  const auto [ref, deformed] = element(3, 0.03, 0.1, 0.3);
  const double angle = 2.5;
  const V3 axis = V3(1, -2, 0.5).normalized();
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  Mitc3Geometry cur = ref;
  for (int a = 0; a < 3; ++a) {
    cur.X[a] = Q * ref.X[a] + V3(0.3, -1.0, 2.0);
    cur.frame[a] = rotate_frame(ref.frame[a], angle * axis);
  }
  const Mitc3Material m = material(0.01);
  const Mitc3BendingReference br = mitc3_bending_reference(ref, 0.01);
  Mitc3RotationResponse rigid, scale;
  mitc3_rotation_response(br, cur, m, false, rigid);
  mitc3_rotation_response(br, deformed, m, false, scale);
  ASSERT_GT(scale.energy, 0.0);
  EXPECT_LT(std::abs(rigid.energy), 1e-13 * scale.energy);
  EXPECT_LT(rigid.gradient.norm(), 1e-13 * scale.gradient.norm());
}

}  // namespace
}  // namespace capsim::wall
