// Verify that the boundary integral velocity reproduces exact Stokes solutions off the unit
// sphere and in every background flow the solver offers, on icosahedron- and octahedron-based
// meshes, with observed orders over three meshes:
//  1. translating spheroids (prolate a/b = 2, oblate a/b = 1/2, equal volume): the single layer
//     of the exact traction gives the rigid velocity U. The traction on a translating ellipsoid
//     of semi-axes a_i is uniform in direction, q = −(1/4π abc) ρ(x) R·U with
//     ρ = (Σ x_i²/a_i⁴)^(−1/2) (Lamb 1932 §339; Kim & Karrila 1991 §3.3) and the resistance
//     R_i = 16π abc / (χ + a_i² α_i), χ = abc ∫ dλ/Δ, α_i = abc ∫ dλ/((a_i² + λ)Δ),
//     Δ = √Π(a_j² + λ) (Oberbeck 1876). The spheroid closed forms of Chwang & Wu (1975, Eq.
//     for the prolate / oblate drag) are checked against these integrals first.
//  2. a spheroid rotating about its symmetry axis: q = −κ ρ Ω×x with κ = 2/(b² α_b) (b the
//     equatorial semi-axis) gives v = Ω×x; κ follows from the ansatz q = ρ·(linear in x),
//     whose first moment is the torque 16π abc (a_x² + a_y²)/(3(a_x² α_x + a_y² α_y)) Ω
//     (Jeffery 1922). Sphere: κ = 3 (fluid_solver/README.md). And about a transverse axis (any
//     Ω, any ellipsoid): q = C n with C off-diagonal, the 2 × 2 systems of rotation_traction()
//     (derivation in fluid_solver/README.md, "Exact solutions off the sphere"), checked
//     independently of the solver: a smooth quadrature of its single layer at interior
//     points gives Ω×x0 to round-off, its torque is Jeffery's and the spheroid closed forms
//     (Chwang & Wu 1974; Kim & Karrila 1991 Table 3.4), and the sphere's is −3 Ω×n.
//  3. a rigid sphere centred at x0 in a general linear flow v∞ = A·x (A = E + W, traceless,
//     not symmetric): the torque- and force-free sphere moves with v∞(x0) and spins with the
//     vorticity, v = A·x0 + W·(x − x0), under the traction q = 5 E·n (stresslet (20π/3) E,
//     Batchelor 1970); any λ (rigid motions are annihilated by the subtracted double layer).
//  4. a clean spherical drop (q = 0) off-axis in Poiseuille flow: its volume-mean velocity is
//     the Faxén law for drops U = u∞(x0) + λ a²/(2(2 + 3λ)) ∇²u∞(x0) (Hetsroni & Haber 1970;
//     Nadim & Stone 1991), which is a²/10 at λ = 1 (the mean of v∞ over the ball) and the rigid
//     sphere's a²/6 as λ → ∞ (Faxén 1922). λ = 0.2 and 1000.
// Tolerances are ≤ 3× the errors printed by the test (measured values in the comments).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "fluid_test_support.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/quadrature/gauss_legendre.hpp"

