// Verify that, for a smooth finite deformation of the sphere (not an inflation), the energy,
// the largest tension and the nodal loads converge under mesh refinement, with observed
// orders from differences between consecutive meshes (N_E = 320 … 81920; the 162 nodes of the
// coarsest mesh are nodes of every finer one, same index): energy at second order, loads at
// the 150 valence-6 coarse nodes at first order (RMS) for every P1 mass; P2 (consistent
// mass): energy at fourth order, loads better than first order. (The O(1) load defect at
// the 12 valence-5 nodes is the same on every mesh, so differences hide it: test_inflation
// measures it against the exact solution.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "protocol/choices.hpp"  // kWallLaws: the laws' spellings
#include "shell_solver/membrane_solver.hpp"
#include "wall_test_mesh.hpp"

namespace capsim::wall {
namespace {

struct Mass {
  const char* name;
  MassMatrix mass;
  int order;
};
const Mass kMasses[] = {{"consistent", MassMatrix::kConsistent, 1},
                        {"row-sum", MassMatrix::kRowSum, 1},
                        {"voronoi", MassMatrix::kVoronoi, 1},
                        {"P2", MassMatrix::kConsistent, 2}};
constexpr int kCoarse = 2;  // compare at the 162 nodes of s = 2
constexpr int kFinest = 6;
// Observed order of the nodal loads at the valence-6 coarse nodes (RMS), s = 4 → 5:
// measured 1.1–1.7 depending on law and mass and still falling (docs/validation.md): P1 loads
// are first-order accurate pointwise. Guard at 1 − 0.1.
constexpr double kLoadRate = 0.9;
// P2, (320 − 1280) against (1280 − 5120): measured 1.37–1.46 for the loads (RMS), 3.99 for
// the energy. Guard at 1.2.
constexpr double kLoadRateP2 = 1.2;

TEST(MembraneConvergence, SelfConvergenceOfEnergyAndLoads) {
  std::vector<geo::Mesh> meshes, meshes_p2;
  for (int s = kCoarse; s <= kFinest; ++s) meshes.push_back(testing::icosphere(s));
  for (int s = kCoarse; s < kFinest; ++s) meshes_p2.push_back(testing::icosphere_p2(s));
  const int nc = meshes[0].num_nodes();
  std::vector<int> valence(nc, 0);
  for (int e = 0; e < meshes[0].num_elements(); ++e)
    for (int k = 0; k < 3; ++k) ++valence[meshes[0].T(e, k)];

  std::printf("%-11s %-10s %-6s %-10s %-10s %-10s %-10s %-10s  (differences to the next mesh)\n", "law", "mass", "N_E",
              "energy", "T_max", "q_rms6", "q_max6", "q_max5");
  for (Law law : {Law::kNeoHookean, Law::kSkalak, Law::kHooke}) {
    for (const Mass& mass : kMasses) {
      MembraneOptions o;
      o.law = law;
      o.mass = mass.mass;
      std::vector<MembraneResult> r;
      for (const auto& m : mass.order == 1 ? meshes : meshes_p2) {
        r.push_back(MembraneSolver(m, o).evaluate(testing::deform(m.X)));
        ASSERT_EQ(r.back().status, WallStatus::kOk) << r.back().message;
      }
      // Differences between consecutive levels at the coarse nodes: d_s = |q_s − q_{s+1}|,
      // whose ratio gives the order without a reference solution.
      const double qscale = r.back().load.topRows(nc).rowwise().norm().maxCoeff();
      std::vector<double> d_w, d_t, d_rms6, d_max6, d_max5;
      const auto& ms = mass.order == 1 ? meshes : meshes_p2;
      for (size_t k = 0; k + 1 < ms.size(); ++k) {
        double s2 = 0.0, m6 = 0.0, m5 = 0.0;
        int n6 = 0;
        for (int i = 0; i < nc; ++i) {
          const double d = (r[k].load.row(i) - r[k + 1].load.row(i)).norm() / qscale;
          if (valence[i] == 6) {
            s2 += d * d;
            ++n6;
            m6 = std::max(m6, d);
          } else {
            m5 = std::max(m5, d);
          }
        }
        d_w.push_back(std::abs(r[k].energy - r[k + 1].energy) / r.back().energy);
        d_t.push_back(std::abs(r[k].tension_max - r[k + 1].tension_max) / r.back().tension_max);
        d_rms6.push_back(std::sqrt(s2 / n6));
        d_max6.push_back(m6);
        d_max5.push_back(m5);
        std::printf("%-11s %-10s %-6d %-10.3e %-10.3e %-10.3e %-10.3e %-10.3e\n",
                    capsim::protocol::kWallLaws.spelling(law), mass.name, ms[k].num_elements(), d_w.back(), d_t.back(),
                    d_rms6.back(), d_max6.back(), d_max5.back());
      }
      auto rate = [](const std::vector<double>& e, size_t k) { return std::log2(e[k - 1] / e[k]); };
      const size_t k = d_w.size() - 1;  // P1: (s = 4 − 5) against (s = 5 − 6); P2: 3 − 4, 4 − 5
      std::printf("    rates: energy %.2f  T_max %.2f  q_rms6 %.2f  q_max6 %.2f  q_max5 %.2f\n", rate(d_w, k),
                  rate(d_t, k), rate(d_rms6, k), rate(d_max6, k), rate(d_max5, k));
      EXPECT_GT(rate(d_w, k), (mass.order == 1 ? 2.0 : 4.0) - 0.2)
          << capsim::protocol::kWallLaws.spelling(law) << " " << mass.name;
      EXPECT_GT(rate(d_rms6, k), mass.order == 1 ? kLoadRate : kLoadRateP2)
          << capsim::protocol::kWallLaws.spelling(law) << " " << mass.name;
    }
  }
}

}  // namespace
}  // namespace capsim::wall
