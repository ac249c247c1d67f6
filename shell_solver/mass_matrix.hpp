// Scalar mass matrix of the CURRENT surface, M_ij = ∫_{S_t} N_i N_j dS (seed Eq. 3.7): the load
// q (#nodes×3) solves M q = ∂W/∂x component by component (3 decoupled systems, one M).
// P1: element matrix A/12 [2 1 1; 1 2 1; 1 1 2]; lumped: A/3 per vertex (row sums) or the mixed
// Voronoi areas. P2: 6×6 element matrices by quadrature on the curved element (no lumping: the
// row sums of P2 vanish at flat-element vertices). Storage: compressed columns (CSC) of the
// UPPER triangle, the pattern fixed by the topology so that the symbolic analysis is done once.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "common/solver_choices.hpp"
#include "geometry/mesh.hpp"
#include "geometry/quadrature/triangle_rule.hpp"
#include "shell_solver/sparse/cholmod_solver.hpp"

namespace capsim::wall {

/// The choice of M (common/solver_choices.hpp; its one mapping is protocol's kMassMatrices):
/// kConsistent, or the diagonals kRowSum (row sums of the consistent M: A_e/3 per vertex) and
/// kVoronoi (mixed Voronoi areas, Meyer et al. 2003: on a mesh inscribed in a sphere the normal
/// load of an inflation is then exact, by the cotangent identity).
using choices::MassMatrix;

/// Whether `mass` is a diagonal (P1 only).
constexpr bool is_lumped(MassMatrix mass) { return mass != MassMatrix::kConsistent; }

/// Upper-triangle CSC pattern of the mass matrix of a mesh with k = 3 or 6 nodes per element,
/// and per element the value slot of each local pair (a, b): slots[k²·e + k·a + b] (symmetric).
struct MassPattern {
  int n = 0;                  ///< #nodes
  int nodes_per_element = 3;  ///< k
  std::vector<int> col_ptr;   ///< n + 1
  std::vector<int> row_ind;   ///< nnz, row indices (sorted within a column)
  std::vector<int> slots;     ///< #elements × k × k
  int nnz() const { return static_cast<int>(row_ind.size()); }
  int slot(int e, int a, int b) const {
    const int k = nodes_per_element;
    return slots[static_cast<size_t>(e) * k * k + k * a + b];
  }
};

/// Pattern from the connectivity `T` (#elements×3 or ×6) on `num_nodes` nodes.
MassPattern make_mass_pattern(const geo::Triangles& T, int num_nodes);

/// P1 consistent mass values (nnz, matching `pattern.row_ind`) at positions `X` (#nodes×3).
/// Deterministic: element areas in parallel, accumulation in element order.
std::vector<double> assemble_consistent_mass(const MassPattern& pattern, const geo::Points& X, const geo::Triangles& T);

/// P2 consistent mass values on the curved elements of X (#nodes×3), T #elements×6, by `rule`.
std::vector<double> assemble_consistent_mass_p2(const MassPattern& pattern, const geo::Points& X,
                                                const geo::Triangles& T, const geo::TriangleRule& rule);

/// Lumped (row-sum) P1 mass: node area A_i = Σ_{e ∋ i} A_e / 3, #nodes.
Eigen::VectorXd assemble_lumped_mass(const geo::Points& X, const geo::Triangles& T);

/// Mixed Voronoi node areas (Meyer, Desbrun, Schröder & Barr 2003, "Discrete
/// differential-geometry operators for triangulated 2-manifolds", Fig. 4): each non-obtuse
/// triangle gives each vertex its circumcentric (Voronoi) part, (|PR|² cot Q + |PQ|² cot R)/8;
/// an obtuse one gives A/2 to the obtuse vertex and A/4 to the others. Σ = area. #nodes.
Eigen::VectorXd assemble_voronoi_mass(const geo::Points& X, const geo::Triangles& T);

/// The diagonal of a lumped `mass` (kRowSum or kVoronoi) at X on P1 T. #nodes.
Eigen::VectorXd assemble_diagonal_mass(MassMatrix mass, const geo::Points& X, const geo::Triangles& T);

/// The load solve of a wall, M(x) q = F (the membrane's Eq. 2.19, the shell's Eq. 3.18a), on a
/// fixed topology: a diagonal M (lumped, P1 only) divides F row by row; the consistent one is
/// assembled on the current surface and factorised by CHOLMOD on a pattern analysed once, here.
/// Not thread-safe: its owner serialises the calls.
class LoadSolver {
 public:
  /// T: #elements×3 (P1) or ×6 (P2: consistent mass only, integrated by `p2_rule`, which must
  /// outlive the solver). Throws std::runtime_error "`owner`: ..." when the analysis fails.
  LoadSolver(const geo::Triangles& T, int num_nodes, MassMatrix mass, const geo::TriangleRule* p2_rule,
             const std::string& owner);
  /// q (#nodes×3) of M(X) q = F; returns "" or the numerical failure (a non-positive lumped node
  /// area, a failed factorisation or solve, a non-finite load). A plain string, not the
  /// orchestrator's Status: shell_solver/ sits below orchestrator/ (scripts/check_layers.py), and
  /// [[nodiscard]] is what keeps a caller from dropping the failure.
  [[nodiscard]] std::string solve(const geo::Points& X, const geo::Points& F, geo::Points& q);

 private:
  geo::Triangles T_;
  MassMatrix mass_;
  const geo::TriangleRule* p2_rule_;
  MassPattern pattern_;
  CholmodSolver cholmod_;
};

/// The consistent mass as a full symmetric Eigen matrix (tests, diagnostics): P1 for 3-column
/// T, P2 (Dunavant degree 6) for 6-column T.
Eigen::SparseMatrix<double> consistent_mass_matrix(const geo::Points& X, const geo::Triangles& T);

}  // namespace capsim::wall
