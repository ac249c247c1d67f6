// Verify that the membrane solver reproduces the inflation of a spherical capsule (seed
// section 4.1): imposing x = λ X on the icosphere, the element tensions equal the exact
// equal-biaxial tensions of Eq. 4.2–4.4 for λ from 1 to 2 and each law, the discrete Laplace
// balance Σ_i F_i·x_i = 2 T A holds to round-off, and the nodal load q approaches p n with
// p = 2T/λ (Eq. 4.5) at the orders measured here for P1 with the consistent, row-sum lumped
// and Voronoi lumped mass, and for P2 with the consistent mass. Prints the error table of
// docs/validation.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "geometry/icosphere.hpp"
#include "protocol/choices.hpp"  // kWallLaws: the laws' spellings
#include "shell_solver/mass_matrix.hpp"
#include "shell_solver/membrane_solver.hpp"
#include "wall_test_mesh.hpp"

namespace capsim::wall {
namespace {

// Exact tension under equal biaxial stretch λ. Per unit reference area the strain energy is
// w(λ) with I1 = 2λ² − 2, I2 = λ⁴ − 1; the deformed area is λ² per unit reference area, so the
// virtual work δw = T δ(λ²) gives T = w'(λ)/(2λ):
//   GH: w = G/4 (2I1 − 2I2 + I1²/(1−ν)) → T = G (λ² − 1)(1 + ν)/(1 − ν)        (Eq. 4.2)
//   NH: w = G/2 (2λ² − 3 + λ⁻⁴)          → T = G (1 − λ⁻⁶)                     (Eq. 4.3)
//   SK: w = G/4 (I1² + 2I1 − 2I2 + C I2²) → T = G (λ² − 1 + C λ²(λ⁴ − 1))      (Eq. 4.4)
// (SK: w'(λ) = G/4 (8λ(2λ² − 2) + 8λ − 8λ³ + 8Cλ³(λ⁴ − 1)) = 2Gλ (λ² − 1 + Cλ²(λ⁴ − 1)).)
double exact_tension(const MembraneOptions& o, double l) {
  const double G = o.shear_modulus;
  switch (o.law) {
    case Law::kHooke:
      return G * (l * l - 1.0) * (1.0 + o.poisson) / (1.0 - o.poisson);
    case Law::kNeoHookean:
      return G * (1.0 - std::pow(l, -6.0));
    case Law::kSkalak:
      return G * (l * l - 1.0 + o.skalak_c * l * l * (std::pow(l, 4.0) - 1.0));
  }
  return 0.0;
}

// Relative errors, each the maximum over the stretches λ ∈ kStretches.
struct InflationError {
  double normal_max = 0.0;   ///< max over nodes of |q·n − p| / p   (nodal pressure)
  double normal_max6 = 0.0;  ///< the same over the valence-6 vertices only
  double vector_mid = 0.0;   ///< P2: max over the mid-edge nodes of |q − p n| / p
  double normal_rms = 0.0;   ///< RMS over nodes of (q·n − p) / p
  double normal_mean = 0.0;  ///< |mean over nodes of q·n − p| / p  (one pressure per λ)
  double vector_max = 0.0;   ///< max over nodes of |q − p n| / p    (normal + tangential)
  double tension = 0.0;      ///< max over elements of |T_i − T| / T
  double laplace = 0.0;      ///< |Σ_i F_i·x_i − 2 T A| / (2 T A), F = ∂W/∂x
};

const std::vector<double> kStretches = {1.05, 1.25, 1.5, 1.75, 2.0};

InflationError inflate(const geo::Mesh& mesh, const MembraneOptions& o) {
  const MembraneSolver solver(mesh, o);
  std::vector<int> valence(mesh.num_nodes(), 0);
  for (int e = 0; e < mesh.num_elements(); ++e)
    for (int k = 0; k < 3; ++k) ++valence[mesh.T(e, k)];
  InflationError err;
  for (double l : kStretches) {
    const geo::Points x = l * mesh.X;
    const MembraneResult r = solver.evaluate(x);
    EXPECT_EQ(r.status, WallStatus::kOk) << r.message;
    const double T = exact_tension(o, l);
    const double p = 2.0 * T / l;  // Eq. 4.5, radius λ of the inflated unit sphere
    double sum = 0.0, sum2 = 0.0, work = 0.0, area = 0.0;
    for (int i = 0; i < mesh.num_nodes(); ++i) {
      const Eigen::Vector3d n = x.row(i).normalized();
      const Eigen::Vector3d q = r.load.row(i);
      const double en = (q.dot(n) - p) / p;
      sum += en;
      sum2 += en * en;
      err.normal_max = std::max(err.normal_max, std::abs(en));
      if (valence[i] == 6) err.normal_max6 = std::max(err.normal_max6, std::abs(en));
      err.vector_max = std::max(err.vector_max, (q - p * n).norm() / p);
      if (valence[i] == 0) err.vector_mid = std::max(err.vector_mid, (q - p * n).norm() / p);
      work += r.internal_force.row(i).dot(x.row(i));
    }
    err.normal_mean = std::max(err.normal_mean, std::abs(sum / mesh.num_nodes()));
    err.normal_rms = std::max(err.normal_rms, std::sqrt(sum2 / mesh.num_nodes()));
    for (int e = 0; e < mesh.num_elements(); ++e) {
      err.tension = std::max(
          {err.tension, std::abs(r.element_tension_max(e) - T) / T, std::abs(r.element_tension_min(e) - T) / T});
    }
    area = consistent_mass_matrix(x, mesh.T).sum();  // 1ᵀM1 = ∫ 1 dS (flat or curved)
    err.laplace = std::max(err.laplace, std::abs(work - 2.0 * T * area) / (2.0 * T * area));
  }
  return err;
}

std::vector<MembraneOptions> laws() {
  MembraneOptions gh, nh, sk;  // the seed's parameters of Fig. 4.1: ν_s = 0.5, C = 1
  gh.law = Law::kHooke;
  gh.poisson = 0.5;
  nh.law = Law::kNeoHookean;
  sk.law = Law::kSkalak;
  sk.skalak_c = 1.0;
  return {gh, nh, sk};
}

struct Mass {
  const char* name;
  MassMatrix mass;
};
const Mass kMasses[] = {
    {"consistent", MassMatrix::kConsistent}, {"row-sum", MassMatrix::kRowSum}, {"voronoi", MassMatrix::kVoronoi}};
constexpr int kP2 = 3;  // index of the P2 (consistent mass) results

// Mean edge length, the h of the convergence rates.
double mesh_size(const geo::Mesh& m) {
  double s = 0.0;
  for (int e = 0; e < m.num_elements(); ++e) {
    for (int k = 0; k < 3; ++k) s += (m.X.row(m.T(e, k)) - m.X.row(m.T(e, (k + 1) % 3))).norm();
  }
  return s / (3.0 * m.num_elements());
}

double rate(double e0, double e1, double h0, double h1) { return std::log(e0 / e1) / std::log(h0 / h1); }

class Inflation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (int s = 2; s <= 4; ++s) meshes_.push_back(testing::icosphere(s));
    for (int s = 1; s <= 4; ++s) meshes_p2_.push_back(testing::icosphere_p2(s));
    std::printf("%-11s %-10s %-5s %-7s %-9s %-9s %-9s %-9s %-9s %-9s %-9s\n", "law", "mass", "N_E", "h", "pn_max",
                "pn_max6", "pn_rms", "pn_mean", "q_max", "T_el", "laplace");
    for (const auto& o0 : laws()) {
      for (const Mass& mass : kMasses) {
        MembraneOptions o = o0;
        o.mass = mass.mass;
        for (const auto& mesh : meshes_) {
          const InflationError e = inflate(mesh, o);
          std::printf("%-11s %-10s %-5d %-7.4f %-9.2e %-9.2e %-9.2e %-9.2e %-9.2e %-9.2e %-9.2e\n",
                      capsim::protocol::kWallLaws.spelling(o.law), mass.name, mesh.num_elements(), mesh_size(mesh),
                      e.normal_max, e.normal_max6, e.normal_rms, e.normal_mean, e.vector_max, e.tension, e.laplace);
          errors_[static_cast<int>(o.law)][&mass - kMasses].push_back(e);
        }
      }
      for (const auto& mesh : meshes_p2_) {  // P2 curved elements, consistent mass
        const InflationError e = inflate(mesh, o0);
        std::printf("%-11s %-10s %-5d %-7.4f %-9.2e %-9.2e %-9.2e %-9.2e %-9.2e %-9.2e %-9.2e  q_max mid-edge %.2e\n",
                    capsim::protocol::kWallLaws.spelling(o0.law), "P2", mesh.num_elements(), mesh_size(mesh),
                    e.normal_max, e.normal_max6, e.normal_rms, e.normal_mean, e.vector_max, e.tension, e.laplace,
                    e.vector_mid);
        errors_[static_cast<int>(o0.law)][kP2].push_back(e);
      }
    }
  }
  static const std::vector<InflationError>& errors(Law law, int mass) { return errors_[static_cast<int>(law)][mass]; }
  static inline std::vector<geo::Mesh> meshes_;
  static inline std::vector<geo::Mesh> meshes_p2_;
  static inline std::vector<InflationError> errors_[3][4];
};

