// Proxy sources of the treecode (see proxy_sources.hpp).
#include "fluid_solver/treecode/proxy_sources.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fluid_solver/treecode/chebyshev.hpp"

namespace capsim::fluid {
namespace {

constexpr double kFar = 1e8;  // position of the padding proxies (zero weights)

// One input set of a node: n points (x, y, z) with weights (fx, fy, fz).
struct Inputs {
  std::ptrdiff_t n;
  const double *x, *y, *z, *fx, *fy, *fz;
};

// The inputs of node k: each child's proxies when it has them, else its sources; a leaf's
// own sources.
template <class Fn>
void for_each_input(const ClusterTree& tree, const std::vector<ClusterBox>& boxes, int k, int G, const PointArrays& src,
                    const std::vector<double>* proxy[6], Fn&& fn) {
  auto sources = [&](const ClusterNode& n) {
    const std::ptrdiff_t b = std::ptrdiff_t(n.first_slot) * G, e = std::ptrdiff_t(n.last_slot) * G;
    fn(Inputs{e - b, &src.x[b], &src.y[b], &src.z[b], &src.ax[b], &src.ay[b], &src.az[b]});
  };
  const ClusterNode& node = tree.nodes()[k];
  if (node.leaf()) return sources(node);
  for (int c : node.child) {
    const ClusterBox& cb = boxes[c];
    if (cb.count == 0) {
      sources(tree.nodes()[c]);
      continue;
    }
    const std::ptrdiff_t o = cb.offset;
    fn(Inputs{cb.count, &(*proxy[0])[o], &(*proxy[1])[o], &(*proxy[2])[o], &(*proxy[3])[o], &(*proxy[4])[o],
              &(*proxy[5])[o]});
  }
}

// Local coordinates in [−1, 1] of y in box b, axis d.
inline double local(const ClusterBox& b, int d, const Eigen::Vector3d& y) {
  if (b.a(d) <= 0.0) return 0.0;
  const double u = b.Q.col(d).dot(y - b.c) / b.a(d);
  return std::clamp(u, -1.0, 1.0);
}

// Degree per axis: the widest axis gets `degree`, every other axis the least degree whose
// error ρ_d^−n_d at the acceptance distance D = R/θ reaches the widest one's ρ_max^−degree
// (bernstein_rho; a cluster on the wall is thin along its normal).
void choose_degrees(ClusterBox& b, const ProxyOptions& o) {
  const double R = b.a.norm(), amax = b.a.maxCoeff();
  b.radius = R;
  const double D = R / o.theta;
  const double log_rho = std::log(bernstein_rho(D / amax));
  for (int d = 0; d < 3; ++d) {
    if (!(b.a(d) > 1e-12 * R)) {
      b.n[d] = 0;
      continue;
    }
    const double ratio = log_rho / std::log(bernstein_rho(D / b.a(d)));
    b.n[d] = std::clamp(static_cast<int>(std::ceil(o.degree * ratio - 1e-9)), 1, o.degree);
  }
  b.count = (b.n[0] + 1) * (b.n[1] + 1) * (b.n[2] + 1);
}

// F += Σ_p L_K(y_p) f_p for the inputs, F: count×3 (proxy K = (i0 N1 + i1) N2 + i2), by
// chunks: B(i0, p) = l0(u0_p), C(p, (i1 N2 + i2)·3 + k) = l1(u1_p) l2(u2_p) f_p,k, F += B C.
void anterpolate(const ClusterBox& b, const std::vector<std::vector<double>>& t, const Inputs& in,
                 Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& F) {
  const int N0 = b.n[0] + 1, N1 = b.n[1] + 1, N2 = b.n[2] + 1;
  constexpr int kChunk = 128;
  Eigen::MatrixXd B(N0, kChunk);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(kChunk, N1 * N2 * 3);
  double l0[kMaxChebyshevDegree + 1], l1[kMaxChebyshevDegree + 1], l2[kMaxChebyshevDegree + 1];
  for (std::ptrdiff_t p0 = 0; p0 < in.n; p0 += kChunk) {
    const int m = static_cast<int>(std::min<std::ptrdiff_t>(kChunk, in.n - p0));
    for (int j = 0; j < m; ++j) {
      const std::ptrdiff_t p = p0 + j;
      const Eigen::Vector3d y(in.x[p], in.y[p], in.z[p]);
      chebyshev_basis(b.n[0], t[b.n[0]].data(), local(b, 0, y), l0);
      chebyshev_basis(b.n[1], t[b.n[1]].data(), local(b, 1, y), l1);
      chebyshev_basis(b.n[2], t[b.n[2]].data(), local(b, 2, y), l2);
      for (int i = 0; i < N0; ++i) B(i, j) = l0[i];
      double* row = C.row(j).data();
      for (int i1 = 0; i1 < N1; ++i1)
        for (int i2 = 0; i2 < N2; ++i2) {
          const double w = l1[i1] * l2[i2];
          double* c = row + (i1 * N2 + i2) * 3;
          c[0] = w * in.fx[p], c[1] = w * in.fy[p], c[2] = w * in.fz[p];
        }
    }
    F.noalias() += B.leftCols(m) * C.topRows(m);
  }
}

}  // namespace

ProxySources::ProxySources(const ClusterTree& tree, int points_per_element, const ProxyOptions& options)
    : tree_(&tree), G_(points_per_element), options_(options) {
  if (options.degree < 1 || options.degree > kMaxChebyshevDegree)
    throw std::invalid_argument("ProxySources: degree must be in [1, 16]");
  if (!(options.theta > 0.0 && options.theta < 1.0))
    throw std::invalid_argument("ProxySources: theta must be in (0, 1)");
  t_.resize(kMaxChebyshevDegree + 1);
  for (int n = 0; n <= kMaxChebyshevDegree; ++n) {
    t_[n].resize(n + 1);
    chebyshev_points(n, t_[n].data());
  }
  boxes_.resize(tree.nodes().size());
}

SourceArrays ProxySources::arrays() const {
  return {x_.data(), y_.data(), z_.data(), fx_.data(), fy_.data(), fz_.data(), nullptr, nullptr, nullptr};
}

void ProxySources::fit_box(int k, const PointArrays& src) {
  const ClusterNode& node = tree_->nodes()[k];
  ClusterBox& b = boxes_[k];
  b = ClusterBox();
  const std::ptrdiff_t sb = std::ptrdiff_t(node.first_slot) * G_, se = std::ptrdiff_t(node.last_slot) * G_;
  if (se - sb < 2 * kBatchPad) return;  // never cheaper than its sources
  // Frame: the principal axes of the sources.
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (std::ptrdiff_t p = sb; p < se; ++p) {
    const Eigen::Vector3d y(src.x[p], src.y[p], src.z[p]);
    c0 += y;
    M.noalias() += y * y.transpose();
  }
  c0 /= double(se - sb);
  const Eigen::Matrix3d cov = M / double(se - sb) - c0 * c0.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  b.Q = es.eigenvectors();
  // Extents over the inputs: sources, or the corners of a child's box (its grid lies inside).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  auto extend = [&](const Eigen::Vector3d& y) {
    const Eigen::Vector3d u = b.Q.transpose() * (y - c0);
    lo = lo.cwiseMin(u), hi = hi.cwiseMax(u);
  };
  auto extend_range = [&](const ClusterNode& n) {
    for (std::ptrdiff_t p = std::ptrdiff_t(n.first_slot) * G_; p < std::ptrdiff_t(n.last_slot) * G_; ++p)
      extend(Eigen::Vector3d(src.x[p], src.y[p], src.z[p]));
  };
  if (node.leaf()) extend_range(node);
  for (int c : node.child) {
    if (c < 0) continue;
    const ClusterBox& cb = boxes_[c];
    if (cb.count == 0) {
      extend_range(tree_->nodes()[c]);
      continue;
    }
    for (int corner = 0; corner < 8; ++corner) {
      Eigen::Vector3d s;
      for (int d = 0; d < 3; ++d) s(d) = (corner >> d & 1) ? cb.a(d) : -cb.a(d);
      extend(cb.c + cb.Q * s);
    }
  }
  b.a = (hi - lo) / 2;
  b.c = c0 + b.Q * ((hi + lo) / 2);
  choose_degrees(b, options_);
  b.padded = (b.count + kBatchPad - 1) / kBatchPad * kBatchPad;
  if (b.padded >= se - sb) b.count = 0, b.padded = 0;  // its sources are cheaper
}

