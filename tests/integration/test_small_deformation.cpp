// Verify that coupled runs (both real servers, boundary integrals + membrane FE) reproduce the
// first-order small-deformation theory of a capsule in simple shear (Barthès-Biesel & Rallison
// 1981, J. Fluid Mech. 113, 251–267) for each membrane law at its own area-dilatation modulus,
// and the viscosity ratio λ through the one first-order observable that depends on it, the
// transient from rest; that λ = 5 deforms less than λ = 1 at Ca_s = 0.3 by the amount
// docs/validation.md measured; and the same theory in a general linear flow (flow.kind =
// "linear"), each pair of axes by its own strain gap, and in the planar hyperbolic one. Mesh
// N_E = 320 (s = 2), Ca_s = 0.025 unless said.
//
// Linear theory (unit radius, μ = γ̇ = 1, E the rate of strain, n the normal, s = n·E·n). At first
// order the wall displacement is u = a(t) s n + b(t) P·E·n. Its tension τ = (K_s − G_s)(tr ε) P +
// 2 G_s ε, with ε = sym ∇_s u_t + w P (u_t = b P·E·n, w = a s), has ∇_s·τ = (2c − 6 G_s b) P·E·n + (2 G_s b − 2c) s n,
// c = 2 K_s a − (3 K_s − G_s) b. The fluids (Lamb's l = 2 solutions inside and outside, the
// surface moving with velocity (ḃ P·E·n + ȧ s n) relative to the rotation) load the wall with
// [5 − 5ḃ + 2ȧ − λ(5ḃ − 3ȧ)] P·E·n + [5 + 3ḃ − 6ȧ − λ(6.5ȧ − 4.5ḃ)] s n; the balance of the two
// (∇_s·τ + load = 0) is the ODE of linear_theory() below. Checks of the algebra: at rest (ḃ = ȧ = 0) the load is the
// rigid sphere's 5 E·n; with no wall (G_s = K_s = 0) the normal surface velocity is the clean
// drop's 5/(2λ + 3) with the familiar (19λ + 16) in the elimination; the steady state is
// independent of λ, D = a/2 (max n·E·n = 1/2 in shear) = (5/8)(3 + G_s/K_s) Ca_s, which is (5/4)(2 + ν_s)/(1 + ν_s)
// Ca_s with ν_s = (K_s − G_s)/(K_s + G_s), and 25/12 Ca_s for K_s = 3 G_s (neo-Hookean, B-B & R's value). K_s/G_s:
// neo-Hookean 3, Skalak 1 + 2C, generalized Hooke (1 + ν_s)/(1 − ν_s) (shell_solver/laws/*.hpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"

using namespace capsim;