namespace capsim::fluid::testing {
namespace {

/// The semi-axes (x, y, z) of the equal-volume spheroid of geo::map_to_spheroid, a/b = aspect.
Eigen::Vector3d spheroid_axes(double aspect) {
  const double b = std::cbrt(1.0 / aspect);
  return {b, b, aspect * b};
}

/// abc ∫₀^∞ dλ / Δ (axis < 0: χ), abc ∫₀^∞ dλ / ((a_i² + λ)Δ) (axis = i: α_i) and, with a
/// second axis k, abc ∫₀^∞ λ dλ / ((a_i² + λ)(a_k² + λ)Δ) (β_ik), by the trapezoid rule in
/// t = ln λ (integrand decays exponentially at both ends, so the rule converges geometrically;
/// 1e-13 here).
double ellipsoid_integral(const Eigen::Vector3d& ax, int axis, int second = -1) {
  const double abc = ax.prod();
  double sum = 0;
  const double dt = 0.005;
  for (double t = -60; t <= 120; t += dt) {
    const double lam = std::exp(t);
    double delta = 1;
    for (int j = 0; j < 3; ++j) delta *= ax(j) * ax(j) + lam;
    double f = lam / std::sqrt(delta);
    if (axis >= 0) f /= ax(axis) * ax(axis) + lam;
    if (second >= 0) f *= lam / (ax(second) * ax(second) + lam);
    sum += f;
  }
  return abc * sum * dt;
}

/// Translational resistance R_i (force −R_i U_i on the body), Oberbeck's form.
Eigen::Vector3d resistance(const Eigen::Vector3d& ax) {
  const double chi = ellipsoid_integral(ax, -1);
  Eigen::Vector3d R;
  for (int i = 0; i < 3; ++i)
    R(i) = 16 * std::numbers::pi * ax.prod() / (chi + ax(i) * ax(i) * ellipsoid_integral(ax, i));
  return R;
}

/// Chwang & Wu (1975) drag of a spheroid with symmetry semi-axis c and equatorial b:
/// {axial, transverse} resistance.
std::array<double, 2> chwang_wu(double c, double b) {
  if (c > b) {  // prolate, e = √(1 − b²/c²), L = ln((1 + e)/(1 − e))
    const double e = std::sqrt(1 - b * b / (c * c)), L = std::log((1 + e) / (1 - e));
    return {16 * std::numbers::pi * c * e * e * e / ((1 + e * e) * L - 2 * e),
            32 * std::numbers::pi * c * e * e * e / (2 * e + (3 * e * e - 1) * L)};
  }
  // oblate, e = √(1 − c²/b²)
  const double e = std::sqrt(1 - c * c / (b * b)), s = std::sqrt(1 - e * e), as = std::asin(e);
  return {8 * std::numbers::pi * b * e * e * e / (e * s - (1 - 2 * e * e) * as),
          16 * std::numbers::pi * b * e * e * e / ((1 + 2 * e * e) * as - e * s)};
}

/// The traction q = C n of an ellipsoid of semi-axes ax rotating rigidly with Ω in fluid at
/// rest (μ = 1), fluid_solver/README.md: for each cyclic (i, j, k), with β = β_jk,
/// [2α_k − β, −β; −β, 2α_j − β] (C_jk, C_kj) = 4Ω_i (1, −1); the diagonal is zero.
Eigen::Matrix3d rotation_traction(const Eigen::Vector3d& ax, const Eigen::Vector3d& W) {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double beta = ellipsoid_integral(ax, j, k);
    Eigen::Matrix2d S;
    S << 2 * ellipsoid_integral(ax, k) - beta, -beta,  //
        -beta, 2 * ellipsoid_integral(ax, j) - beta;
    const Eigen::Vector2d c = S.partialPivLu().solve(Eigen::Vector2d(4 * W(i), -4 * W(i)));
    C(j, k) = c(0);
    C(k, j) = c(1);
  }
  return C;
}

/// Jeffery's (1922) rotational resistance: torque −R_i Ω_i about axis i,
/// R_i = (16π abc/3)(a_j² + a_k²)/(a_j² α_j + a_k² α_k).
Eigen::Vector3d rotational_resistance(const Eigen::Vector3d& ax) {
  Eigen::Vector3d R;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double aj2 = ax(j) * ax(j), ak2 = ax(k) * ax(k);
    R(i) = 16 * std::numbers::pi * ax.prod() / 3 * (aj2 + ak2) /
           (aj2 * ellipsoid_integral(ax, j) + ak2 * ellipsoid_integral(ax, k));
  }
  return R;
}

/// The spheroid closed forms of the rotational resistance, symmetry semi-axis c, equatorial b
/// (Chwang & Wu 1974; Kim & Karrila 1991 Table 3.4: X^C, Y^C × 8π a³, a the larger semi-axis):
/// {about the symmetry axis, about a transverse axis}.
std::array<double, 2> rotational_closed_form(double c, double b) {
  const double pi = std::numbers::pi;
  if (c > b) {  // prolate, e = √(1 − b²/c²), L = ln((1 + e)/(1 − e))
    const double e = std::sqrt(1 - b * b / (c * c)), L = std::log((1 + e) / (1 - e)), e3 = e * e * e;
    const double s = 8 * pi * c * c * c * 4 * e3 / 3;
    return {s * (1 - e * e) / (2 * e - (1 - e * e) * L), s * (2 - e * e) / ((1 + e * e) * L - 2 * e)};
  }
  // oblate, e = √(1 − c²/b²), asin e = arccot(√(1 − e²)/e)
  const double e = std::sqrt(1 - c * c / (b * b)), s = std::sqrt(1 - e * e), as = std::asin(e), e3 = e * e * e;
  const double k = 8 * pi * b * b * b * 2 * e3 / 3;
  return {k / (as - e * s), k * (2 - e * e) / (e * s - (1 - 2 * e * e) * as)};
}

