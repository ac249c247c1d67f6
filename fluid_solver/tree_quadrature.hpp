// Treecode far field (QuadratureMode::kTree): the distance-adaptive quadrature
// (adaptive_quadrature.hpp) for the patches near a block of targets, and the proxies of
// whole clusters of patches (treecode/proxy_sources.hpp) for the clusters that are far from
// every target of the block: |x − c_box| ≥ R_box/θ for every target x (R_box the half
// diagonal of the cluster's box), and far enough that the adaptive rule takes 3 points on
// every patch of the cluster. The proxies interpolate those 3-point sources, so the tree
// differs from kAdaptive by the interpolation error alone, and the far field costs
// O(log N) proxy sets per target instead of O(N) points.
// Only the single layer (seed Eq. 2.64) uses the proxies; the double layer (λ ≠ 1) keeps the
// adaptive rule (adaptive()).
#pragma once

#include <utility>
#include <vector>

#include "fluid_solver/adaptive_quadrature.hpp"
#include "fluid_solver/treecode/cluster_tree.hpp"
#include "fluid_solver/treecode/proxy_sources.hpp"

namespace capsim::fluid {

/// Per-thread lists of one target block: the runs of each target pair (levels 0-2) and the
/// proxy runs (level 3) shared by the whole block.
struct TreeBlockRuns {
  std::vector<std::vector<SourceRun>> pairs;
  std::vector<SourceRun> proxies;
  std::vector<std::pair<int, int>> ranges;  ///< patch ranges summed directly
  std::vector<int> stack;
};

class TreeQuadrature {
 public:
  /// The proxies interpolate level 2 (3 points per element) of the adaptive quadrature.
  static constexpr int kProxyLevel = 2;
  /// target_order: the targets (nodes) in the order the target blocks take them, a Morton
  /// order of the reference nodes (morton_order), so that each block is compact.
  /// single_far: as AdaptiveQuadrature's (the proxies stay double).
  TreeQuadrature(const Discretization& d, const PatchLayout& layout, double adaptive_tolerance,
                 const ProxyOptions& options, std::vector<int> target_order, bool single_far = false);
  TreeQuadrature(const TreeQuadrature&) = delete;  // proxies_ points into tree_
  TreeQuadrature& operator=(const TreeQuadrature&) = delete;
  /// New positions of the same wall.
  void update(const Discretization& d);
  /// f = w q on the levels and the proxy weights. q: #nodes×3.
  void load_single_layer(const geo::Points& q);

  AdaptiveQuadrature& adaptive() { return aq_; }
  const AdaptiveQuadrature& adaptive() const { return aq_; }
  /// Levels 0-2 (the adaptive rules) and 3 (the proxies).
  void arrays(SourceArrays out[4]) const;
  /// The lists of the (ordered) targets [i0, i1) (coordinates x, y, z of all targets), i0 even.
  void block_runs(int i0, int i1, const double* x, const double* y, const double* z, TreeBlockRuns& out) const;
  const ProxySources& proxies() const { return proxies_; }
  const std::vector<int>& target_order() const { return target_order_; }
  const ClusterTree& tree() const { return tree_; }

 private:
  AdaptiveQuadrature aq_;
  ClusterTree tree_;
  ProxySources proxies_;
  std::vector<int> target_order_;
  /// Per node: the distance from its box centre beyond which the adaptive rule takes 3
  /// points on all its patches (patch bounding spheres + threshold_2 × element radius).
  std::vector<double> reach_;
  void update_reach();
  void select(int i0, int i1, const double* x, const double* y, const double* z, TreeBlockRuns& out) const;
};

}  // namespace capsim::fluid
