// Test stub for the wall side: linear springs on the mesh edges (rest length = reference
// length, stiffness k = G_s). Energy W = Σ_edges k/2 (|x_i − x_j| − L_ij)², nodal force
// F = ∂W/∂x, load q_i = F_i / A_i with A_i the lumped (one third of the adjacent triangles)
// current area — the same sign convention as the membrane (q by the fluids on the wall).
// Not a physical membrane model: it exists so the coupled machinery can be tested.
#pragma once

#include <utility>
#include <vector>

#include "geometry/mesh.hpp"

namespace capsim::wall {

struct SpringResult {
  geo::Points load;  ///< #nodes×3
  double energy = 0.0;
  double tension_min = 0.0;  ///< min over edges of k (|x_i − x_j| − L_ij)
  double tension_max = 0.0;
};

class EdgeSprings {
 public:
  EdgeSprings(const geo::Mesh& reference, double stiffness);
  SpringResult evaluate(const geo::Points& X) const;

 private:
  geo::Triangles T_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<double> rest_;
  double k_;
};

}  // namespace capsim::wall
