// Double-layer potential at the nodes (see double_layer.hpp).
#include "fluid_solver/double_layer.hpp"

#include <algorithm>
#include <numbers>

#include "fluid_solver/kernels/stokeslet_batch.hpp"
#include "fluid_solver/target_blocks.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid {

namespace {

void add_near_double_layer(const NearField& nf, const geo::Points& v, const geo::Points& vt, int i, geo::Points& out) {
  double s0 = 0, s1 = 0, s2 = 0;
  for (const NearEntry& en : nf.target[i]) {
    const auto& K = en.K;
    const int a = en.node;
    const double d0 = v(a, 0) - vt(i, 0), d1 = v(a, 1) - vt(i, 1), d2 = v(a, 2) - vt(i, 2);
    s0 += K[0] * d0 + K[3] * d1 + K[5] * d2;
    s1 += K[3] * d0 + K[1] * d1 + K[4] * d2;
    s2 += K[5] * d0 + K[4] * d1 + K[2] * d2;
  }
  out(i, 0) += s0, out(i, 1) += s1, out(i, 2) += s2;
}

}  // namespace

geo::Points apply_double_layer(AdaptiveQuadrature& aq, const NearField& nf, const geo::Points& X, const geo::Points& v,
                               bool subtract) {
  for (int l = 0; l < 3; ++l) aq.level(l).load_velocity(v);
  SourceArrays L[3];
  aq.arrays(L);
  const int nn = static_cast<int>(X.rows());
  const TargetArrays t(X);
  const geo::Points vt = subtract ? v : geo::Points(geo::Points::Zero(nn, 3));
  geo::Points out = geo::Points::Zero(nn, 3);
  std::ptrdiff_t tile[3];
  aq.tile_points(tile);
  using Runs = std::vector<std::vector<SourceRun>>;
  for_each_target_block<Runs>(nn, [&](Runs& scratch, int i0, int i1) {
    const std::vector<SourceRun>* runs = aq.block_runs(i0, i1, t.x.data(), t.y.data(), t.z.data(), scratch);
    sum_double_layer_runs_tiled(i1 - i0, &t.x[i0], &t.y[i0], &t.z[i0], vt.data() + 3 * i0, L, runs, tile,
                                out.data() + 3 * i0);
    for (int i = i0; i < i1; ++i) add_near_double_layer(nf, v, vt, i, out);
  });
  return out;
}

geo::Points apply_double_layer(SurfaceQuadrature& sq, const NearField& nf, const geo::Points& X, const geo::Points& v,
                               bool subtract) {
  sq.load_velocity(v);
  const int nn = static_cast<int>(X.rows());
  const TargetArrays t(X);
  const geo::Points vt = subtract ? v : geo::Points(geo::Points::Zero(nn, 3));
  geo::Points out = geo::Points::Zero(nn, 3);
  const PointArrays& p = sq.points();
  for_each_target_block<NoScratch>(nn, [&](NoScratch&, int i0, int i1) {
    sum_double_layer(i1 - i0, &t.x[i0], &t.y[i0], &t.z[i0], vt.data() + 3 * i0, p.size(), p.x.data(), p.y.data(),
                     p.z.data(), p.ax.data(), p.ay.data(), p.az.data(), p.bx.data(), p.by.data(), p.bz.data(),
                     out.data() + 3 * i0);
    for (int i = i0; i < i1; ++i) add_near_double_layer(nf, v, vt, i, out);
  });
  return out;
}

std::vector<Eigen::Matrix3d> double_layer_identity(const geo::Mesh& mesh, const NearFieldOptions& options) {
  NearFieldOptions o = options;
  o.double_layer = true;
  const geo::TriangleRule rule = geo::dunavant(6);
  const Discretization d{mesh.X, mesh.T, mesh.order, mesh.T, mesh.order};
  SurfaceQuadrature sq(d, rule);
  const geo::NodeIncidence inc(mesh.T, mesh.num_nodes());
  const NearField nf = build_near_field(d, mesh.X, inc, rule, o);
  const int nn = mesh.num_nodes();
  std::vector<Eigen::Matrix3d> D(nn, Eigen::Matrix3d::Zero());
  for (int c = 0; c < 3; ++c) {
    geo::Points e = geo::Points::Zero(nn, 3);
    e.col(c).setOnes();
    // Row c of ∫ K·n: (e_c·K·n)_j = ∫ K_cjk n_k.
    const geo::Points r = apply_double_layer(sq, nf, mesh.X, e, /*subtract=*/false);
    for (int i = 0; i < nn; ++i) D[i].row(c) = -r.row(i) / (4.0 * std::numbers::pi);
  }
  return D;
}

}  // namespace capsim::fluid
