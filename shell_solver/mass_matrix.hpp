// Scalar mass matrix of the CURRENT surface, M_ij = ∫_{S_t} N_i N_j dS (seed Eq. 3.7): the load
// q (#nodes×3) solves M q = ∂W/∂x component by component (3 decoupled systems, one M).
// P1: element matrix A/12 [2 1 1; 1 2 1; 1 1 2]; lumped: A/3 per vertex (row sums) or the mixed
// Voronoi areas. P2: 6×6 element matrices by quadrature on the curved element (no lumping: the
// row sums of P2 vanish at flat-element vertices). Storage: compressed columns (CSC) of the
// UPPER triangle, the pattern fixed by the topology so that the symbolic analysis is done once.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "geometry/mesh.hpp"
#include "geometry/quadrature/triangle_rule.hpp"

namespace capsim::wall {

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

/// The consistent mass as a full symmetric Eigen matrix (tests, diagnostics): P1 for 3-column
/// T, P2 (Dunavant degree 6) for 6-column T.
Eigen::SparseMatrix<double> consistent_mass_matrix(const geo::Points& X, const geo::Triangles& T);

}  // namespace capsim::wall
