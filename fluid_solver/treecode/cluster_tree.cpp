// Binary cluster tree over the patches (see cluster_tree.hpp).
#include "fluid_solver/treecode/cluster_tree.hpp"

#include <algorithm>
#include <stdexcept>

namespace capsim::fluid {

ClusterTree::ClusterTree(int num_patches, int patch_size, int num_elements) {
  if (num_patches < 1 || patch_size < 1) throw std::invalid_argument("ClusterTree: need at least one patch");
  nodes_.reserve(2 * static_cast<std::size_t>(num_patches));
  split(0, num_patches, 0, patch_size, num_elements);
}

int ClusterTree::split(int first, int last, int depth, int patch_size, int num_elements) {
  const int k = static_cast<int>(nodes_.size());
  ClusterNode n;
  n.first_patch = first, n.last_patch = last, n.depth = depth;
  n.first_slot = first * patch_size;
  n.last_slot = std::min(num_elements, last * patch_size);
  nodes_.push_back(n);
  if (static_cast<int>(by_depth_.size()) <= depth) by_depth_.resize(depth + 1);
  by_depth_[depth].push_back(k);
  if (last - first > 1) {
    const int mid = first + (last - first) / 2;
    const int left = split(first, mid, depth + 1, patch_size, num_elements);
    const int right = split(mid, last, depth + 1, patch_size, num_elements);
    nodes_[k].child[0] = left, nodes_[k].child[1] = right;
  }
  return k;
}

}  // namespace capsim::fluid