namespace {

struct Series {
  std::vector<double> t, dxy, theta;
  std::vector<std::array<double, 3>> d;  // D12, D13, D23
};

Series run(const std::string& name, const std::vector<std::string>& sets) {
  const std::string d = proc::temp_dir(name);
  std::vector<std::string> argv = {proc::bin("capsim"),
                                   "run",
                                   capsim::test::source_path("scenes/default.toml"),
                                   "--out",
                                   d,
                                   "--quiet",
                                   "--set",
                                   "mesh.subdivisions=2",
                                   "--set",
                                   "solvers.threads=1"};
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  EXPECT_EQ(proc::wait_for(proc::spawn(argv).pid, std::chrono::seconds(300)), 0) << name;
  const orch::Table tab = orch::read_csv(d + "/timeseries.csv");
  Series s;
  for (const auto& r : tab.rows) {
    s.t.push_back(r[tab.col("t")]);
    s.dxy.push_back(r[tab.col("Dxy")]);
    s.theta.push_back(r[tab.col("theta_deg")]);
    s.d.push_back({r[tab.col("D12")], r[tab.col("D13")], r[tab.col("D23")]});
  }
  return s;
}

// D(t)/Ca_s of the linear theory from rest (header), RK4 on the 2×2 system M ẋ = r(x), x = (b, a).
double linear_theory(double lambda, double ks_over_gs, double ca, double t_end) {
  const double G = 1.0 / ca, K = ks_over_gs * G;
  const double m00 = -5 - 5 * lambda, m01 = 2 + 3 * lambda, m10 = 3 + 4.5 * lambda, m11 = -6 - 6.5 * lambda;
  const double det = m00 * m11 - m01 * m10;
  auto rate = [&](double b, double a, double& db, double& da) {
    const double c = 2 * K * a - (3 * K - G) * b;
    const double r0 = 6 * G * b - 2 * c - 5, r1 = 2 * c - 2 * G * b - 5;
    db = (r0 * m11 - m01 * r1) / det;
    da = (m00 * r1 - m10 * r0) / det;
  };
  const int n = static_cast<int>(std::ceil(t_end / 2e-4));
  const double h = t_end / n;
  double b = 0, a = 0;
  for (int i = 0; i < n; ++i) {
    double b1, a1, b2, a2, b3, a3, b4, a4;
    rate(b, a, b1, a1);
    rate(b + h / 2 * b1, a + h / 2 * a1, b2, a2);
    rate(b + h / 2 * b2, a + h / 2 * a2, b3, a3);
    rate(b + h * b3, a + h * a3, b4, a4);
    b += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
    a += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
  return a / 2 / ca;
}

double steady_theory(double ks_over_gs) { return 5.0 / 8.0 * (3.0 + 1.0 / ks_over_gs); }

}  // namespace

TEST(SmallDeformationTheory, AlgebraReproducesTheKnownLimits) {
  // The closed forms the ODE must contain (header): steady D/Ca_s and the clean drop's initial rate.
  EXPECT_NEAR(linear_theory(1.0, 3.0, 0.025, 3.0), 25.0 / 12.0, 1e-9);
  EXPECT_NEAR(linear_theory(5.0, 21.0, 0.025, 8.0), steady_theory(21.0), 1e-9);
  for (double lambda : {0.2, 1.0, 5.0}) {
    const double t = 1e-6, ca = 0.025;  // D(t) ≈ 5/(2(2λ + 3)) t while the wall is still slack
    EXPECT_NEAR(linear_theory(lambda, 3.0, ca, t) * ca / t, 5.0 / (2 * (2 * lambda + 3)), 2e-3) << lambda;
  }
}

namespace {

// D/Ca_s at scaled time T* = t/Ca_s (the linear theory depends on t/Ca_s only).
double d_over_ca_at(const Series& s, double ca, double scaled_time) {
  for (size_t i = 0; i < s.t.size(); ++i)
    if (std::abs(s.t[i] - scaled_time * ca) < 1e-9) return s.dxy[i] / ca;
  ADD_FAILURE() << "no row at t = " << scaled_time * ca;
  return NAN;
}

void ca_sets(double ca, double scaled_end, std::vector<std::string>& sets) {
  std::ostringstream a, b, c;
  a.precision(17);
  b.precision(17);
  c.precision(17);
  a << "flow.capillary=" << ca;
  b << "time.t_end=" << scaled_end * ca;
  c << "output.every=" << ca / 5;  // rows every T* = 0.2
  sets.insert(sets.end(), {a.str(), b.str(), c.str()});
}

struct LawCase {
  const char* name;
  std::vector<std::string> sets;
  double ks_over_gs;  // K_s/G_s of the law (header)
  double band;        // |D/D_theory − 1| allowed at Ca_s = 0.0125, N_E = 320
};

}  // namespace

// Each law at its own K_s/G_s: neo-Hookean (3), Skalak C = 10 (21), generalized Hooke ν_s = 0 (1);
// steady D/Ca_s 25/12, 1.905, 2.5, far apart compared with the bands, so a swapped or dropped law,
// skalak_c or poisson fails. D(t)/Ca_s at T* = 4, 8, 16, 32 (rise and plateau) at Ca_s = 0.0125
// against the linear theory; measured deviations (mesh N_E = 320 plus the O(Ca_s) correction):
// NH −1.2 … +0.2 %, SK −0.6 … −0.3 %, GH −2.3 … −1.7 % (the s = 3 run is given in
// docs/validation.md, "Small-deformation limit per law"). θ → 45°: extrapolated linearly in
// Ca_s from 0.025 and 0.0125 at T* = 32, measured within 0.09° of 45° for the three laws (44.98°, 44.91°, 44.96°; the
// band 0.25° is 2.8× the largest) (θ itself is 42–43.7°: the O(Ca_s) tilt).
TEST(SmallDeformation, EachLawFollowsTheLinearTheoryOfItsAreaModulus) {
  const std::vector<LawCase> laws = {{"neo-hookean", {"wall.law=neo-hookean"}, 3.0, 0.02},
                                     {"skalak", {"wall.law=skalak", "wall.skalak_c=10"}, 21.0, 0.01},
                                     {"hooke", {"wall.law=hooke", "wall.poisson=0"}, 1.0, 0.035}};
  for (const LawCase& law : laws) {
    SCOPED_TRACE(law.name);
    std::vector<std::string> fine = law.sets, coarse = law.sets;
    ca_sets(0.0125, 32, fine);
    ca_sets(0.025, 32, coarse);
    const Series a = run(std::string("law-") + law.name + "-0.0125", fine);
    const Series b = run(std::string("law-") + law.name + "-0.025", coarse);
    for (double T : {4.0, 8.0, 16.0, 32.0}) {
      const double theory = linear_theory(1.0, law.ks_over_gs, 1.0, T);
      const double got = d_over_ca_at(a, 0.0125, T);
      std::printf("%s T* = %g: D/Ca_s %.4f, theory %.4f, %+.2f %%\n", law.name, T, got, theory,
                  100 * (got / theory - 1));
      EXPECT_NEAR(got / theory, 1.0, law.band) << "T* = " << T;
    }
    const double theta0 = 2 * a.theta.back() - b.theta.back();
    std::printf("%s theta %.3f (Ca_s 0.0125), %.3f (0.025), extrapolated %.3f\n", law.name, a.theta.back(),
                b.theta.back(), theta0);
    EXPECT_NEAR(theta0, 45.0, 0.25);
    EXPECT_LT(a.theta.back(), 45.0);
  }
}

// λ: the first-order steady state does not depend on it, the transient does (the clean drop's
// initial rate 5/(2(2λ + 3)), then time constants 2.6, 4.0, 11 Ca_s for λ = 0.2, 1, 5 with the
// neo-Hookean wall). Neo-Hookean, Ca_s = 0.025: D(t)/Ca_s at t = 0.025 … 0.2 (0.3 for λ = 5)
// within 3 % of the theory; measured deviations −1.4 … −0.2 % (λ = 0.2), −1.4 … −0.8 % (λ = 1),
// −1.6 … −0.7 % (λ = 5), while the three theories differ by 25–60 % there.
TEST(SmallDeformation, ViscosityRatioSetsTheTransientAsTheLinearTheory) {
  for (const auto& [lambda, t_end] : {std::pair{0.2, 0.2}, std::pair{1.0, 0.2}, std::pair{5.0, 0.3}}) {
    std::vector<std::string> sets = {"wall.law=neo-hookean"};
    ca_sets(0.025, t_end / 0.025, sets);
    std::ostringstream l;
    l << "flow.viscosity_ratio=" << lambda;
    sets.push_back(l.str());
    const Series s = run("lambda-" + std::to_string(lambda), sets);
    for (double t : {0.025, 0.05, 0.1, 0.2, 0.3}) {
      if (t > t_end + 1e-12) continue;
      const double theory = linear_theory(lambda, 3.0, 0.025, t), got = d_over_ca_at(s, 0.025, t / 0.025);
      std::printf("lambda %g t = %g: D/Ca_s %.4f, theory %.4f, %+.2f %%\n", lambda, t, got, theory,
                  100 * (got / theory - 1));
      EXPECT_NEAR(got / theory, 1.0, 0.03) << "lambda " << lambda << ", t = " << t;
    }
  }
  // The observable depends on λ: the theories at t = 0.1 are far apart.
  EXPECT_GT(linear_theory(0.2, 3, 0.025, 0.1) / linear_theory(1, 3, 0.025, 0.1), 1.2);
  EXPECT_LT(linear_theory(5, 3, 0.025, 0.1) / linear_theory(1, 3, 0.025, 0.1), 0.6);
}

// Beyond the linear regime: at Ca_s = 0.3 the more viscous inside (λ = 5) deforms much less.
// docs/validation.md ("Viscosity ratio"): steady Dxy (mean over γ̇t ∈ [5, 6], N_E = 320, the
// study's rule t_end = 20 Ca_s) 0.2672 against 0.3890, ratio 0.687, with the defaults of that
// study; with today's defaults (row-sum mass, curved shape measure) 0.2675 against 0.3981,
// ratio 0.672. The band ±0.03 is twice the change of the ratio between those two
// discretisations of the same mesh.
TEST(SmallDeformation, ViscosityRatioFiveDeformsLessAtCa03ByTheMeasuredAmount) {
  double steady[2];
  int k = 0;
  for (const char* lambda : {"1", "5"}) {
    const Series s = run(std::string("ca03-lambda-") + lambda,
                         {"flow.capillary=0.3", "time.t_end=6", std::string("flow.viscosity_ratio=") + lambda});
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < s.t.size(); ++i)
      if (s.t[i] >= 5.0 - 1e-9) sum += s.dxy[i], ++n;
    steady[k++] = sum / n;
  }
  std::printf("Ca_s = 0.3: Dxy(lambda = 1) %.4f, Dxy(lambda = 5) %.4f, ratio %.4f\n", steady[0], steady[1],
              steady[1] / steady[0]);
  EXPECT_NEAR(steady[1] / steady[0], 0.672, 0.03);
  EXPECT_NEAR(steady[1] / steady[0], 0.2672 / 0.3890, 0.03);
}

