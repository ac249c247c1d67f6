// Verify that the scale c of the local W (stage_system.hpp: g_i = c·(−tr(A_ii)/3)/d_i,
// W_loc = −G H) that the TimeStepper steps each W-method with is that method's
// WTableau::local_w_scale: ROS2 ½ (kLocalScale), ROS34PW2 1 (kLocalScaleRos34pw2). The problem is
// four uncoupled nodes, v_i = λ_i x_i, whose Jacobian pieces are A_ii = a_i I3, H_ii = η_i I3, M_ii = d_i:
// the exact Jacobian is λ_i = a_i η_i / d_i, and the local W is W_i = −g_i η_i = c a_i η_i / d_i = c λ_i,
// so one step through TimeStepper::step multiplies node i by the W-form's factor with W = J/r,
// r = 1/c, computed here from the tableau independently of advance_rosw's transformed form.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "orchestrator/stepping/time_stepper.hpp"
#include "tests/support/w_form.hpp"

using namespace capsim;
using namespace capsim::orch;
using capsim::test::w_form_factor;

namespace {
constexpr int kNodes = 4;
constexpr std::array<double, kNodes> kA{-0.4, -0.7, -0.25, -1.1};  // self blocks' a_i (< 0: −1/(8π)·…)
constexpr std::array<double, kNodes> kEta{2.5, 1.0, 4.0, 0.6};     // tangent η_i (> 0: the energy's Hessian)
constexpr std::array<double, kNodes> kD{0.25, 0.5, 0.2, 0.3};      // lumped masses d_i

double lambda(int i) { return kA[i] * kEta[i] / kD[i]; }

StageFunction uncoupled() {
  return [](double, const geo::Points& X, const std::vector<double>& s, const geo::Points&) {
    Stage st;
    st.velocity = X;
    for (int i = 0; i < kNodes; ++i) st.velocity.row(i) *= lambda(i);
    st.wall.state = s;
    return st;
  };
}

WallFluidJacobian pieces() {
  std::vector<Eigen::Triplet<double>> a, eta, d;
  for (int i = 0; i < kNodes; ++i) {
    d.emplace_back(i, i, kD[i]);
    for (int c = 0; c < 3; ++c)
      a.emplace_back(3 * i + c, 3 * i + c, kA[i]), eta.emplace_back(3 * i + c, 3 * i + c, kEta[i]);
  }
  WallFluidJacobian j;
  j.A.resize(3 * kNodes, 3 * kNodes), j.H.resize(3 * kNodes, 3 * kNodes), j.M.resize(kNodes, kNodes);
  j.A.setFromTriplets(a.begin(), a.end()), j.H.setFromTriplets(eta.begin(), eta.end());
  j.M.setFromTriplets(d.begin(), d.end());
  return j;
}

/// X after one step of size h from a non-coplanar start (best_rotation is the identity there).
geo::Points one_step(const std::string& integrator, double h, geo::Points& X0) {
  Scene s;
  s.time.integrator = kIntegrators.value_of(integrator);
  s.time.tolerance = 1e3;  // accept the step whatever its estimate
  s.output.every = 10.0;
  TimeStepper stepper(s, uncoupled());  // default options: the local stage form
  stepper.set_jacobian([](double, const geo::Points&, const std::vector<double>&) { return pieces(); });
  RunState st;
  st.X.resize(kNodes, 3);
  st.X << 1.0, 0.2, -0.3, -0.5, 1.0, 0.4, 0.3, -0.8, 1.0, 0.6, 0.5, 0.7;
  X0 = st.X;
  stepper.adopt_phase(h, false, st);
  st.dt = h;
  EXPECT_TRUE(stepper.step(st, h));
  EXPECT_EQ(st.jacobian_rebuilds, 1);
  return st.X;
}
}  // namespace

class LocalWScale : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(LocalWScale, ReachesTheStageSystemThroughTheTimeStepper) {
  const auto [name, c] = GetParam();
  const WTableau& t = std::string(name) == "ros2" ? ros2_tableau() : ros34pw2_tableau();
  EXPECT_EQ(t.local_w_scale, c);  // the choice stage_system.hpp argues for
  const double h = 5.0;           // z = hλ_i from −7 to −25: stiff, where the scale matters
  geo::Points X0;
  const geo::Points X1 = one_step(name, h, X0);
  for (int i = 0; i < kNodes; ++i) {
    const double z = h * lambda(i), expected = w_form_factor(t, z, 1.0 / c);
    // The test can fail: the other method's scale moves the factor by far more than round-off.
    const double other = w_form_factor(t, z, c == 1.0 ? 2.0 : 1.0);
    ASSERT_GT(std::abs(expected - other), 1e-3) << name << " node " << i;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(X1(i, k), expected * X0(i, k), 1e-12) << name << " node " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(TimeStepper, LocalWScale,
                         ::testing::Values(std::make_pair("ros2", 0.5), std::make_pair("ros34pw2", 1.0)),
                         [](const auto& info) { return std::string(info.param.first); });
