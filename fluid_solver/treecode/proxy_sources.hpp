// Proxy sources of the treecode far field (QuadratureMode::kTree): the single layer of a
// cluster of quadrature sources y_p with weights f_p = w_p q(y_p) (seed Eq. 2.64),
//   s(x) = Σ_p J(y_p − x) f_p,
// is replaced, for targets x far enough from the cluster, by the single layer of proxies s_K
// on a tensor Chebyshev grid (chebyshev.hpp) spanning the cluster's box,
//   s(x) ≈ Σ_K J(s_K − x) F_K,   F_K = Σ_p L_K(y_p) f_p,
// i.e. by interpolating the kernel in y (a barycentric Lagrange treecode). The box is
// oriented along the principal axes of the cluster's sources; its degree per axis, up to
// `degree`, is chosen so that every axis reaches the interpolation error of the widest one at
// the acceptance distance R/θ (R the half diagonal of the box): a cluster on the wall is thin
// along its normal and needs few points there. A parent's weights are interpolated from its
// children's proxies (exact up to the children's interpolation error), or from the sources of
// a child too small to have proxies. Proxy sets are padded to kBatchPad with zero weights far
// away, so the batch kernels (stokeslet_batch.hpp) sum them as ordinary sources.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "fluid_solver/kernels/stokeslet_batch.hpp"
#include "fluid_solver/surface_quadrature.hpp"
#include "fluid_solver/treecode/cluster_tree.hpp"

namespace capsim::fluid {

struct ProxyOptions {
  int degree = 7;      ///< largest Chebyshev degree per axis, in [1, kMaxChebyshevDegree]
  double theta = 0.5;  ///< acceptance: distance from the box centre ≥ R/θ, θ in (0, 1)
  /// false: no cluster is accepted, every source is summed directly in the tree's target
  /// order (the reference against which the tests measure the interpolation error).
  bool use_proxies = true;
};

/// Oriented box of one cluster and the place of its proxies in the flat arrays.
struct ClusterBox {
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();  ///< columns: the box axes
  Eigen::Vector3d c = Eigen::Vector3d::Zero();      ///< centre
  Eigen::Vector3d a = Eigen::Vector3d::Zero();      ///< half-extents along the axes
  double radius = 0.0;                              ///< |a|
  int n[3] = {0, 0, 0};                             ///< degree per axis
  int count = 0;                                    ///< proxies ∏(n_d + 1); 0 = none
  std::ptrdiff_t offset = 0, padded = 0;            ///< slots [offset, offset + padded)
};

class ProxySources {
 public:
  ProxySources() = default;
  /// `points_per_element`: the source rule the proxies interpolate (slots × G points).
  ProxySources(const ClusterTree& tree, int points_per_element, const ProxyOptions& options);

  /// Boxes, degrees and proxy positions for the source positions of `src` (slot-major).
  void update(const PointArrays& src);
  /// Proxy weights F_K from the single-layer weights f = (src.ax, ay, az) (after update()).
  void load(const PointArrays& src);

  const ClusterBox& box(int node) const { return boxes_[node]; }
  double theta() const { return options_.theta; }
  bool use_proxies() const { return options_.use_proxies; }
  /// The flat proxy arrays as one source level (positions, F in a*; b* unused).
  SourceArrays arrays() const;
  std::ptrdiff_t total_size() const { return static_cast<std::ptrdiff_t>(x_.size()); }

 private:
  const ClusterTree* tree_ = nullptr;
  int G_ = 0;
  ProxyOptions options_;
  std::vector<ClusterBox> boxes_;
  std::vector<double> x_, y_, z_, fx_, fy_, fz_;
  std::vector<std::vector<double>> t_;  ///< Chebyshev points per degree
  void fit_box(int k, const PointArrays& src);
  void write_positions(int k);
  void load_node(int k, const PointArrays& src, std::vector<double>& W) const;
};

}  // namespace capsim::fluid