/// −(1/8π) ∫ G(x0 − x)·C n dS over the exact ellipsoid x = A ŝ (ŝ on the unit sphere, where
/// n dS = abc A⁻¹ ŝ dΩ): Gauss–Legendre in cos θ × trapezoid in φ, spectrally accurate for x0
/// well inside.
Eigen::Vector3d single_layer_of_cn(const Eigen::Vector3d& ax, const Eigen::Matrix3d& C, const Eigen::Vector3d& x0) {
  const geo::LineRule g = geo::gauss_legendre(80);
  const int nphi = 160;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int a = 0; a < g.size(); ++a) {
    const double mu = 2 * g.x[a] - 1, sn = std::sqrt(1 - mu * mu);
    for (int p = 0; p < nphi; ++p) {
      const double phi = 2 * std::numbers::pi * p / nphi;
      const Eigen::Vector3d s(sn * std::cos(phi), sn * std::sin(phi), mu);
      const Eigen::Vector3d r = x0 - ax.cwiseProduct(s), f = C * s.cwiseQuotient(ax);
      const double rn = r.norm();
      v += (f / rn + r * r.dot(f) / (rn * rn * rn)) * (2 * g.w[a]) * (2 * std::numbers::pi / nphi);
    }
  }
  return -ax.prod() / (8 * std::numbers::pi) * v;
}

/// C n at every node, n = ρ A⁻² x the exact normal of the ellipsoid.
geo::Points traction_cn(const geo::Points& X, const Eigen::Vector3d& ax, const Eigen::Matrix3d& C) {
  geo::Points q(X.rows(), 3);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const Eigen::Vector3d m = Eigen::Vector3d(X.row(i)).cwiseQuotient(ax.cwiseProduct(ax));
    q.row(i) = (C * m.normalized()).transpose();
  }
  return q;
}

/// ρ(x) = (Σ x_i²/a_i⁴)^(−1/2) at every node.
Eigen::VectorXd rho(const geo::Points& X, const Eigen::Vector3d& ax) {
  Eigen::VectorXd r(X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    double s = 0;
    for (int j = 0; j < 3; ++j) s += X(i, j) * X(i, j) / std::pow(ax(j), 4);
    r(i) = 1 / std::sqrt(s);
  }
  return r;
}

geo::Mesh spheroid_mesh(geo::BaseSolid base, int s, double aspect) {
  geo::Mesh m = geo::make_sphere(base, s);
  if (aspect != 1.0) geo::map_to_spheroid(m.X, aspect, 0.0);
  return m;
}

/// Three meshes per base solid (icosahedron 42–642 nodes, octahedron 66–1026): small enough for
/// CI (≈ 8 s of CPU for the whole file).
std::array<int, 3> levels(geo::BaseSolid base) {
  return base == geo::BaseSolid::kIcosahedron ? std::array<int, 3>{1, 2, 3} : std::array<int, 3>{2, 3, 4};
}

const char* name(geo::BaseSolid b) { return b == geo::BaseSolid::kIcosahedron ? "icosa" : "octa"; }