TEST_F(Inflation, ElementTensionsAndLaplaceBalanceAreExact) {
  // Every flat triangle is scaled by exactly λ, so its stretches are exact and so are its
  // tensions; W is homogeneous in the positions at equal stretch, hence Σ F_i·x_i = 2 T A.
  for (const auto& o : laws()) {
    for (int m = 0; m <= kP2; ++m) {
      for (const auto& e : errors(o.law, m)) {
        EXPECT_LT(e.tension, 1e-12) << capsim::protocol::kWallLaws.spelling(o.law);
        EXPECT_LT(e.laplace, 1e-12) << capsim::protocol::kWallLaws.spelling(o.law);
      }
    }
  }
}

TEST_F(Inflation, RelativeLoadErrorIsTheSameForEveryLaw) {
  // q = T × (a function of the mesh alone) when all tensions equal T: the relative error is
  // law-independent, so one table serves the three laws.
  for (int m = 0; m <= kP2; ++m) {
    for (size_t k = 0; k < errors(Law::kHooke, m).size(); ++k) {
      const auto& gh = errors(Law::kHooke, m)[k];
      for (Law law : {Law::kNeoHookean, Law::kSkalak}) {
        const auto& e = errors(law, m)[k];
        EXPECT_NEAR(e.normal_max, gh.normal_max, 1e-9 + 1e-9 * gh.normal_max);
        EXPECT_NEAR(e.vector_max, gh.vector_max, 1e-9 + 1e-9 * gh.vector_max);
        EXPECT_NEAR(e.normal_mean, gh.normal_mean, 1e-9 + 1e-9 * gh.normal_mean);
      }
    }
  }
}

