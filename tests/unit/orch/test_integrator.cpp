// Verify that the integrators converge at their order on an exact solution (the affine
// planar hyperbolic flow x(t) = (x0 e^t, y0 e^−t, z0)): Euler order 1, Heun RK2 order 2,
// RKC2 order 2 for any stage count; that RKC2 is stable on a stiff linear system far past
// RK2's limit, with the stage count of rkc_stages(dt ρ); that its error estimate tracks the
// true local error; and that the power method finds the spectral radius.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/icosphere.hpp"
#include "orchestrator/stepping/integrator.hpp"
#include "physics/flows.hpp"

using namespace capsim;
using namespace capsim::orch;

namespace {
double error_at_one(Integrator m, int steps, int rkc_stages = 2) {
  const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  physics::BackgroundFlow flow;
  flow.kind = physics::FlowKind::kHyperbolic;
  const StageFunction f = [&](double, const geo::Points& X, const std::vector<double>& s, const geo::Points&) {
    Stage st;
    st.velocity = flow.velocity(X);
    st.wall.state = s;
    return st;
  };
  geo::Points X = mesh.X;
  const double dt = 1.0 / steps;
  for (int n = 0; n < steps; ++n) X = advance(m, f, n * dt, dt, X, f(n * dt, X, {}, {}), rkc_stages).X;
  geo::Points exact = mesh.X;
  exact.col(0) *= std::exp(1.0);
  exact.col(1) *= std::exp(-1.0);
  return (X - exact).cwiseAbs().maxCoeff();
}
}  // namespace

TEST(Integrator, EulerIsFirstOrder) {
  const double e1 = error_at_one(Integrator::kEuler, 20), e2 = error_at_one(Integrator::kEuler, 40),
               e3 = error_at_one(Integrator::kEuler, 80);
  const double rate = std::log(e2 / e3) / std::log(2.0);
  EXPECT_GT(std::log(e1 / e2) / std::log(2.0), 0.9);
  EXPECT_GT(rate, 0.9);
  EXPECT_LT(rate, 1.1);
}

TEST(Integrator, Rk2IsSecondOrder) {
  const double e1 = error_at_one(Integrator::kRk2, 20), e2 = error_at_one(Integrator::kRk2, 40),
               e3 = error_at_one(Integrator::kRk2, 80);
  const double rate = std::log(e2 / e3) / std::log(2.0);
  EXPECT_GT(std::log(e1 / e2) / std::log(2.0), 1.9);
  EXPECT_GT(rate, 1.9);
  EXPECT_LT(rate, 2.1);
}

TEST(Integrator, WallStateIsCarriedFromTheLastStage) {
  int calls = 0;
  const StageFunction f = [&](double, const geo::Points& X, const std::vector<double>& s, const geo::Points&) {
    Stage st;
    st.velocity = geo::Points::Zero(X.rows(), 3);
    st.wall.state = s;
    st.wall.state.push_back(++calls);
    return st;
  };
  const geo::Points X = geo::Points::Zero(3, 3);
  const StepResult r = advance(Integrator::kRk2, f, 0, 0.1, X, f(0, X, {}, {}));
  EXPECT_EQ(r.wall_state, (std::vector<double>{1, 2}));
  EXPECT_EQ(r.stages, 1);
}

TEST(Integrator, Rkc2IsSecondOrderForAnyStageCount) {
  for (int s : {2, 5, 12}) {
    const double e1 = error_at_one(Integrator::kRkc2, 10, s), e2 = error_at_one(Integrator::kRkc2, 20, s),
                 e3 = error_at_one(Integrator::kRkc2, 40, s);
    EXPECT_GT(std::log(e1 / e2) / std::log(2.0), 1.8) << s << " stages";
    EXPECT_NEAR(std::log(e2 / e3) / std::log(2.0), 2.0, 0.15) << s << " stages";
  }
}

namespace {
// dx/dt = −K x with K = diag(k_i) ∈ [1, ρ] (the per-node x, y, z share k_i): a model of the
// membrane's stiff in-plane modes (seed appendix A: real negative eigenvalues ~ −1/(Δx Ca_s)).
StageFunction stiff_linear(const Eigen::VectorXd& k) {
  return [k](double, const geo::Points& X, const std::vector<double>&, const geo::Points&) {
    Stage st;
    st.velocity = -(k.asDiagonal() * X);
    return st;
  };
}
}  // namespace

