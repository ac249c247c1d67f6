#include "orchestrator/stepping/w_method.hpp"

#include "orchestrator/stepping/stage_system.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace capsim::orch {

const WTableau& ros2_tableau() {
  constexpr double g = kRos2Gamma;
  static const WTableau t{"ros2", 2, 2, g, {{0}, {1.0}}, {{g}, {-2.0 * g, g}}, {0.5, 0.5}, {1.0, 0.0}, kLocalScale};
  return t;
}

const WTableau& ros34pw2_tableau() {
  constexpr double g = 4.3586652150845900e-01;
  static const WTableau t{
      "ros34pw2",
      4,
      3,
      g,
      {{0, 0, 0, 0},
       {8.7173304301691801e-01, 0, 0, 0},
       {8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0},
       {0, 0, 1.0, 0}},
      {{g, 0, 0, 0},
       {-8.7173304301691801e-01, g, 0, 0},
       {-9.0338057013044082e-01, 5.4180672388095326e-02, g, 0},
       {2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, g}},
      {2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, 4.3586652150845900e-01},
      {3.7810903145819369e-01, -9.6042292212423178e-02, 5.0000000000000000e-01, 2.1793326075422950e-01},
      kLocalScaleRos34pw2};
  return t;
}

double ros2_stability(double z) {
  constexpr double g = kRos2Gamma;
  const double d = 1.0 - g * z;
  return (1.0 + (1.0 - 2.0 * g) * z + (g * g - 2.0 * g + 0.5) * z * z) / (d * d);
}

namespace {
Eigen::Map<const Eigen::VectorXd> flat(const geo::Points& P) { return {P.data(), P.size()}; }
geo::Points points(const Eigen::VectorXd& v) { return Eigen::Map<const geo::Points>(v.data(), v.size() / 3, 3); }

/// The coefficients in the variables u_i = Σ_j γ_ij k_j, Γ = (γ_ij): substituting k = Γ⁻¹u,
/// a = α Γ⁻¹, c = diag(1/γ) − Γ⁻¹, m = b Γ⁻¹, m̂ = b̂ Γ⁻¹.
struct Transformed {
  int s;
  double a[4][4] = {}, c[4][4] = {}, m[4] = {}, mhat[4] = {};
  explicit Transformed(const WTableau& t) : s(t.stages) {
    double gi[4][4] = {};  // Γ⁻¹ by forward substitution
    for (int j = 0; j < s; ++j) {
      gi[j][j] = 1.0 / t.Gamma[j][j];
      for (int i = j + 1; i < s; ++i) {
        double acc = 0.0;
        for (int k = j; k < i; ++k) acc += t.Gamma[i][k] * gi[k][j];
        gi[i][j] = -acc / t.Gamma[i][i];
      }
    }
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) {
        for (int k = 0; k < s; ++k) a[i][j] += t.alpha[i][k] * gi[k][j];
        c[i][j] = (i == j ? 1.0 / t.Gamma[i][i] : 0.0) - gi[i][j];
      }
    for (int j = 0; j < s; ++j)
      for (int i = 0; i < s; ++i) m[j] += t.b[i] * gi[i][j], mhat[j] += t.bhat[i] * gi[i][j];
  }
};
}  // namespace

StepResult advance_rosw(const WTableau& method, const StageFunction& f, const StageSystem& system, double t, double h,
                        const geo::Points& X, const Stage& first, const StepFinisher& finish) {
  const Transformed tr(method);
  const double g = method.gamma;
  const int s = method.stages;
  const Eigen::Map<const Eigen::VectorXd> x(X.data(), X.size());
  std::vector<Eigen::VectorXd> u(s);
  // (I − γhW) u_i = γh v(x + Σ a_ij u_j) + γ Σ c_ij u_j; the time of stage i is t + h Σ_j α_ij.
  u[0] = system.solve((g * h) * flat(first.velocity));
  Stage last;
  bool have_last = false;
  for (int i = 1; i < s; ++i) {
    Eigen::VectorXd xi = x, rhs;
    double ci = 0.0;
    for (int j = 0; j < i; ++j) xi += tr.a[i][j] * u[j], ci += method.alpha[i][j];
    const Stage& from = have_last ? last : first;
    Stage si = f(t + ci * h, points(xi), first.wall.state, from.velocity);
    rhs = (g * h) * flat(si.velocity);
    for (int j = 0; j < i; ++j) rhs += (g * tr.c[i][j]) * u[j];
    u[i] = system.solve(rhs);
    last = std::move(si);
    have_last = true;
  }
  StepResult r;
  Eigen::VectorXd xn = x, e = Eigen::VectorXd::Zero(x.size());
  for (int j = 0; j < s; ++j) xn += tr.m[j] * u[j], e += (tr.m[j] - tr.mhat[j]) * u[j];
  r.X = points(xn);
  r.wall_state = last.wall.state;
  r.last_velocity = last.velocity;
  r.stages = s - 1;
  // The embedded solution's difference filtered by (I − γ h_f W)⁻¹: on a stiff mode away from
  // its equilibrium the raw difference is a fixed share of its amplitude whatever h (the
  // embedded members are not L-stable: ROS2's by 1 − 1/γ, ROS34PW2's by 0.48) and would force
  // steps of 1/|λ|; the filter removes that and leaves the non-stiff modes' estimate as it is.
  // One more solve with the factorisation.
  r.error_estimate = points(system.solve(e)).rowwise().norm().maxCoeff();
  r.acceptable = finish ? finish(r.X) : r.X.allFinite();
  if (!r.acceptable || !std::isfinite(r.error_estimate)) r.error_estimate = INFINITY;
  return r;
}

}  // namespace capsim::orch