/// Errors on the three meshes and the orders between them. Asserted: order ≥ 1.5 on the coarse
/// pair (pre-asymptotic; measured 1.64–2.27), ≥ 1.8 on the fine pair (measured 1.89–2.13), and
/// the finest error ≤ max_fine (each call states its measured errors, icosahedron / octahedron).
void study(const char* what, geo::BaseSolid base, double max_fine,
           const std::function<double(const geo::Mesh&)>& error_of, double aspect = 1.0) {
  double h[3], e[3];
  const auto s = levels(base);
  for (int k = 0; k < 3; ++k) {
    const geo::Mesh m = spheroid_mesh(base, s[k], aspect);
    h[k] = mean_edge(m);
    e[k] = error_of(m);
  }
  const double r1 = order(e[0], e[1], h[0], h[1]), r2 = order(e[1], e[2], h[1], h[2]);
  std::printf("%-5s %-28s a/b=%.2f  %.3e %.3e %.3e  orders %.2f %.2f\n", name(base), what, aspect, e[0], e[1], e[2], r1,
              r2);
  EXPECT_GT(r1, 1.5) << what;
  EXPECT_GT(r2, 1.8) << what;
  EXPECT_LT(e[2], max_fine) << what;
}

TEST(ExactReferences, ChwangWuDragMatchesTheEllipsoidIntegrals) {
  // Two independent sources of the same number: transcription check of both; 1e-10 relative.
  for (double aspect : {2.0, 0.5, 5.0, 0.2}) {
    const Eigen::Vector3d ax = spheroid_axes(aspect);
    const Eigen::Vector3d R = resistance(ax);
    const auto cw = chwang_wu(ax(2), ax(0));
    EXPECT_NEAR(R(2) / cw[0], 1.0, 1e-10) << aspect;
    EXPECT_NEAR(R(0) / cw[1], 1.0, 1e-10) << aspect;
    EXPECT_NEAR(R(1) / cw[1], 1.0, 1e-10) << aspect;
  }
  EXPECT_NEAR(resistance(Eigen::Vector3d::Ones())(0), 6 * std::numbers::pi, 1e-10);  // Stokes
}

TEST(ExactReferences, RotationTractionIsExactAndCarriesJefferysTorque) {
  const double pi = std::numbers::pi;
  const Eigen::Vector3d W(0.6, -0.4, 0.7);
  const double tol = 3e-14;  // every check here is exact up to round-off: measured ≤ 8e-15
  // The sphere: q = −3 Ω×n, torque −8π Ω.
  Eigen::Matrix3d Wx;
  Wx << 0, -W(2), W(1),  //
      W(2), 0, -W(0),    //
      -W(1), W(0), 0;
  EXPECT_LT((rotation_traction(Eigen::Vector3d::Ones(), W) + 3 * Wx).norm(), tol);
  EXPECT_NEAR(rotational_resistance(Eigen::Vector3d::Ones())(0) / (8 * pi), 1.0, tol);
  // Jeffery's resistance against the spheroid closed forms (two sources; relative).
  for (double aspect : {2.0, 0.5, 5.0, 0.2}) {
    const Eigen::Vector3d ax = spheroid_axes(aspect), R = rotational_resistance(ax);
    const auto cf = rotational_closed_form(ax(2), ax(0));
    EXPECT_NEAR(R(2) / cf[0], 1.0, tol) << aspect;
    EXPECT_NEAR(R(0) / cf[1], 1.0, tol) << aspect;
    EXPECT_NEAR(R(1) / cf[1], 1.0, tol) << aspect;
    // About the symmetry axis the traction is SpheroidsRotatingAboutTheirAxis's κ: C_xy = κ b² Ω_z.
    const Eigen::Matrix3d C = rotation_traction(ax, W);
    const double kb2 = 2 / ellipsoid_integral(ax, 0);
    EXPECT_NEAR(C(0, 1) / (kb2 * W(2)), 1.0, tol) << aspect;
    EXPECT_NEAR(C(1, 0) / (kb2 * W(2)), -1.0, tol) << aspect;
  }
  for (const Eigen::Vector3d& ax : {spheroid_axes(2.0), spheroid_axes(0.5), Eigen::Vector3d(1.3, 0.9, 0.7)}) {
    const Eigen::Matrix3d C = rotation_traction(ax, W);
    // Its torque ∫ x × C n dS = V (C_zy − C_yz, C_xz − C_zx, C_yx − C_xy) is Jeffery's −R Ω.
    const Eigen::Vector3d T =
        4 * pi / 3 * ax.prod() * Eigen::Vector3d(C(2, 1) - C(1, 2), C(0, 2) - C(2, 0), C(1, 0) - C(0, 1));
    const Eigen::Vector3d RW = rotational_resistance(ax).cwiseProduct(W);
    EXPECT_LT((T + RW).norm() / RW.norm(), tol) << ax.transpose();
    // Its single layer is the rigid rotation inside the ellipsoid (smooth quadrature).
    double worst = 0;
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0, 0.5, 0),
                                     Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0.3, -0.2, 0.35)}) {
      const Eigen::Vector3d x0 = ax.cwiseProduct(d);
      worst = std::max(worst, (single_layer_of_cn(ax, C, x0) - W.cross(x0)).norm() / W.norm());
    }
    std::printf("rotation traction, axes %.3f %.3f %.3f: |v - W x x0|/|W| <= %.2e inside\n", ax(0), ax(1), ax(2),
                worst);
    EXPECT_LT(worst, tol) << ax.transpose();
  }
}