TEST(Integrator, Rkc2IsStableFarPastTheRk2LimitWithTheStagesItChooses) {
  const int n = 40;
  const double rho = 2000.0;
  Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(n, 1.0, rho);
  const StageFunction f = stiff_linear(k);
  const geo::Points X0 = geo::Points::Ones(n, 3);
  const double dt = 0.05;  // dt·ρ = 100: RK2 (limit dt·ρ ≤ 2) blows up
  const int s = rkc_stages(dt * rho);
  EXPECT_GE(rkc_stability_boundary(s), dt * rho);
  EXPECT_LT(rkc_stability_boundary(s - 1), dt * rho);
  EXPECT_LE(s, 14);  // β(s) ≈ 0.65 s²: ~13 stages instead of ~50 RK2 steps (100 evaluations)
  geo::Points X = X0, Xr = X0;
  for (int i = 0; i < 40; ++i) {
    X = advance(Integrator::kRkc2, f, i * dt, dt, X, f(0, X, {}, {}), s).X;
    Xr = advance(Integrator::kRk2, f, i * dt, dt, Xr, f(0, Xr, {}, {})).X;
  }
  // Exact: x_i(2) = e^{−2 k_i}; the slowest mode (k = 1) carries e^{−2}, the RKC2 damping keeps
  // the stiff ones below their start.
  EXPECT_NEAR(X(0, 0), std::exp(-2.0), 1e-3);
  EXPECT_LT(X.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GT(Xr.cwiseAbs().maxCoeff(), 1e10);
  // Two stages fewer than chosen: past the boundary, the stiffest modes grow.
  geo::Points Xu = X0;
  for (int i = 0; i < 40; ++i) Xu = advance(Integrator::kRkc2, f, i * dt, dt, Xu, f(0, Xu, {}, {}), s - 3).X;
  EXPECT_GT(Xu.cwiseAbs().maxCoeff(), 1.0);
}

TEST(Integrator, Rkc2ErrorEstimateTracksTheLocalError) {
  const geo::Mesh mesh = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  physics::BackgroundFlow flow;
  flow.kind = physics::FlowKind::kHyperbolic;
  const StageFunction f = [&](double, const geo::Points& X, const std::vector<double>&, const geo::Points&) {
    Stage st;
    st.velocity = flow.velocity(X);
    return st;
  };
  double est[2], err[2];
  for (int i = 0; i < 2; ++i) {
    const double dt = 0.1 / (1 << i);
    const StepResult r = advance(Integrator::kAdaptiveRkc2, f, 0, dt, mesh.X, f(0, mesh.X, {}, {}), 4);
    geo::Points exact = mesh.X;
    exact.col(0) *= std::exp(dt);
    exact.col(1) *= std::exp(-dt);
    est[i] = r.error_estimate;
    err[i] = (r.X - exact).rowwise().norm().maxCoeff();
    ASSERT_TRUE(r.next_first.has_value());
    EXPECT_EQ(r.stages, 4);
  }
  // Both O(dt³): the estimate falls 8× per halving, as the error does, within a factor 10 of it.
  EXPECT_NEAR(std::log2(est[0] / est[1]), 3.0, 0.2);
  EXPECT_NEAR(std::log2(err[0] / err[1]), 3.0, 0.2);
  EXPECT_LT(est[1], 10 * err[1]);
  EXPECT_GT(est[1], 0.1 * err[1]);
  const StepControl accept = control_step_rkc(0.1, 1e-6, 1e-4), reject = control_step_rkc(0.1, 1e-3, 1e-4);
  EXPECT_TRUE(accept.accept);
  EXPECT_NEAR(accept.next_dt, 0.2, 1e-12);  // growth clamped at 2
  EXPECT_FALSE(reject.accept);
  EXPECT_NEAR(reject.next_dt, 0.1 * 0.8 * std::cbrt(0.1), 1e-12);
}

TEST(Integrator, PowerMethodFindsTheSpectralRadius) {
  const int n = 30;
  Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(n, 1.0, 50.0);
  k(n - 1) = 500.0;  // a gap, as between the membrane's stiff modes and the flow
  const StageFunction f = stiff_linear(k);
  const geo::Points X = geo::Points::Ones(n, 3);
  int evaluations = 0;
  const double rho = spectral_radius(f, 0, X, f(0, X, {}, {}), &evaluations);
  EXPECT_NEAR(rho, 500.0, 5.0);
  EXPECT_LE(evaluations, 12);
  EXPECT_GE(evaluations, 2);
}