void ProxySources::write_positions(int k) {
  const ClusterBox& b = boxes_[k];
  const int N1 = b.n[1] + 1, N2 = b.n[2] + 1;
  for (int K = 0; K < b.count; ++K) {
    const int i0 = K / (N1 * N2), i1 = K / N2 % N1, i2 = K % N2;
    const Eigen::Vector3d u(b.a(0) * t_[b.n[0]][i0], b.a(1) * t_[b.n[1]][i1], b.a(2) * t_[b.n[2]][i2]);
    const Eigen::Vector3d s = b.c + b.Q * u;
    x_[b.offset + K] = s(0), y_[b.offset + K] = s(1), z_[b.offset + K] = s(2);
  }
}

void ProxySources::update(const PointArrays& src) {
  const auto& depth = tree_->by_depth();
  for (int d = static_cast<int>(depth.size()) - 1; d >= 0; --d) {
    const std::vector<int>& ks = depth[d];
#pragma omp parallel for schedule(dynamic, 4)
    for (int i = 0; i < static_cast<int>(ks.size()); ++i) fit_box(ks[i], src);
  }
  std::ptrdiff_t offset = 0;
  for (ClusterBox& b : boxes_) b.offset = offset, offset += b.padded;
  for (auto* a : {&x_, &y_, &z_}) a->assign(offset, kFar);
  for (auto* a : {&fx_, &fy_, &fz_}) a->assign(offset, 0.0);
#pragma omp parallel for schedule(dynamic, 16)
  for (int k = 0; k < static_cast<int>(boxes_.size()); ++k) write_positions(k);
}

void ProxySources::load_node(int k, const PointArrays& src, std::vector<double>& W) const {
  const ClusterBox& b = boxes_[k];
  if (b.count == 0) return;
  const int N0 = b.n[0] + 1, rest = b.count / N0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> F =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(N0, rest * 3);
  const std::vector<double>* proxy[6] = {&x_, &y_, &z_, &fx_, &fy_, &fz_};
  for_each_input(*tree_, boxes_, k, G_, src, proxy, [&](const Inputs& in) { anterpolate(b, t_, in, F); });
  W.assign(F.data(), F.data() + F.size());
}

void ProxySources::load(const PointArrays& src) {
  const auto& depth = tree_->by_depth();
  for (int d = static_cast<int>(depth.size()) - 1; d >= 0; --d) {
    const std::vector<int>& ks = depth[d];
#pragma omp parallel
    {
      std::vector<double> W;
#pragma omp for schedule(dynamic, 2)
      for (int i = 0; i < static_cast<int>(ks.size()); ++i) {
        const int k = ks[i];
        const ClusterBox& b = boxes_[k];
        if (b.count == 0) continue;
        load_node(k, src, W);
        for (int K = 0; K < b.count; ++K)
          fx_[b.offset + K] = W[3 * K], fy_[b.offset + K] = W[3 * K + 1], fz_[b.offset + K] = W[3 * K + 2];
      }
    }
  }
}

}  // namespace capsim::fluid
