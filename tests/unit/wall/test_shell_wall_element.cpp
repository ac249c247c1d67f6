// Verify the bending + transverse-shear MITC3 element of the shear–membrane–bending shell
// (seed Eq. 2.48–2.54, mitc3_bending_shear): zero energy and force under rigid motions of any
// angle, gradient and tangent equal to central finite differences of the energy, and, on a flat
// plate whose mid-surface is not stretched (so the membrane strain vanishes), the same bending
// and shear energies as the full nonlinear MITC3 element to first order in the rotations.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "mitc3_test_elements.hpp"
#include "shell_solver/elements/mitc3.hpp"

namespace capsim::wall {
namespace {

using V3 = Eigen::Vector3d;

Mitc3Material material(double k = 5.0 / 6.0) {
  Mitc3Material m{3.0e2, 0.5, 0.08};
  m.shear_factor = k;
  m.variant = Mitc3Variant::kMitc3;
  return m;
}

using testing::fd_gradient;
using testing::fd_hessian;
using testing::perturb;
using testing::warped_element;

Mitc3Vector random_dofs(unsigned seed, double du, double dth) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mitc3Vector q;
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 3; ++k) q(5 * a + k) = du * u(gen);
    for (int k = 3; k < 5; ++k) q(5 * a + k) = dth * u(gen);
  }
  return q;
}

TEST(ShellWallElement, RigidMotionsOfAnyAngleCostNothing) {
  const Mitc3Geometry ref = warped_element(3);
  const Mitc3Matrix K0 = mitc3_bending_shear(ref, ref, material()).hessian;
  ASSERT_GT(K0.norm(), 0.0);
  for (double angle : {0.3, 2.5, 40.0, 1000.0}) {
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(angle, V3(1, -2, 0.5).normalized()).toRotationMatrix();
    Mitc3Geometry cur = ref;
    for (int a = 0; a < 3; ++a) {
      cur.X[a] = Q * ref.X[a] + V3(0.3, -1.0, 2.0);
      cur.frame[a] = rotate_frame(ref.frame[a], angle * V3(1, -2, 0.5).normalized());
    }
    const Mitc3NonlinearResponse r = mitc3_bending_shear(ref, cur, material());
    EXPECT_LT(std::abs(r.energy), 1e-12 * K0.norm()) << angle;
    EXPECT_LT(r.gradient.norm(), 1e-10 * K0.norm()) << angle;
  }
}

TEST(ShellWallElement, GradientAndTangentMatchFiniteDifferences) {
  const Mitc3Geometry ref = warped_element(5);
  const Mitc3Geometry cur = perturb(ref, random_dofs(7, 0.1, 0.3));  // a finite deformation
  const Mitc3NonlinearResponse r = mitc3_bending_shear(ref, cur, material());
  ASSERT_GT(r.energy, 0.0);
  auto energy = [&](const Mitc3Vector& q) { return mitc3_bending_shear(ref, perturb(cur, q), material()).energy; };
  const Mitc3Vector fd_g = fd_gradient(energy, 1e-6);
  EXPECT_LT((fd_g - r.gradient).norm(), 1e-6 * r.gradient.norm());
  // Tangent: second differences of the energy in the (simultaneous) increments q.
  const Mitc3Matrix H = fd_hessian(energy, 1e-4);
  EXPECT_LT((H - r.hessian).norm(), 1e-5 * r.hessian.norm());
  EXPECT_LT((r.hessian - r.hessian.transpose()).norm(), 1e-12 * r.hessian.norm());
  // The rotations-only tangent: the same energy, gradient and rotation blocks, nothing else.
  const Mitc3NonlinearResponse rr = mitc3_bending_shear(ref, cur, material(), Mitc3Tangent::kRotations);
  EXPECT_EQ(rr.energy, r.energy);
  EXPECT_LT((rr.gradient - r.gradient).norm(), 1e-14 * r.gradient.norm());
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) {
      const bool rot = i % 5 >= 3 && j % 5 >= 3;
      EXPECT_NEAR(rr.hessian(i, j), rot ? r.hessian(i, j) : 0.0, 1e-12 * r.hessian.norm()) << i << " " << j;
    }
}

TEST(ShellWallElement, MatchesTheFullElementOnAnUnstretchedPlate) {
  Mitc3Geometry ref;
  ref.X = {V3(0, 0, 0), V3(1.1, 0.1, 0), V3(0.2, 0.9, 0)};
  for (auto& f : ref.frame) f = make_director_frame(V3::UnitZ(), V3::UnitX());
  // Measured |bs/full − 1|: bending 8.8e-10 (θ = 1e-3), 1.9e-11 (θ = 1e-4) — the terms the
  // bending–shear element drops (ξ³², membrane strain) are of higher order in θ; shear
  // 4.4e-16, 2.2e-16 (round-off). Tolerances: bending ≤ 3× the measured value, shear 2e-15
  // (≤ 9 ulp, room for a compiler's FMA contraction).
  for (const auto& [theta, bending_tol] : {std::pair{1e-3, 2.5e-9}, std::pair{1e-4, 5e-11}}) {
    Mitc3Vector q = random_dofs(11, 0.0, theta);
    const Mitc3Geometry cur = perturb(ref, q);
    auto parts = [&](auto element) {
      const double e1 = element(1.0), e2 = element(2.0);
      return std::pair<double, double>{2 * e1 - e2, e2 - e1};  // (bending, shear per unit k)
    };
    const auto full = parts([&](double k) { return mitc3_nonlinear(ref, cur, material(k)).energy; });
    const auto bs = parts([&](double k) { return mitc3_bending_shear(ref, cur, material(k)).energy; });
    ASSERT_GT(full.first, 0.0);
    std::printf("theta %.0e: bending |bs/full - 1| = %.2e, shear |bs/full - 1| = %.2e, bending/shear(k=1) = %.3e\n",
                theta, std::abs(bs.first / full.first - 1), std::abs(bs.second / full.second - 1),
                full.first / full.second);
    EXPECT_NEAR(bs.first / full.first, 1.0, bending_tol) << "bending, theta = " << theta;
    EXPECT_NEAR(bs.second / full.second, 1.0, 2e-15) << "shear, theta = " << theta;
  }
}

TEST(ShellWallElement, RejectsMitc3Plus) {
  const Mitc3Geometry ref = warped_element(1);
  Mitc3Material m = material();
  m.variant = Mitc3Variant::kMitc3Plus;
  EXPECT_THROW(mitc3_bending_shear(ref, ref, m), std::invalid_argument);
}

}  // namespace
}  // namespace capsim::wall
