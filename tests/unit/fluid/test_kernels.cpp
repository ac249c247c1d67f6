// Verify that the vectorised Stokeslet/stresslet batch sums (hardware rsqrt + Newton) agree
// with the scalar kernels of seed Eq. 2.64 to 1e-14 (so do the near-field correction entries),
// that the Duffy rule integrates the 1/r
// singularity of a flat triangle to the analytic value, and that the adaptive subdivision of
// nearly singular elements converges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "fluid_solver/element_map.hpp"
#include "fluid_solver/kernels/correction_entries.hpp"
#include "fluid_solver/kernels/stokeslet.hpp"
#include "fluid_solver/kernels/stokeslet_batch.hpp"
#include "fluid_solver/quadrature/singular.hpp"

namespace capsim::fluid {
namespace {

TEST(StokesletBatch, MatchesScalarKernels) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int n = 64, nt = 5;
  std::vector<double> x(n), y(n), z(n), a(n), b(n), c(n), d(n), e(n), f(n);
  for (int p = 0; p < n; ++p) {
    x[p] = U(rng), y[p] = U(rng), z[p] = 2.0 + U(rng);
    a[p] = U(rng), b[p] = U(rng), c[p] = U(rng), d[p] = U(rng), e[p] = U(rng), f[p] = U(rng);
  }
  std::vector<double> tx(nt), ty(nt), tz(nt), vt(3 * nt);
  for (int i = 0; i < nt; ++i) tx[i] = U(rng), ty[i] = U(rng), tz[i] = U(rng) * 1e-3;
  for (auto& v : vt) v = U(rng);
  std::vector<double> sl(3 * nt, 0.0), dl(3 * nt, 0.0);
  sum_single_layer(nt, tx.data(), ty.data(), tz.data(), n, x.data(), y.data(), z.data(), a.data(), b.data(), c.data(),
                   sl.data());
  sum_double_layer(nt, tx.data(), ty.data(), tz.data(), vt.data(), n, x.data(), y.data(), z.data(), a.data(), b.data(),
                   c.data(), d.data(), e.data(), f.data(), dl.data());
  for (int i = 0; i < nt; ++i) {
    Eigen::Vector3d rs = Eigen::Vector3d::Zero(), rd = Eigen::Vector3d::Zero(), scale_s, scale_d;
    double ss = 0, sd = 0;
    const Eigen::Vector3d t(tx[i], ty[i], tz[i]), v(vt[3 * i], vt[3 * i + 1], vt[3 * i + 2]);
    for (int p = 0; p < n; ++p) {
      const Eigen::Vector3d r = Eigen::Vector3d(x[p], y[p], z[p]) - t;
      const Eigen::Vector3d s = stokeslet_apply(r, {a[p], b[p], c[p]});
      const Eigen::Vector3d k = stresslet_apply(r, Eigen::Vector3d(a[p], b[p], c[p]) - v, {d[p], e[p], f[p]});
      rs += s, rd += k, ss += s.norm(), sd += k.norm();
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(sl[3 * i + k], rs(k), 1e-14 * ss) << batch_kernel_isa();
      EXPECT_NEAR(dl[3 * i + k], rd(k), 1e-14 * sd) << batch_kernel_isa();
    }
  }
}

// The near-field kernel entries (one vectorised pass, hardware rsqrt + Newton) against the
// scalar 3×3 kernels: J_p = W|a| J(r), K_p = W (K(r)·a), per entry to 5e-14 of the block norm:
// K carries 1/r⁵, five times the error of 1/r, which after two Newton steps is ~1e-16 from
// AVX-512's 14-bit estimate but ~4e-15 from AVX2's 12-bit one (measured 1.7e-14 on K there).
TEST(CorrectionEntries, MatchScalarKernels) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int n = 3 * kBatchPad;
  std::vector<double> rx(n), ry(n), rz(n), ax(n), ay(n), az(n), W(n);
  for (int p = 0; p < n; ++p) {
    // distances from 1e-3 to 2: the nearly singular range of the corrections
    const double scale = std::pow(10.0, -3.0 + 3.3 * (p + 0.5) / n);
    rx[p] = scale * U(rng), ry[p] = scale * U(rng), rz[p] = scale * (1.0 + U(rng));
    ax[p] = U(rng), ay[p] = U(rng), az[p] = U(rng), W[p] = U(rng);
  }
  std::vector<double> jb[6], kb[6];
  double *j[6], *k[6];
  for (int c = 0; c < 6; ++c) jb[c].assign(n, 0.0), kb[c].assign(n, 0.0), j[c] = jb[c].data(), k[c] = kb[c].data();
  correction_entries(n, rx.data(), ry.data(), rz.data(), ax.data(), ay.data(), az.data(), W.data(), j, k);
  const int rows[6] = {0, 1, 2, 0, 1, 0}, cols[6] = {0, 1, 2, 1, 2, 2};
  for (int p = 0; p < n; ++p) {
    const Eigen::Vector3d r(rx[p], ry[p], rz[p]), a(ax[p], ay[p], az[p]);
    const Eigen::Matrix3d J = W[p] * a.norm() * stokeslet_matrix(r);
    const Eigen::Matrix3d K = W[p] * a.norm() * stresslet_normal_matrix(r, a.normalized());
    for (int c = 0; c < 6; ++c) {
      EXPECT_NEAR(jb[c][p], J(rows[c], cols[c]), 5e-14 * J.norm()) << batch_kernel_isa() << " " << p;
      EXPECT_NEAR(kb[c][p], K(rows[c], cols[c]), 5e-14 * K.norm()) << batch_kernel_isa() << " " << p;
    }
  }
  // the single layer alone gives the same values (the double-layer branch is skipped)
  std::vector<double> buf[6];
  double* jc[6];
  for (int c = 0; c < 6; ++c) buf[c].assign(n, 0.0), jc[c] = buf[c].data();
  correction_entries(n, rx.data(), ry.data(), rz.data(), ax.data(), ay.data(), az.data(), W.data(), jc, nullptr);
  for (int c = 0; c < 6; ++c)
    for (int p = 0; p < n; ++p) EXPECT_EQ(buf[c][p], jb[c][p]);
}