class Base : public ::testing::TestWithParam<geo::BaseSolid> {};

TEST_P(Base, TranslatingSpheroids) {
  const Eigen::Vector3d U(0.3, -0.5, 0.8);
  for (double aspect : {2.0, 0.5}) {
    const Eigen::Vector3d ax = spheroid_axes(aspect);
    const Eigen::Vector3d RU = resistance(ax).cwiseProduct(U) / (4 * std::numbers::pi * ax.prod());
    // Finest: 1.07e-3, 1.66e-3 (icosa s = 3, a/b = 2, 1/2) / 7.7e-4, 1.29e-3 (octa s = 4).
    study(
        "translation", GetParam(), 2.5e-3,
        [&](const geo::Mesh& m) {
          const Eigen::VectorXd r = rho(m.X, ax);
          geo::Points q(m.num_nodes(), 3), ref(m.num_nodes(), 3);
          for (int i = 0; i < m.num_nodes(); ++i) q.row(i) = -r(i) * RU.transpose();
          ref.rowwise() = U.transpose();
          return max_rel_error(solve(m, quiescent(), q).velocity, ref);
        },
        aspect);
  }
}

TEST_P(Base, SpheroidsRotatingAboutTheirAxis) {
  const Eigen::Vector3d W(0, 0, 0.7);
  for (double aspect : {2.0, 0.5}) {
    const Eigen::Vector3d ax = spheroid_axes(aspect);
    const double kappa = 2 / (ax(0) * ax(0) * ellipsoid_integral(ax, 0));
    // Finest: 3.31e-3, 2.31e-3 (icosa) / 2.19e-3, 1.24e-3 (octa).
    study(
        "rotation about the axis", GetParam(), 5e-3,
        [&](const geo::Mesh& m) {
          const Eigen::VectorXd r = rho(m.X, ax);
          geo::Points q = cross(W, m.X);
          for (int i = 0; i < m.num_nodes(); ++i) q.row(i) *= -kappa * r(i);
          return max_rel_error(solve(m, quiescent(), q).velocity, cross(W, m.X));
        },
        aspect);
  }
}

TEST_P(Base, SpheroidsRotatingAboutATransverseAxis) {
  const Eigen::Vector3d W(0.6, -0.4, 0);
  for (double aspect : {2.0, 0.5}) {
    const Eigen::Vector3d ax = spheroid_axes(aspect);
    const Eigen::Matrix3d C = rotation_traction(ax, W);
    // Finest: 3.49e-3, 2.03e-3 (icosa s = 3, a/b = 2, 1/2) / 2.14e-3, 1.19e-3 (octa s = 4);
    // orders 2.07–2.27. (A 10 % error in β_jk gives 2.7e-2 and orders ≤ 1.2.)
    study(
        "rotation, transverse axis", GetParam(), 5e-3,
        [&](const geo::Mesh& m) {
          return max_rel_error(solve(m, quiescent(), traction_cn(m.X, ax, C)).velocity, cross(W, m.X));
        },
        aspect);
  }
}

