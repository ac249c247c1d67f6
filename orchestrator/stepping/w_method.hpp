// The linearly implicit time integrator: the two-stage Rosenbrock-W method ROS2 (Verwer, Spee,
// Blom & Hundsdorfer 1999, "A second-order Rosenbrock method applied to photochemical dispersion
// problems", SIAM J. Sci. Comput. 20, Eq. 2.3 with γ = 1 + 1/√2):
//   (I − γ h W) k1 = v(t, x_n)
//   (I − γ h W) k2 = v(t + h, x_n + h k1) − 2 k1
//   x_{n+1} = x_n + (3/2) h k1 + (1/2) h k2,
// with the embedded first-order solution x_n + h k1 (a linearly implicit Euler step): the error
// estimate is their difference, (h/2)(k1 + k2), of local order h² (controlled as the Heun–Euler
// pair, exponent 1/2), filtered by (I − γ h W)⁻¹ so that stiff modes do not dominate it
// (Shampine 1982, "Implementation of Rosenbrock methods", ACM TOMS 8).
// Why this method: it is a W-method (order 2 for ANY matrix W, not only the exact Jacobian: the
// order conditions hold without W = ∂v/∂x), so W may be a cheap sparse approximation (the wall's
// tangent and the fluid's near field, stage_system.hpp), lagged over many steps and factorised
// for a step h_f other than the step h taken (that is the method with W' = (h_f/h) W). Only
// stability depends on W: with the exact Jacobian it is L-stable, R(z) = (1 + (1 − 2γ) z +
// (γ² − 2γ + 1/2) z²)/(1 − γz)² → 0 as z → −∞ (γ² − 2γ + 1/2 = 0 for γ = 1 ± 1/√2). With
// W = J/r on a stiff mode, R(−∞) = 1 − 2r/γ + r²/(2γ²), of modulus ≤ 1 for 0 ≤ r ≤ 4γ ≈ 6.8: W
// may under-estimate the stiff eigenvalues by a factor up to 6.8 and the step stays stable.
// Cost: one new evaluation per step (the first stage is the previous step's; the second is at
// x_n + h k1), against RKC2's s ≈ 9 at the membrane's stiffness.
#pragma once

#include <Eigen/Core>
#include <string>

#include "orchestrator/outputs/status.hpp"
#include "orchestrator/stepping/integrator.hpp"

namespace capsim::orch {

/// The linear systems of the stages, (I − γ h_f W) k = r, with W and h_f fixed by the owner's
/// last factor(). Vectors are node-major, 3·#nodes.
class StageSystem {
 public:
  virtual ~StageSystem() = default;
  /// Factorise I − gamma_h·W. Success or why it failed (a singular matrix).
  [[nodiscard]] virtual Status factor(double gamma_h) = 0;
  /// k of (I − γ h_f W) k = r after a successful factor().
  virtual Eigen::VectorXd solve(const Eigen::VectorXd& r) const = 0;
};

/// A Rosenbrock-W method: (I − γhW) k_i = h v(x + Σ α_ij k_j) + hW Σ γ_ij k_j,
/// x_{n+1} = x + Σ b_i k_i, embedded x̂ = x + Σ b̂_i k_i. Stepped in the variables u_i = Σ_j γ_ij k_j
/// (w_method.cpp's Transformed), in which no product with W appears (W = A M⁻¹ H is never
/// formed): only the stage system's solves.
struct WTableau {
  const char* name;
  int stages;
  int order;           ///< of x_{n+1}; the embedded solution has order − 1
  double gamma;        ///< γ_ii
  double alpha[4][4];  ///< strictly lower
  double Gamma[4][4];  ///< lower, diagonal γ
  double b[4], bhat[4];
  /// The scale c of the local W (stage_system.hpp, g_i = c·(−tr(A_ii)/3)/d_i) this method is
  /// stepped with: where it damps the stiff modes and follows their quasi-equilibrium best.
  double local_w_scale;
};

/// ROS2 (header above): γ = 1 + 1/√2, α21 = 1, γ21 = −2γ, b = (1/2, 1/2), b̂ = (1, 0); local W
/// scale kLocalScale (stage_system.hpp).
const WTableau& ros2_tableau();
/// ROS34PW2 (Rang & Angermann 2005, "New Rosenbrock W-methods of order 3 for partial
/// differential algebraic equations of index 1", BIT 45, Table 4.3; the coefficients as in
/// PETSc's TSROSWRA34PW2): 4 stages, order 3 for any W, stiffly accurate and L-stable with the
/// exact Jacobian (R(∞) = 0), embedded order 2. Three new evaluations per step. Local W scale
/// kLocalScaleRos34pw2 (stage_system.hpp).
const WTableau& ros34pw2_tableau();

/// ROS2's γ = 1 + 1/√2 (the L-stable root farther from 0: smaller error constant of the two
/// whose stages stay in [t, t + h]).
inline constexpr double kRos2Gamma = 1.7071067811865475244;

/// The stability function R(z) of ROS2 with W = the exact Jacobian, z = hλ.
double ros2_stability(double z);

/// One step of `method` from (t, X) whose first stage `first` (= f(t, X, …)) is known; `system`
/// is factorised for method.gamma·h_f (any h_f > 0: W-method). finish: as advance(). The
/// result's error_estimate is max over nodes of |(I − γ h_f W)⁻¹ (x_{n+1} − x̂)|, infinite for a
/// refused state; stages = the new evaluations (stages − 1).
StepResult advance_rosw(const WTableau& method, const StageFunction& f, const StageSystem& system, double t, double h,
                        const geo::Points& X, const Stage& first, const StepFinisher& finish = {});

/// advance_rosw with ROS2.
inline StepResult advance_ros2(const StageFunction& f, const StageSystem& system, double t, double h,
                               const geo::Points& X, const Stage& first, const StepFinisher& finish = {}) {
  return advance_rosw(ros2_tableau(), f, system, t, h, X, first, finish);
}

}  // namespace capsim::orch
