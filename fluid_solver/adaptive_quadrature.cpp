// Distance-adaptive regular quadrature (see adaptive_quadrature.hpp).
#include "fluid_solver/adaptive_quadrature.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "fluid_solver/target_blocks.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid {
namespace {

std::uint64_t spread_bits(std::uint64_t v) {  // 21 bits → every third bit
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::vector<int> morton_order(const std::vector<Eigen::Vector3d>& c) {
  const int n = static_cast<int>(c.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector3d& p : c) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double span = std::max((hi - lo).maxCoeff(), 1e-300);
  std::vector<std::uint64_t> key(n);
  for (int e = 0; e < n; ++e) {
    std::uint64_t k = 0;
    for (int a = 0; a < 3; ++a) {
      const auto q = static_cast<std::uint64_t>((c[e](a) - lo(a)) / span * 1048575.0);
      k |= spread_bits(q) << a;
    }
    key[e] = k;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  return order;
}

PatchLayout::PatchLayout(const geo::Points& X, const geo::Triangles& T) {
  const int ne = static_cast<int>(T.rows());
  std::vector<Eigen::Vector3d> c(ne);
  for (int e = 0; e < ne; ++e) c[e] = (X.row(T(e, 0)) + X.row(T(e, 1)) + X.row(T(e, 2))).transpose() / 3.0;
  element_order = morton_order(c);
  num_patches = (ne + kPatchSize - 1) / kPatchSize;
}

AdaptiveQuadrature::AdaptiveQuadrature(const Discretization& d, const PatchLayout& layout, double tolerance,
                                       bool single_far)
    : layout_(layout), num_elements_(d.num_elements()) {
  levels_.reserve(3);
  for (int degree : {6, 4, 2}) levels_.emplace_back(d, geo::dunavant(degree), &layout.element_order);
  // Far levels only: their sources are ≥ t6 element radii beyond the patch's bounding sphere,
  // so float positions keep ~1e-6 of r; the 12-point level holds the near and singular elements.
  if (single_far)
    for (int l = 1; l < 3; ++l) levels_[l].keep_single(d);
  t6_ = std::max(2.5, 4.0 * std::pow(1.3e-5 / tolerance, 1.0 / 4.5));
  t2_ = std::max(t6_, 8.0 * std::pow(8e-5 / tolerance, 1.0 / 2.26));
  update_patches(d);
}

void AdaptiveQuadrature::update(const Discretization& d) {
  pair_runs_valid_ = false;
  for (auto& l : levels_) l.update(d);
  update_patches(d);
}

void AdaptiveQuadrature::update_patches(const Discretization& d) {
  const PatchLayout& layout = layout_;
  const int np = layout.num_patches, mg = 3 * d.geo_order;
  centre_.assign(np, Eigen::Vector3d::Zero());
  radius_.assign(np, 0.0);
  rho_.assign(np, 0.0);
  std::vector<Eigen::Vector3d> ce(num_elements_);
  std::vector<double> re(num_elements_);
  for (int slot = 0; slot < num_elements_; ++slot) {
    const int e = layout.element_order[slot];
    const ElementMap map(d, e);
    ce[slot] = map.position(1.0 / 3, 1.0 / 3);
    double r = 0;
    for (int a = 0; a < mg; ++a) r = std::max(r, (d.Xg.row(d.Tg(e, a)).transpose() - ce[slot]).norm());
    re[slot] = r;
  }
  cx_.resize(np), cy_.resize(np), cz_.resize(np);
  for (int P = 0; P < np; ++P) {
    const int b = P * PatchLayout::kPatchSize, en = std::min(num_elements_, b + PatchLayout::kPatchSize);
    for (int s = b; s < en; ++s) centre_[P] += ce[s];
    centre_[P] /= double(en - b);
    for (int s = b; s < en; ++s) {
      radius_[P] = std::max(radius_[P], (ce[s] - centre_[P]).norm() + re[s]);
      rho_[P] = std::max(rho_[P], re[s]);
    }
    cx_[P] = centre_[P](0), cy_[P] = centre_[P](1), cz_[P] = centre_[P](2);
  }
}

void AdaptiveQuadrature::arrays(SourceArrays out[3]) const {
  for (int l = 0; l < 3; ++l) {
    const PointArrays& p = levels_[l].points();
    out[l] = {p.x.data(),  p.y.data(),  p.z.data(),  p.ax.data(), p.ay.data(),
              p.az.data(), p.bx.data(), p.by.data(), p.bz.data()};
    if (!levels_[l].single()) continue;
    out[l].sx = p.sx.data(), out[l].sy = p.sy.data(), out[l].sz = p.sz.data();
    out[l].sax = p.sax.data(), out[l].say = p.say.data(), out[l].saz = p.saz.data();
    for (int c = 0; c < 3; ++c) out[l].origin[c] = p.origin[c];
  }
}

long AdaptiveQuadrature::runs_for(int nt, const double* tx, const double* ty, const double* tz,
                                  std::vector<SourceRun>& runs) const {
  runs.clear();
  return append_patch_runs(0, layout_.num_patches, nt, tx, ty, tz, runs);
}

long AdaptiveQuadrature::append_patch_runs(int first, int last, int nt, const double* tx, const double* ty,
                                           const double* tz, std::vector<SourceRun>& runs) const {
  const double* cx = cx_.data();
  const double* cy = cy_.data();
  const double* cz = cz_.data();
  const double* radius = radius_.data();
  const double* rho = rho_.data();
  const double t6 = t6_, t2 = t2_;
  long points = 0;
  // Levels of a chunk of patches in one vectorised pass, then the runs.
  constexpr int kChunk = 256;
  int level[kChunk];
  for (int P0 = first; P0 < last; P0 += kChunk) {
    const int n = std::min(kChunk, last - P0);
    // min over the targets of the distance = sqrt of the min of the squares (sqrt is monotone
    // and correctly rounded, so this is bitwise the same)
    const double x0 = tx[0], y0 = ty[0], z0 = tz[0];
    const double x1 = tx[nt - 1], y1 = ty[nt - 1], z1 = tz[nt - 1];
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const int P = P0 + k;
      const double ax = x0 - cx[P], ay = y0 - cy[P], az = z0 - cz[P];
      const double bx = x1 - cx[P], by = y1 - cy[P], bz = z1 - cz[P];
      const double d2 = std::min(ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz);
      const double d = std::sqrt(d2) - radius[P];
      level[k] = d < t6 * rho[P] ? 0 : (d < t2 * rho[P] ? 1 : 2);
    }
    for (int k = 0; k < n; ++k) {
      const int P = P0 + k, l = level[k];
      const int G = levels_[l].points_per_element();
      const std::ptrdiff_t b = std::ptrdiff_t(P) * PatchLayout::kPatchSize * G;
      std::ptrdiff_t e = std::ptrdiff_t(std::min(num_elements_, (P + 1) * PatchLayout::kPatchSize)) * G;
      e = (e + kBatchPad - 1) / kBatchPad * kBatchPad;  // only the last patch can be partial
      if (!runs.empty() && runs.back().level == l && runs.back().end == b)
        runs.back().end = e;
      else
        runs.push_back({b, e, l});
      points += e - b;
    }
  }
  return points;
}

}  // namespace capsim::fluid

namespace capsim::fluid {

void AdaptiveQuadrature::cache_runs(const geo::Points& X) {
  const int nn = static_cast<int>(X.rows());
  const TargetArrays t(X);
  pair_runs_.resize((nn + 1) / 2);
#pragma omp parallel for schedule(dynamic, 8)
  for (int p = 0; p < (nn + 1) / 2; ++p) {
    const int i = 2 * p;
    runs_for(std::min(2, nn - i), &t.x[i], &t.y[i], &t.z[i], pair_runs_[p]);
  }
  pair_runs_valid_ = true;
}

}  // namespace capsim::fluid
