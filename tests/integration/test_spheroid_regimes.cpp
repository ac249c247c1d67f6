// CI-sized version of docs/validation.md, "Chapters 6-7: spheroidal capsules" (the full study is
// the slow test spheroid_study): the C2SK capsule (scenes/c2sk.toml, prolate a/b = 2, Skalak C = 1)
// started off the shear plane at ζ0 = 45° at Ca_s = 0.2 heads for the rolling state of seed
// §6.3.3 — its long axis towards the vorticity axis — with its elastic energy falling towards the
// rolling value (seed Fig. 6.7). 162 nodes (s = 2, P1) to γ̇t = 40, about 15 s here; it turns red
// if the spheroid's mechanics, its motion diagnostics or the period analysis break.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "analysis/motion_analysis.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"
#include "run_helpers.hpp"

using namespace capsim;

TEST(SpheroidRegimes, OffPlaneC2skAtLowCapillaryNumberHeadsForRolling) {
  const std::string d = proc::temp_dir("c2sk-rolling");
  const std::string scene = capsim::test::source_path("scenes/c2sk.toml");
  ASSERT_EQ(
      proc::run_capsim({"run", scene, "--out", d, "--quiet", "--set", "mesh.subdivisions=2", "--set", "mesh.element=p1",
                        "--set", "solvers.threads=1", "--set", "flow.capillary=0.2", "--set",
                        "capsule.orientation_deg=45", "--set", "time.t_end=40", "--set", "output.checkpoint_every=0"},
                       std::chrono::seconds(300)),
      0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  const analysis::MotionAnalysis m = analysis::analyze_motion(analysis::motion_series(t.columns, t.rows));
  // The membrane tank-treads about the axis: the marker turns, more slowly than a rigid body of
  // revolution spinning about the vorticity axis at γ̇/2 (period 4π = 12.57, the Ca_s → 0 limit):
  // 16.37 measured here; the settled rolling periods of the P1 s = 3 study rise with Ca_s from
  // 14.40 (Ca_s = 0.1) to 20.19 (0.9) (bench/results/study-c2sk.csv, study-hysteresis-phases.csv).
  ASSERT_EQ(m.period_source, "marker") << m.reason;
  EXPECT_GT(m.period, 4 * std::numbers::pi);
  EXPECT_LT(m.period, 20.19);
  // The period averages of ζ and ξ fall at every row where they are defined (measured: ζ̄ from
  // 50.2° at γ̇t = 8.5 to 28.0° at 31.5, ξ̄ from 48.7° to 26.5°); towards rolling, ζ̄ ends below
  // 0.7 ζ0 = 31.5° (measured 28.0°, 0.62 ζ0) and E̅ below its first defined value by 5 %
  // (measured 9.4 %: 1.505 → 1.364 μγ̇ℓ³; E̅ itself is not monotone, it rises by ≤ 0.02 twice).
  const auto& zeta = m.moving_average.at("zeta_deg");
  const auto& xi = m.moving_average.at("xi_deg");
  const auto& energy = m.moving_average.at("energy");
  long first = -1, last = -1, rows = 0;
  for (size_t i = 0; i < m.t.size(); ++i) {
    if (!std::isfinite(zeta[i])) continue;
    if (first < 0) first = static_cast<long>(i);
    if (last >= 0) {
      EXPECT_LT(zeta[i], zeta[static_cast<size_t>(last)]) << "t = " << m.t[i];
      EXPECT_LT(xi[i], xi[static_cast<size_t>(last)]) << "t = " << m.t[i];
    }
    last = static_cast<long>(i), ++rows;
  }
  ASSERT_GT(rows, 30);
  EXPECT_GT(zeta[static_cast<size_t>(first)], 45.0);  // the first turn tilts the axis up (50.2° measured)
  EXPECT_LT(zeta[static_cast<size_t>(last)], 0.7 * 45.0);
  EXPECT_LT(energy[static_cast<size_t>(last)], 0.95 * energy[static_cast<size_t>(first)]);
  EXPECT_LT(std::abs(t.rows.back()[t.col("volume_error")]), 1e-10);
}

// CI-sized version of the relaxation test of seed Fig. 7.6b (docs/validation.md, "The relaxation
// test of Fig. 7.6b"; scenes/relaxation_oblate.toml): the oblate capsule at Ca_s = 2 rolls with its
// short axis in the shear plane (ζ ≈ 90°) and its apex near the vorticity axis; when the far flow
// stops (flow.stop_at) the relaxing shape's revolution axis swings back to the apex: ζ falls
// towards ξ, which stays put. 162 nodes (s = 2), the flow stopped at γ̇t = 20, to 50: about 2 s.
// Measured: ζ 88.97° at the stop, falling at every row to 11.87° at 50; ξ 9.84° → 8.48° (at most
// 1.97° off its value at the stop); E at 50 is 0.23 % of its value at the stop.
TEST(SpheroidRegimes, RollingOblateRelaxesToItsApexWhenTheFlowStops) {
  const std::string d = proc::temp_dir("oblate-relaxation");
  const std::string scene = capsim::test::source_path("scenes/relaxation_oblate.toml");
  ASSERT_EQ(proc::run_capsim(
                {"run", scene, "--out", d, "--quiet", "--set", "mesh.subdivisions=2", "--set", "solvers.threads=1",
                 "--set", "flow.stop_at=20", "--set", "time.t_end=50", "--set", "output.checkpoint_every=0"},
                std::chrono::seconds(300)),
            0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  const size_t tc = t.col("t"), zc = t.col("zeta_deg"), xc = t.col("xi_deg"), ec = t.col("energy");
  size_t stop = 0;
  while (stop < t.rows.size() && t.rows[stop][tc] < 20.0 - 1e-9) ++stop;
  ASSERT_LT(stop + 10, t.rows.size());
  const auto& at_stop = t.rows[stop];
  const auto& end = t.rows.back();
  EXPECT_NEAR(end[tc], 50.0, 1e-9);
  EXPECT_GT(at_stop[zc], 85.0);  // rolling: the short axis in the shear plane
  for (size_t i = stop + 1; i < t.rows.size(); ++i) {
    EXPECT_LT(t.rows[i][zc], t.rows[i - 1][zc]) << "t = " << t.rows[i][tc];
    EXPECT_LT(std::abs(t.rows[i][xc] - at_stop[xc]), 2.5) << "t = " << t.rows[i][tc];
  }
  EXPECT_LT(end[zc], 15.0);
  EXPECT_LT(end[zc] - end[xc], 5.0);
  EXPECT_LT(end[ec], 0.01 * at_stop[ec]);
}
