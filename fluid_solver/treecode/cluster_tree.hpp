// Binary tree of clusters over the Morton-ordered patches of the adaptive quadrature
// (adaptive_quadrature.hpp): node k holds the patches [first_patch, last_patch), i.e. the
// element slots [first_slot, last_slot), halved at every level down to single patches. Since
// the patches follow the Morton order of the element centroids, every node is a spatially
// compact, contiguous range of the quadrature arrays. Fixed per topology.
#pragma once

#include <vector>

namespace capsim::fluid {

struct ClusterNode {
  int first_patch = 0, last_patch = 0;  ///< patches [first_patch, last_patch)
  int first_slot = 0, last_slot = 0;    ///< element slots [first_slot, last_slot)
  int child[2] = {-1, -1};              ///< −1: a leaf (one patch)
  int depth = 0;
  bool leaf() const { return child[0] < 0; }
};

class ClusterTree {
 public:
  ClusterTree() = default;
  /// num_patches patches of patch_size element slots, num_elements slots in all.
  ClusterTree(int num_patches, int patch_size, int num_elements);

  const std::vector<ClusterNode>& nodes() const { return nodes_; }
  /// Node indices per depth (0 = the root).
  const std::vector<std::vector<int>>& by_depth() const { return by_depth_; }

 private:
  std::vector<ClusterNode> nodes_;
  std::vector<std::vector<int>> by_depth_;
  int split(int first, int last, int depth, int patch_size, int num_elements);
};

}  // namespace capsim::fluid