namespace {

// Column k of (D12, D13, D23) at scaled time T* = t/Ca_s.
double at(const Series& s, double ca, double scaled_time, int k) {
  for (size_t i = 0; i < s.t.size(); ++i)
    if (std::abs(s.t[i] - scaled_time * ca) < 1e-9) return s.d[i][k];
  ADD_FAILURE() << "no row at t = " << scaled_time * ca;
  return NAN;
}

}  // namespace

// A general linear flow (flow.kind = "linear", every entry of the gradient non-zero, principal
// axes off the mesh's): without vorticity the first-order shape is r = 1 + a(t) n·E·n with the
// a(t) of the shear runs (header; linear_theory() = a/(2 Ca_s)), so the three Taylor parameters
// of the inertia ellipsoid are D_ij = a (e_i − e_j)/2, e_1 ≥ e_2 ≥ e_3 the eigenvalues of E: each
// pair of axes deforms by its own gap (0.501, 1.260, 0.759 here). Unlike in shear, where the two
// in-plane eigenvalues are ±1/2, the second order is seen at once: L_i = 1 + a e_i + O(Ca_s²)(β e_i²
// + const) (the l = 2 part of the second-order shape is the traceless E·E) gives
// D_ij = (a/2)(e_i − e_j)(1 + c Ca_s (e_i + e_j) + O(Ca_s²)), one c for the three pairs. So:
// NH, Ca_s = 0.0125 and 0.00625, D_ij/Ca_s extrapolated linearly to Ca_s → 0 at T* = 4, 8, 16
// against the linear theory within 3 % (measured −1.15 … −0.03 %: the mesh N_E = 320, as in
// shear), and c from D12 and from D23 (where e_i + e_j = +0.67 and −0.59: opposite corrections,
// D12 −8.5 %, D23 +7.7 % at Ca_s = 0.0125, T* = 16) equal within 14 % (measured c12/c23 = 1.04,
// 1.01, 0.95 at T* = 4, 8, 16; c = −2.3, −5.9, −10.0 as the shape builds up). A flow read as
// its transpose is the same here (symmetric E); the vorticity's sign is the shear runs' (θ → 45°).
TEST(SmallDeformation, AGeneralLinearFlowDeformsEachPairOfAxesByItsStrainGap) {
  Eigen::Matrix3d E;
  E << 0.4, 0.3, -0.2,  //
      0.3, 0.1, 0.25,   //
      -0.2, 0.25, -0.5;
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(E).eigenvalues().reverse();
  const double gap[3] = {e(0) - e(1), e(0) - e(2), e(1) - e(2)}, sum[3] = {e(0) + e(1), e(0) + e(2), e(1) + e(2)};
  std::printf("eigenvalues %.4f %.4f %.4f, gaps %.4f %.4f %.4f\n", e(0), e(1), e(2), gap[0], gap[1], gap[2]);
  const double ca[2] = {0.0125, 0.00625};
  Series s[2];
  for (int r = 0; r < 2; ++r) {
    std::vector<std::string> sets = {"wall.law=neo-hookean", "flow.kind=linear",
                                     "flow.gradient=[0.4, 0.3, -0.2, 0.3, 0.1, 0.25, -0.2, 0.25, -0.5]"};
    ca_sets(ca[r], 16, sets);
    s[r] = run("linear-flow-" + std::to_string(r), sets);
  }
  const char* names[3] = {"D12", "D13", "D23"};
  double c[3];
  for (double T : {4.0, 8.0, 16.0}) {
    const double theory = linear_theory(1.0, 3.0, 1.0, T);
    for (int k = 0; k < 3; ++k) {
      const double d1 = at(s[0], ca[0], T, k) / ca[0], d2 = at(s[1], ca[1], T, k) / ca[1];
      const double d0 = 2 * d2 - d1, want = theory * gap[k];
      c[k] = (d1 - d2) / (d0 * (ca[0] - ca[1]) * sum[k]);
      std::printf("T* = %g %s/Ca_s %.4f (Ca_s %g), %.4f (%g), extrapolated %.4f, theory %.4f, %+.2f %%; c = %.2f\n", T,
                  names[k], d1, ca[0], d2, ca[1], d0, want, 100 * (d0 / want - 1), c[k]);
      EXPECT_NEAR(d0 / want, 1.0, 0.03) << names[k] << " at T* = " << T;
    }
    EXPECT_NEAR(c[0] / c[2], 1.0, 0.14) << "T* = " << T;
  }
  // The preset flow.kind = "hyperbolic" (A = diag(1, −1, 0): e_1 = 1 along x, e_2 = 0 along z,
  // e_3 = −1 along y): Dxy = D13 has e_1 + e_3 = 0, hence no O(Ca_s) correction, so one run at
  // Ca_s = 0.0125 gives 2 × the theory (measured −1.23, −0.68, +0.23 % at T* = 4, 8, 16; band 3 %);
  // θ = 0 (measured ≤ 2.4e-8°); and D12, D23 (e_i + e_j = ±1) carry the general flow's c at
  // T* = 16 (c belongs to the capsule, its law and λ, in any pure strain): measured −9.95 and
  // −10.42 against −10.01 and −10.50, 0.6 and 0.8 % apart; band 2.4 %.
  std::vector<std::string> sets = {"wall.law=neo-hookean", "flow.kind=hyperbolic"};
  ca_sets(ca[0], 16, sets);
  const Series h = run("hyperbolic-flow", sets);
  for (double T : {4.0, 8.0, 16.0}) {
    const double theory = linear_theory(1.0, 3.0, 1.0, T);
    for (size_t i = 0; i < h.t.size(); ++i) {
      if (std::abs(h.t[i] - T * ca[0]) > 1e-9) continue;
      const double dxy = h.dxy[i] / ca[0];
      const double c12 = (h.d[i][0] / ca[0] / theory - 1) / ca[0], c23 = -(h.d[i][2] / ca[0] / theory - 1) / ca[0];
      std::printf(
          "hyperbolic T* = %g: Dxy/Ca_s %.4f (D13 %.4f), theory %.4f, %+.2f %%; theta %.2e; c from D12 %.2f, D23 "
          "%.2f\n",
          T, dxy, h.d[i][1] / ca[0], 2 * theory, 100 * (dxy / (2 * theory) - 1), h.theta[i], c12, c23);
      EXPECT_NEAR(dxy / (2 * theory), 1.0, 0.03) << "T* = " << T;
      EXPECT_LT(std::abs(h.theta[i]), 1e-6);
      if (T == 16.0) {
        EXPECT_NEAR(c12 / c[0], 1.0, 0.024);
        EXPECT_NEAR(c23 / c[2], 1.0, 0.024);
      }
    }
  }
}
