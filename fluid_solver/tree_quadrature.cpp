// Treecode far field (see tree_quadrature.hpp).
#include "fluid_solver/tree_quadrature.hpp"

#include <algorithm>
#include <cmath>

namespace capsim::fluid {
namespace {

// Squared distance from c to the nearest of the targets [i0, i1).
double nearest_squared(int i0, int i1, const double* x, const double* y, const double* z, const Eigen::Vector3d& c) {
  double d2 = 1e300;
  for (int i = i0; i < i1; ++i) {
    const double dx = x[i] - c(0), dy = y[i] - c(1), dz = z[i] - c(2);
    d2 = std::min(d2, dx * dx + dy * dy + dz * dz);
  }
  return d2;
}

}  // namespace

TreeQuadrature::TreeQuadrature(const Discretization& d, const PatchLayout& layout, double adaptive_tolerance,
                               const ProxyOptions& options, std::vector<int> target_order, bool single_far)
    : aq_(d, layout, adaptive_tolerance, single_far),
      tree_(layout.num_patches, PatchLayout::kPatchSize, d.num_elements()),
      proxies_(tree_, aq_.level(kProxyLevel).points_per_element(), options),
      target_order_(std::move(target_order)) {
  proxies_.update(aq_.level(kProxyLevel).points());
  update_reach();
}

void TreeQuadrature::update(const Discretization& d) {
  aq_.update(d);
  proxies_.update(aq_.level(kProxyLevel).points());
  update_reach();
}

void TreeQuadrature::update_reach() {
  const auto& nodes = tree_.nodes();
  reach_.assign(nodes.size(), 0.0);
#pragma omp parallel for schedule(dynamic, 16)
  for (int k = 0; k < static_cast<int>(nodes.size()); ++k) {
    const ClusterBox& b = proxies_.box(k);
    if (b.count == 0) continue;
    double cover = 0, rho = 0;
    for (int P = nodes[k].first_patch; P < nodes[k].last_patch; ++P) {
      cover = std::max(cover, (aq_.patch_centre(P) - b.c).norm() + aq_.patch_radius(P));
      rho = std::max(rho, aq_.patch_rho(P));
    }
    reach_[k] = cover + aq_.threshold_2() * rho;
  }
}

void TreeQuadrature::load_single_layer(const geo::Points& q) {
  for (int l = 0; l < 3; ++l) aq_.level(l).load_single_layer(q);
  proxies_.load(aq_.level(kProxyLevel).points());
}

void TreeQuadrature::arrays(SourceArrays out[4]) const {
  aq_.arrays(out);
  out[3] = proxies_.arrays();
}

// Depth-first, left child first: the proxy runs and the direct patch ranges come out in
// increasing patch order (what the tiled sums need of the ranges). A cluster is accepted
// when every target is at least R/θ from its centre, and beyond its reach_.
void TreeQuadrature::select(int i0, int i1, const double* x, const double* y, const double* z,
                            TreeBlockRuns& out) const {
  out.proxies.clear(), out.ranges.clear(), out.stack.assign(1, 0);
  const double theta = proxies_.theta();
  const auto& nodes = tree_.nodes();
  while (!out.stack.empty()) {
    const int k = out.stack.back();
    out.stack.pop_back();
    const ClusterNode& n = nodes[k];
    const ClusterBox& b = proxies_.box(k);
    const double accept = std::max(b.radius / theta, reach_[k]);
    if (b.count > 0 && proxies_.use_proxies() && nearest_squared(i0, i1, x, y, z, b.c) >= accept * accept) {
      out.proxies.push_back({b.offset, b.offset + b.padded, 3});
    } else if (n.leaf() || b.count == 0) {
      if (!out.ranges.empty() && out.ranges.back().second == n.first_patch)
        out.ranges.back().second = n.last_patch;
      else
        out.ranges.emplace_back(n.first_patch, n.last_patch);
    } else {
      out.stack.push_back(n.child[1]);
      out.stack.push_back(n.child[0]);
    }
  }
}

void TreeQuadrature::block_runs(int i0, int i1, const double* x, const double* y, const double* z,
                                TreeBlockRuns& out) const {
  select(i0, i1, x, y, z, out);
  out.pairs.resize(static_cast<size_t>((i1 - i0 + 1) / 2));
  for (int i = i0; i < i1; i += 2) {
    std::vector<SourceRun>& runs = out.pairs[(i - i0) / 2];
    runs.clear();
    const int nt = std::min(2, i1 - i);
    for (const auto& [first, last] : out.ranges) aq_.append_patch_runs(first, last, nt, &x[i], &y[i], &z[i], runs);
  }
}

}  // namespace capsim::fluid
