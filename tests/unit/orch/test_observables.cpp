// Verify that the tracked axis of a prolate capsule (orchestrator/stepping/observables.cpp) is its longest
// one, the seed's v1, at every step of a rolling and of a wobbling motion in which the tilted
// revolution axis and a growing axis swap ranks, where following one eigenvector by continuity
// ends near the shear plane (C2SK Ca_s = 0.6, ζ0 = 45°: ζ ≈ 87° for a rolling capsule), and that
// the swap does not flip the sign of axis_z; that a timeseries row of a capsule 500 radii from the
// origin (where a capsule in uniaxial extension drifts along the unstable axis) has the shape and
// motion columns of the same capsule at the origin, moved: no digits lost; and that a state whose
// centroid lies outside its wall (a strongly bent capsule, where the tip's ray meets no element)
// gives a row with a NaN tip instead of ending the run.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/icosphere.hpp"
#include "orchestrator/sides/sides.hpp"
#include "orchestrator/stepping/observables.hpp"

using namespace capsim;

namespace {

geo::Mesh prolate() {
  geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 3);
  geo::map_to_spheroid(m.X, 3.0, 30.0);
  return m;
}

std::vector<double> row_of(const orch::ObservableContext& ctx, const geo::Points& X) {
  const Eigen::Vector3d axis = orch::track_motion_axis(ctx, X, ctx.revolution_axis);
  return orch::observe(ctx, 1.0, 1, 0.01, X, orch::WallOutput(), 0, 0.0, axis);
}

double column(const std::vector<double>& row, const std::string& name) {
  const auto& c = orch::timeseries_columns();
  return row.at(std::find(c.begin(), c.end(), name) - c.begin());
}

}  // namespace

/// A synthetic capsule at f in [0, 1]: its physical axes P (the revolution axis, tilted 45° at
/// f = 0) and Q (⊥ P, in the plane of P and e_z) turn about e_x, P towards the shear plane (to
/// 90° − zeta_end from e_z) and Q towards the vorticity axis (to zeta_end); L_P 1.587 → 1.27 and
/// L_Q 0.794 → 1.58 cross at f = 0.719 (the C2SK Ca_s = 0.6 transient ends with L1 = 1.579 on e_z
/// and 1.274 in the plane); the body precesses twice about e_z (a wobbling capsule "rotates as a
/// whole around the vorticity axis", seed §6.3.4). F maps the unit sphere onto it.
struct SwapState {
  Eigen::Matrix3d F;
  Eigen::Vector3d P, Q;
};
SwapState swap_state(double f, double zeta_end_deg) {
  constexpr double kDeg = std::numbers::pi / 180;
  const double zp = (45 + (45 - zeta_end_deg) * f) * kDeg;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(720 * f * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d P = Rz * Eigen::Vector3d(0, -std::sin(zp), std::cos(zp));
  const Eigen::Vector3d Q = Rz * Eigen::Vector3d(0, std::cos(zp), std::sin(zp));
  const double b = std::cbrt(0.5), LP = 2 * b - (2 * b - 1.27) * f, LQ = b + (1.58 - b) * f, LR = b - (b - 0.5) * f;
  Eigen::Matrix3d F;
  F.col(0) = LR * (Rz * Eigen::Vector3d::UnitX()), F.col(1) = LQ * Q, F.col(2) = LP * P;
  return {F, P, Q};
}

TEST(Observables, TrackedAxisIsTheLongestThroughASwapOfTheTiltedAndTheGrowingAxis) {
  // Rolling (Q ends on e_z: the seed's ζ = 0) and wobbling (Q ends 20° off e_z, precessing): the
  // tracked axis is ±P before the crossing and ±Q after, at every step, and ends at zeta_end.
  const geo::Mesh sphere = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  for (const double zeta_end : {0.0, 20.0}) {
    const SwapState s0 = swap_state(0, zeta_end);
    geo::Mesh capsule = sphere;
    capsule.X = sphere.X * s0.F.transpose();
    const orch::ObservableContext ctx = orch::make_observable_context(capsule, true, s0.P);
    Eigen::Vector3d axis = orch::initial_motion_axis(ctx, capsule.X);
    const int steps = 301;
    int swaps = 0;
    bool on_q = false;
    for (int k = 1; k <= steps; ++k) {
      const SwapState st = swap_state(static_cast<double>(k) / steps, zeta_end);
      axis = orch::track_motion_axis(ctx, sphere.X * st.F.transpose(), axis);
      const bool longest_is_q = st.F.col(1).norm() > st.F.col(2).norm();
      EXPECT_GT(std::abs(axis.dot(longest_is_q ? st.Q : st.P)), 1 - 1e-9) << "zeta_end " << zeta_end << ", k " << k;
      EXPECT_GT(axis(2), 0) << "a swap must not read as a crossing of the shear plane, k " << k;
      if (longest_is_q != on_q) ++swaps, on_q = longest_is_q;
    }
    EXPECT_EQ(swaps, 1);
    EXPECT_NEAR(orch::angle_to_vorticity_deg(axis), zeta_end, 1e-6);
  }
}

TEST(Observables, CapsuleFarFromTheOriginHasTheSameShapeAndTip) {
  const geo::Mesh m = prolate();
  const Eigen::Vector3d axis0 =
      (Eigen::Vector3d(0, -std::sin(30 * std::numbers::pi / 180), std::cos(30 * std::numbers::pi / 180)));
  const orch::ObservableContext ctx = orch::make_observable_context(m, true, axis0);
  const Eigen::Vector3d c(500.0, 0.0, 0.0);
  geo::Points far = m.X;
  far.rowwise() += c.transpose();
  const std::vector<double> near_row = row_of(ctx, m.X), far_row = row_of(ctx, far);
  for (const char* k : {"L1", "L2", "L3", "D13", "zeta_deg", "xi_deg", "r_max", "r_min"})
    EXPECT_NEAR(column(far_row, k), column(near_row, k), 1e-9) << k;
  for (int i = 0; i < 3; ++i) {
    const std::string tip = std::string("tip_") + "xyz"[i];
    EXPECT_NEAR(column(far_row, tip) - c(i), column(near_row, tip), 1e-11) << tip;
  }
}

TEST(Observables, TipRayThatMeetsNoElementLeavesTheTipNaNAndTheRowWritten) {
  // A long prolate capsule (a = 3.3, b = 0.55) bent into a horseshoe about e_z, its arms ending at
  // ±146°: the centroid lies in the gap between them, and the ray from it through the opening
  // (along −e_x) meets no element.
  geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 3);
  geo::map_to_spheroid(m.X, 6.0, 90.0);  // revolution axis along y (e_z tilted by 90° about e_x)
  const orch::ObservableContext ctx = orch::make_observable_context(m, true, Eigen::Vector3d::UnitY());
  geo::Points bent = m.X;
  const double R = 1.3;
  for (Eigen::Index i = 0; i < bent.rows(); ++i) {
    const double y = m.X(i, 1), x = m.X(i, 0);
    const double phi = y / R;
    bent(i, 0) = (R + x) * std::cos(phi);
    bent(i, 1) = (R + x) * std::sin(phi);
  }
  std::vector<double> row;
  ASSERT_NO_THROW(row = orch::observe(ctx, 1.0, 1, 0.01, bent, orch::WallOutput(), 0, 0.0, -Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(std::isnan(column(row, "tip_x")));
  EXPECT_TRUE(std::isfinite(column(row, "L1")));
  EXPECT_TRUE(std::isfinite(column(row, "volume")));
}