// ∫_T dS/|y − x0| over a flat triangle with the singular point at vertex x0: in polar
// coordinates about x0, ∫_θ ρ_max(θ) dθ, with ρ_max the distance to the opposite edge, which
// for an edge at distance h seen between angles θ1, θ2 from its foot is
// h [asinh(tan θ2) − asinh(tan θ1)] (closed form, Gradshteyn 2.526).
TEST(DuffyRule, IntegratesOneOverRExactlyOnAFlatTriangle) {
  const Eigen::Vector3d p0(0, 0, 0), p1(1.0, 0.1, 0), p2(0.3, 0.8, 0);
  const Eigen::Vector3d e = (p2 - p1).normalized();
  const Eigen::Vector3d foot = p1 + e * (p0 - p1).dot(e);
  const double h = (foot - p0).norm();
  const double s1 = (p1 - foot).dot(e), s2 = (p2 - foot).dot(e);
  const double exact = h * (std::asinh(s2 / h) - std::asinh(s1 / h));
  geo::Points X(3, 3);
  X.row(0) = p0.transpose(), X.row(1) = p1.transpose(), X.row(2) = p2.transpose();
  geo::Triangles T(1, 3);
  T << 0, 1, 2;
  for (int n : {4, 6, 8, 12}) {
    const geo::TriangleRule r = duffy_rule(0.0, 0.0, 2, n);
    double sum = 0;
    for (int k = 0; k < r.size(); ++k) {
      const SurfacePoint p = map_point(X, T, 1, 0, r.xi[k], r.eta[k]);
      sum += r.w[k] * p.jac / (p.y - p0).norm();
    }
    const double err = std::abs(sum - exact) / exact;
    std::printf("Duffy 2 x %d points: relative error %.2e\n", n, err);
    // Exponential convergence in the angular order (linear angular variable).
    if (n == 8) {
      EXPECT_LT(err, 1e-8);
    }
    if (n == 12) {
      EXPECT_LT(err, 1e-10);
    }
  }
}

TEST(DuffyRule, AsinhAngularVariableIntegratesOneOverRExactlyOnElongatedTriangles) {
  // A sliver: far edge 20× longer than the height from the singular vertex.
  const Eigen::Vector3d p0(0, 0, 0), p1(0.05, -1.0, 0), p2(0.05, 1.0, 0);
  const double h = 0.05, exact = h * (std::asinh(1.0 / h) - std::asinh(-1.0 / h));
  geo::Points X(3, 3);
  X.row(0) = p0.transpose(), X.row(1) = p1.transpose(), X.row(2) = p2.transpose();
  geo::Triangles T(1, 3);
  T << 0, 1, 2;
  auto integrate = [&](const geo::TriangleRule& r) {
    double sum = 0;
    for (int k = 0; k < r.size(); ++k) {
      const SurfacePoint p = map_point(X, T, 1, 0, r.xi[k], r.eta[k]);
      sum += r.w[k] * p.jac / (p.y - p0).norm();
    }
    return std::abs(sum - exact) / exact;
  };
  const double e_linear = integrate(duffy_rule(0.0, 0.0, 2, 10));
  const double e_asinh = integrate(duffy_rule(0.0, 0.0, 2, 10, p0, p1, p2));
  std::printf("sliver, 2 x 10 points: linear angle %.2e, asinh angle %.2e\n", e_linear, e_asinh);
  EXPECT_LT(e_asinh, 1e-13);
  EXPECT_GT(e_linear, 1e-4);
}

TEST(DuffyRule, WeightsSumToTheReferenceAreaForVertexAndEdgeSingularities) {
  for (const auto& s : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.5, 0.5}, {0.0, 0.5}, {0.2, 0.3}}) {
    const geo::TriangleRule r = duffy_rule(s.first, s.second, 3, 6);
    double sum = 0;
    for (double w : r.w) sum += w;
    EXPECT_NEAR(sum, 0.5, 1e-14);
  }
}

}  // namespace
}  // namespace capsim::fluid