TEST_F(Inflation, ConsistentMassConvergesInTheMeanAtSecondOrder) {
  const auto& e = errors(Law::kNeoHookean, 0);
  const double h[] = {mesh_size(meshes_[0]), mesh_size(meshes_[1]), mesh_size(meshes_[2])};
  for (int k = 1; k < 3; ++k) {
    const double r_mean = rate(e[k - 1].normal_mean, e[k].normal_mean, h[k - 1], h[k]);
    const double r_rms = rate(e[k - 1].normal_rms, e[k].normal_rms, h[k - 1], h[k]);
    std::printf("consistent N_E %d: rate(pn_mean) %.3f rate(pn_rms) %.3f\n", meshes_[k].num_elements(), r_mean, r_rms);
    EXPECT_GT(r_mean, 2.0 - 0.1);
    EXPECT_GT(r_rms, 1.0 - 0.1);
  }
  // Pointwise, the P1 consistent projection does NOT converge at the 12 valence-5 nodes of the
  // icosphere (O(1) defect of the cotangent curvature force there, spread by M⁻¹): measured
  // 34 % at every s. Guard the measured level so a regression shows.
  EXPECT_LT(e[2].normal_max, 0.35);
}

TEST_F(Inflation, RowSumLumpingHasItsValenceFiveLimit) {
  // At a vertex with a regular ring of n neighbours on a sphere, F·n / A_bary → (2T/R) ·
  // (3/4) / cos²(π/n) as h → 0 (F from the cotangent formula, A_bary = Σ A_e/3): exact for
  // n = 6, +14.59 % for n = 5. Derivation in docs/validation.md.
  const auto& e = errors(Law::kNeoHookean, 1);
  const double limit5 = 0.75 / std::pow(std::cos(std::numbers::pi / 5.0), 2) - 1.0;
  EXPECT_NEAR(e[2].normal_max, limit5, 0.002);
  const double h1 = mesh_size(meshes_[1]), h2 = mesh_size(meshes_[2]);
  const double r_rms = rate(e[1].normal_rms, e[2].normal_rms, h1, h2);
  EXPECT_GT(r_rms, 1.0 - 0.1);
}

