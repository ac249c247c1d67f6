// Membrane wall (no bending), seed section 2.2 and 3.3: discrete strain energy
// W(x) = Σ_e ∫ w_s dS0 on P1 flat or P2 curved triangles (mesh order 1 or 2), nodal internal force F = ∂W/∂x, and the
// load q solving M q = F with M the consistent mass matrix of the CURRENT surface (Eq. 2.19). Sign convention: q is the
// load exerted BY the fluids ON the wall: an inflated capsule has q pointing outward (q = p n, p = 2T/λ for a sphere,
// Eq. 4.2–4.5). Units: G_s = 1/Ca_s.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "geometry/mesh.hpp"
#include "shell_solver/laws/law.hpp"
#include "shell_solver/mass_matrix.hpp"  // MassMatrix

namespace capsim::wall {

struct MembraneOptions {
  Law law = Law::kNeoHookean;
  double shear_modulus = 1.0;                 ///< G_s (= 1/Ca_s in the dimensionless problem)
  double skalak_c = 1.0;                      ///< C of the Skalak law, > −1/2
  double poisson = 0.5;                       ///< ν_s of the generalized Hooke law, in (−1, 1)
  Wrinkling wrinkling = Wrinkling::kNone;     ///< kTensionField: Pipkin's relaxed energy (membrane_point.hpp)
  MassMatrix mass = MassMatrix::kConsistent;  ///< M of M q = F; the diagonals are P1 only
  int quadrature_degree = 6;                  ///< P2 meshes: Dunavant degree (4, 5, 6) of the energy and mass rules
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// kDeadlineExceeded: an iterative solve (the shell's rotation Newton) was stopped by the
/// caller's deadline; not a numerical outcome.
enum class WallStatus { kOk, kNumericalFailure, kDeadlineExceeded };

struct MembraneResult {
  WallStatus status = WallStatus::kOk;
  std::string message;
  geo::Points load;                     ///< #nodes×3 q, load per unit deformed area
  double energy = 0.0;                  ///< W = Σ ∫ w_s dS0
  double tension_min = 0.0;             ///< min over elements of the smaller principal Cauchy tension
  double tension_max = 0.0;             ///< max over elements of the larger principal Cauchy tension
  Eigen::VectorXd node_tension_min;     ///< #nodes, area-weighted average of element values
  Eigen::VectorXd node_tension_max;     ///< #nodes
  geo::Points internal_force;           ///< #nodes×3 ∂W/∂x (= M q), the elastic nodal force
  Eigen::VectorXd element_tension_min;  ///< #elements T2 (smaller principal Cauchy tension;
                                        ///< P2: min over the element's integration points)
  Eigen::VectorXd element_tension_max;  ///< #elements T1 (P2: max over its points)
  /// Where the wall is compressed, as fractions of the current area: points whose smaller tension is
  /// below −kCompressionTolerance·G_s (plain law) or that are wrinkled or slack (tension-field).
  double compressed_area_fraction = 0.0;
  double wrinkled_area_fraction = 0.0, slack_area_fraction = 0.0;  ///< tension-field; 0 for a plain law
  /// Tension-field only (empty for a plain law): per node the wrinkled and slack fractions of the
  /// area of its elements, and the direction of the wrinkles' crests (the taut direction, #nodes×3,
  /// unit, the wrinkled-area-weighted mean line of its elements; zero where none is wrinkled).
  Eigen::VectorXd node_wrinkled, node_slack;
  geo::Points node_wrinkle_direction;
};

class MembraneSolver {
 public:
  MembraneSolver(const geo::Mesh& reference, const MembraneOptions& options);
  ~MembraneSolver();
  MembraneSolver(MembraneSolver&&) noexcept;
  MembraneSolver& operator=(MembraneSolver&&) noexcept;

  /// Loads at positions X (#nodes×3). Throws std::invalid_argument on wrong sizes.
  /// Non-finite positions, a degenerate element or a failed factorisation give
  /// status = kNumericalFailure with a message. Thread-safe (calls are serialised), and the
  /// result does not depend on the OpenMP thread count.
  MembraneResult evaluate(const geo::Points& X) const;

  const MembraneOptions& options() const;
  int num_nodes() const;
  int num_elements() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace capsim::wall
