// Verify the coupled capsule with a bending wall end to end (seed section 4.2, Fig. 4.2):
// `capsim run` with wall.model = "shell" (MITC3, α = 0.01, neo-Hookean mid-surface,
// Ca_s = 0.6, N_E = 320) completes, solves the rotations every step (newton_iterations > 0),
// keeps the volume, and follows the membrane run's Dxy(t): at α = 0.01 the bending stiffness
// is ~α² G_s, so the shell and the membrane agree to well below the plotting accuracy of Fig.
// 4.2 (measured here: ≤ 1.4e-5 relative to t = 0.6; docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "orchestrator/outputs/outputs.hpp"
#include "tests/integration/process_helpers.hpp"

using namespace capsim;

namespace {
int run_capsim(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {proc::bin("capsim")};
  argv.insert(argv.end(), args.begin(), args.end());
  return proc::wait_for(proc::spawn(argv).pid, std::chrono::seconds(120));
}
std::string scene() { return capsim::test::source_path("scenes/default.toml"); }
}  // namespace

TEST(ShellCoupled, ShellRunFollowsTheMembraneRun) {
  const std::string shell = proc::temp_dir("shell-run"), membrane = proc::temp_dir("membrane-run");
  for (const auto& [dir, model] : {std::pair{shell, "shell"}, std::pair{membrane, "membrane"}})
    ASSERT_EQ(run_capsim({"run", scene(), "--out", dir, "--quiet", "--set", std::string("wall.model=") + model, "--set",
                          "wall.thickness=0.01", "--set", "mesh.subdivisions=2", "--set", "solvers.threads=1", "--set",
                          "time.t_end=0.6", "--set", "output.every=0.2"}),
              0)
        << model;
  const std::string summary = proc::slurp(shell + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  const orch::Table s = orch::read_csv(shell + "/timeseries.csv"), m = orch::read_csv(membrane + "/timeseries.csv");
  ASSERT_EQ(s.rows.size(), m.rows.size());
  ASSERT_GE(s.rows.size(), 4u);
  for (size_t i = 1; i < s.rows.size(); ++i) {
    const double ds = s.rows[i][s.col("Dxy")], dm = m.rows[i][m.col("Dxy")];
    EXPECT_GT(dm, 0.05);
    std::printf("t = %.1f: Dxy shell %.8f membrane %.8f, relative difference %.2e\n", s.rows[i][s.col("t")], ds, dm,
                std::abs(ds - dm) / dm);
    // Measured relative differences 1.1e-6, 6.6e-6, 1.37e-5 at t = 0.2, 0.4, 0.6: ≤ 2.9× looser.
    EXPECT_NEAR(ds, dm, 4e-5 * dm) << "t = " << s.rows[i][s.col("t")];
    EXPECT_GE(s.rows[i][s.col("newton_iterations")], 1.0);
    EXPECT_LE(s.rows[i][s.col("newton_iterations")], 6.0);
    // The bending wall stores slightly more energy than the membrane alone.
    EXPECT_GT(s.rows[i][s.col("energy")], m.rows[i][m.col("energy")]);
    EXPECT_LT(s.rows[i][s.col("volume_error")], 1e-3);
  }
}

// The directors are the wall state: checkpointed by the orchestrator and sent back as the warm
// start, so a resumed shell run continues exactly as the uninterrupted one.
TEST(ShellCoupled, ResumedShellRunContinuesTheSameRun) {
  const std::string whole = proc::temp_dir("shell-whole"), part = proc::temp_dir("shell-part");
  const std::vector<std::string> common = {"--quiet",
                                           "--set",
                                           "wall.model=shell",
                                           "--set",
                                           "wall.thickness=0.01",
                                           "--set",
                                           "mesh.subdivisions=1",
                                           "--set",
                                           "solvers.threads=1",
                                           "--set",
                                           "output.every=0.1",
                                           "--set",
                                           "output.checkpoint_every=0.2"};
  std::vector<std::string> a = {"run", scene(), "--out", whole, "--set", "time.t_end=0.6"};
  a.insert(a.end(), common.begin(), common.end());
  ASSERT_EQ(run_capsim(a), 0);
  std::vector<std::string> b = {"run", scene(), "--out", part, "--set", "time.t_end=0.4"};
  b.insert(b.end(), common.begin(), common.end());
  ASSERT_EQ(run_capsim(b), 0);
  ASSERT_EQ(run_capsim({"resume", part, "--quiet", "--t-end", "0.6"}), 0);
  const orch::Table w = orch::read_csv(whole + "/timeseries.csv"), p = orch::read_csv(part + "/timeseries.csv");
  ASSERT_EQ(w.rows.back()[w.col("t")], p.rows.back()[p.col("t")]);
  EXPECT_NEAR(p.rows.back()[p.col("Dxy")], w.rows.back()[w.col("Dxy")], 1e-12);
  EXPECT_NEAR(p.rows.back()[p.col("energy")], w.rows.back()[w.col("energy")], 1e-12);
}

TEST(ShellCoupled, BadShellParametersAreRefused) {
  const std::string d = proc::temp_dir("shell-bad");
  EXPECT_NE(run_capsim({"run", scene(), "--out", d, "--quiet", "--set", "wall.model=shell", "--set", "wall.poisson=0.7",
                        "--set", "mesh.subdivisions=1", "--set", "time.t_end=0.1"}),
            0);
}