TEST_F(Inflation, VoronoiLumpingGivesTheExactPressureAndAConvergingTangentialError) {
  // On a mesh inscribed in a sphere (x_i − x_j)·x_i = |x_i − x_j|²/2, so the cotangent force
  // satisfies F_i·n_i = T (2/R) A_Voronoi,i exactly: the nodal pressure is exact, only the
  // tangential part of q is a discretisation error, converging at first order.
  const auto& e = errors(Law::kNeoHookean, 2);
  const double h[] = {mesh_size(meshes_[0]), mesh_size(meshes_[1]), mesh_size(meshes_[2])};
  for (int k = 0; k < 3; ++k) EXPECT_LT(e[k].normal_max, 1e-12);
  for (int k = 1; k < 3; ++k) {
    const double r = rate(e[k - 1].vector_max, e[k].vector_max, h[k - 1], h[k]);
    std::printf("voronoi N_E %d: rate(q_max) %.3f\n", meshes_[k].num_elements(), r);
    EXPECT_GT(r, 1.0 - 0.1);
  }
}

TEST_F(Inflation, P2ConvergesPointwiseAtSecondOrder) {
  // Curved P2 elements (the seed's membrane element), consistent mass: the nodal load
  // converges everywhere, the valence-5 vertices included.
  const auto& e = errors(Law::kNeoHookean, kP2);
  for (size_t k = 1; k < e.size(); ++k) {
    const double h0 = mesh_size(meshes_p2_[k - 1]), h1 = mesh_size(meshes_p2_[k]);
    const double r_max = rate(e[k - 1].vector_max, e[k].vector_max, h0, h1);
    const double r_mean = rate(e[k - 1].normal_mean, e[k].normal_mean, h0, h1);
    std::printf("P2 N_E %d: rate(q_max) %.3f rate(pn_mean) %.3f\n", meshes_p2_[k].num_elements(), r_max, r_mean);
    if (k >= 2) {
      EXPECT_GT(r_max, 2.0 - 0.1);
      EXPECT_GT(r_mean, 2.0 - 0.1);
    }
  }
  EXPECT_LT(e.back().vector_max, 4e-3);    // measured 3.76e-3 at N_E = 5120 (at vertices)
  EXPECT_LT(e.back().vector_mid, 2.5e-4);  // measured 2.03e-4 at the mid-edge nodes
}

TEST(InflationOnMakeSphere, BothBaseSolidsConvergeToTheExactPressure) {
  // Both base solids of geo::make_sphere against the exact inflation pressure (Eq. 4.5), no
  // stored values: the octahedron base has 6 valence-4 vertices, where the P1 pointwise defect
  // is larger (consistent mass: 116 %, against 34 % on the icosahedron) and does not converge,
  // but the mean pressure (P1) and the P2 nodal load converge at second order on both.
  // Measured (finest pair): P1 pn_mean orders 2.00 / 2.00, P2 q_max orders 1.92 / 1.93
  // (icosahedron / octahedron); finest P2 q_max 3.76e-3 (N_E = 5120) / 3.23e-3 (8192).
  MembraneOptions o;
  o.law = Law::kNeoHookean;
  for (auto base : {geo::BaseSolid::kIcosahedron, geo::BaseSolid::kOctahedron}) {
    const char* bname = base == geo::BaseSolid::kIcosahedron ? "icosahedron" : "octahedron";
    std::vector<double> h, mean1, e2;
    const int s_max = base == geo::BaseSolid::kIcosahedron ? 4 : 5;  // octahedron: N_E ≤ 8192
    for (int s = s_max - 1; s <= s_max; ++s) {
      const geo::Mesh m1 = geo::make_sphere(base, s, 1), m2 = geo::make_sphere(base, s, 2);
      ASSERT_TRUE(geo::check_closed_surface(m1).ok);
      const InflationError a = inflate(m1, o), b = inflate(m2, o);
      h.push_back(mesh_size(m1));
      mean1.push_back(a.normal_mean);
      e2.push_back(b.vector_max);
      std::printf("make_sphere %-11s N_E %5d: P1 q_max %.3e pn_mean %.3e | P2 q_max %.3e pn_mean %.3e\n", bname,
                  m1.num_elements(), a.vector_max, a.normal_mean, b.vector_max, b.normal_mean);
    }
    EXPECT_GT(rate(mean1[0], mean1[1], h[0], h[1]), 1.9) << bname;
    EXPECT_GT(rate(e2[0], e2[1], h[0], h[1]), 1.8) << bname;
    EXPECT_LT(e2[1], 7.5e-3) << bname;  // ≤ 2.3× the measured finest P2 error
  }
}

}  // namespace
}  // namespace capsim::wall