TEST_P(Base, RigidSphereInAGeneralLinearFlow) {
  Eigen::Matrix3d A;
  A << 0.2, 0.9, -0.3,  //
      -0.1, -0.5, 0.4,  //
      0.6, 0.2, 0.3;
  const Eigen::Matrix3d E = (A + A.transpose()) / 2, Wt = (A - A.transpose()) / 2;
  const Eigen::Vector3d x0(0.4, -0.7, 0.25);
  physics::BackgroundFlow flow;
  flow.kind = physics::FlowKind::kLinear;
  flow.gradient = A;
  for (double lambda : {1.0, 5.0}) {
    BimOptions o;
    o.viscosity_ratio = lambda;
    // Finest: λ = 1 1.44e-3 / 1.09e-3, λ = 5 5.5e-4 / 4.2e-4 (icosa / octa).
    study(lambda == 1 ? "rigid sphere, linear, lam=1" : "rigid sphere, linear, lam=5", GetParam(),
          lambda == 1 ? 2.2e-3 : 8.5e-4, [&](const geo::Mesh& m0) {
            geo::Mesh m = m0;
            const geo::Points n = normals(m.X);
            m.X.rowwise() += x0.transpose();
            geo::Points ref = apply(Wt, m.X);
            ref.rowwise() += (A * x0 - Wt * x0).transpose();
            return max_rel_error(solve(m, flow, apply(5 * E, n), o).velocity, ref);
          });
  }
}

/// (1/V) ∫ (x − x0)(v·n) dS = the volume-mean velocity of a divergence-free field with surface
/// values v, on the flat facets (3-point edge-midpoint rule, exact for the P1 integrand).
Eigen::Vector3d mean_velocity(const geo::Mesh& m, const geo::Points& v, const Eigen::Vector3d& x0) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double volume = 0;
  for (int e = 0; e < m.num_elements(); ++e) {
    Eigen::Vector3d x[3], u[3];
    for (int a = 0; a < 3; ++a) {
      x[a] = Eigen::Vector3d(m.X.row(m.T(e, a))) - x0;
      u[a] = v.row(m.T(e, a)).transpose();
    }
    const Eigen::Vector3d an = (x[1] - x[0]).cross(x[2] - x[0]) / 2;  // area × outward normal
    volume += x[0].dot(an) / 3;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3;
      sum += (x[a] + x[b]) / 2 * ((u[a] + u[b]) / 2).dot(an) / 3;
    }
  }
  return sum / volume;
}

TEST_P(Base, DropInPoiseuilleFlowFollowsFaxen) {
  physics::BackgroundFlow flow;
  flow.kind = physics::FlowKind::kPoiseuille;
  flow.centerline_velocity = 1.0;
  flow.tube_radius = 2.0;
  const Eigen::Vector3d x0(0.3, 0.6, -0.4);
  const double lap = -4 * flow.centerline_velocity / (flow.tube_radius * flow.tube_radius);
  for (double lambda : {0.2, 1000.0}) {
    BimOptions o;
    o.viscosity_ratio = lambda;
    const double faxen = lambda / (2 * (2 + 3 * lambda)) * lap;
    const double u0 = flow.velocity(x0)(0);
    char what[64];
    std::snprintf(what, sizeof what, "drop, Poiseuille, lam=%g", lambda);
    // Error of the mean velocity relative to the Faxén correction itself (0.038 at λ = 0.2,
    // 0.167 at 1000, in units of the centreline velocity). Finest: λ = 0.2 4.6e-2 / 3.1e-2,
    // λ = 1000 1.80e-3 / 1.35e-3 (icosa / octa): the same absolute error, ≈ 1.8e-3 × 0.9.
    study(what, GetParam(), lambda < 1 ? 7e-2 : 2.7e-3, [&](const geo::Mesh& m0) {
      geo::Mesh m = m0;
      m.X.rowwise() += x0.transpose();
      const BimResult r = solve(m, flow, geo::Points::Zero(m.num_nodes(), 3), o);
      EXPECT_EQ(r.status, BimStatus::kOk) << r.message;
      const Eigen::Vector3d U = mean_velocity(m, r.velocity, x0);
      return (U - Eigen::Vector3d(u0 + faxen, 0, 0)).norm() / std::abs(faxen);
    });
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, Base, ::testing::Values(geo::BaseSolid::kIcosahedron, geo::BaseSolid::kOctahedron),
                         [](const auto& info) { return std::string(name(info.param)); });

}  // namespace
}  // namespace capsim::fluid::testing
