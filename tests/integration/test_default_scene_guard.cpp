// Verify that the default scene, run exactly as ./run.sh runs it (scenes/default.toml: s = 3,
// neo-Hookean, Ca_s = 0.6, λ = 1, adaptive RKC2 at tolerance 1e-3, to γ̇t = 10), still prints
// the steady Dxy and θ that README.md quotes, to within its time error.
// REGRESSION GUARD, NOT A VALIDATION: the pinned numbers are this code's own output (commit of
// this test), kept so that any change of the numerics or of a default shows up here. Their
// accuracy is established elsewhere: the converged value is 0.522503 (docs/performance.md,
// Richardson of s = 4, 5), 5.8e-4 above the default's. Time error, measured as the change when
// time.tolerance goes from 1e-3 to 1e-5 (104 → 312 steps): Dxy 3.9e-5, θ 0.0045°; the bands
// below are those errors (θ: 2×). A change larger than that must come with new numbers here and
// in README.md ("It prints steady Dxy = …").
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "process_helpers.hpp"

using namespace capsim;

namespace {
// The number after `"key": ` in the "steady" block of summary.json.
double steady_value(const std::string& summary, const std::string& key) {
  const size_t block = summary.find("\"steady\": {");
  const size_t at = summary.find("\"" + key + "\": ", block);
  if (block == std::string::npos || at == std::string::npos) {
    ADD_FAILURE() << "no steady " << key << " in " << summary;
    return NAN;
  }
  return std::stod(summary.substr(at + key.size() + 4));
}
}  // namespace

TEST(DefaultSceneGuard, SteadyDxyAndThetaAreTheQuotedOnes) {
  const std::string d = proc::temp_dir("default-scene");
  const std::string scene = std::string(std::getenv("CAPSIM_SOURCE_DIR")) + "/scenes/default.toml";
  ASSERT_EQ(proc::wait_for(proc::spawn({proc::bin("capsim"), "run", scene, "--out", d, "--quiet"}).pid,
                           std::chrono::seconds(300)),
            0);
  const std::string summary = proc::slurp(d + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  EXPECT_NEAR(steady_value(summary, "Dxy"), 0.522202, 4e-5);
  EXPECT_NEAR(steady_value(summary, "theta_deg"), 19.7115, 0.01);
  EXPECT_LT(steady_value(summary, "volume_error"), 1e-10);
}
