// Verify that a capsule far from the frame's origin runs through `capsim run` with both real
// servers as the same capsule at the origin does, moved: in uniaxial extension (velocity gradient
// diag(1, −1/2, −1/2)) a capsule drifts along the unstable axis (300-500 radii by γ̇t ≈ 23 in the
// studies at Ca ≥ 0.45), and the run must then neither stop (the tip is found from the centroid,
// no diagnostic ends a run) nor lose digits. A prolate spheroid (a/b = 1.5, its axis tilted 30°
// from e_z about e_x: no degenerate axis, no node on the shear plane) written 400 radii along e_x
// (a file shape read as written, its own stress-free shape) flies off to ≈ 400 e^{γ̇t} ≈ 3000
// radii by γ̇t = 2. With a fixed step and the full quadrature rule (the distance-adaptive rule's
// choice per element pair flips on a rounding-level change of a distance, which moves the rows by
// ~1e-10 at any offset from 40 radii on) the two runs take the same steps, and the flow is
// linear, so every shape column, the tracked axis, the tip and the material pole relative to the
// marker node, the wall's energy and tensions and the volume agree with the run at the origin to
// the rounding of the moved positions, |x| ε ≈ 3e-13, times what the run's arithmetic grows it
// by (measured: ≤ 2e-12 in the shape columns). The error-controlled integrator completes the same
// run.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "geometry/icosphere.hpp"
#include "io/surface_files.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"

using namespace capsim;

namespace {

constexpr double kFar = 400.0;  // radii along e_x, the unstable axis

orch::Table run(const std::string& dir, const std::string& mesh, const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {
      proc::bin("capsim"), "run", capsim::test::source_path("scenes/default.toml"), "--out", dir, "--quiet"};
  for (const std::string& s :
       {std::string("capsule.shape=file"), "capsule.mesh_file=" + mesh, std::string("capsule.mesh_scaling=none"),
        std::string("solvers.threads=1"), std::string("flow.kind=linear"),
        std::string("flow.gradient=[1,0,0,0,-0.5,0,0,0,-0.5]"), std::string("flow.capillary=0.1"),
        std::string("wall.wrinkling=tension-field"), std::string("time.t_end=2"), std::string("output.every=0.25"),
        std::string("output.vtk_every=0")})
    argv.insert(argv.end(), {"--set", s});
  for (const std::string& s : extra) argv.insert(argv.end(), {"--set", s});
  EXPECT_EQ(proc::wait_for(proc::spawn(argv).pid, std::chrono::seconds(240)), 0) << dir;
  EXPECT_NE(proc::slurp(dir + "/summary.json").find("\"status\": \"completed\""), std::string::npos) << dir;
  return orch::read_csv(dir + "/timeseries.csv");
}

double at(const orch::Table& t, size_t row, const std::string& c) { return t.rows[row][t.col(c)]; }

struct Pair {
  orch::Table near, far;
};

Pair near_and_far(const std::string& name, const std::vector<std::string>& extra) {
  const std::string d = proc::temp_dir(name);
  geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  geo::map_to_spheroid(m.X, 1.5, 30.0);
  io::write_off(d + "/near.off", m.X, m.T);
  m.X.col(0).array() += kFar;
  io::write_off(d + "/far.off", m.X, m.T);
  return {run(d + "/near", d + "/near.off", extra), run(d + "/far", d + "/far.off", extra)};
}

}  // namespace

TEST(FarCapsuleRun, FixedStepsFarFromTheOriginGiveTheRowsOfTheCapsuleAtTheOrigin) {
  const Pair p = near_and_far("far-fixed", {"time.integrator=rkc2", "time.dt=0.05", "solvers.fluid_quadrature=full"});
  ASSERT_EQ(p.far.rows.size(), 9u);
  ASSERT_EQ(p.near.rows.size(), p.far.rows.size());
  const size_t n = p.far.rows.size() - 1;
  ASSERT_NEAR(at(p.far, n, "t"), 2.0, 1e-12);
  // It did fly off along the unstable axis (the marker node sits on the capsule's +x side).
  EXPECT_GT(at(p.far, n, "marker_x"), 0.9 * kFar * std::exp(2.0));
  EXPECT_EQ(at(p.far, n, "step"), at(p.near, n, "step"));
  // The spheroid turned from 30° onto the extension axis (ζ = 90°) and stretched along it.
  EXPECT_NEAR(at(p.near, n, "zeta_deg"), 90.0, 1e-6);
  EXPECT_GT(at(p.near, n, "L1"), at(p.near, 1, "L1") + 0.05);
  // The rounding of a position at the far run's largest |x|; measured differences are ≤ 6
  // (shape columns, volume, the tip and the pole from the marker) and ≤ 150 (the wall's energy,
  // tensions, normal load: maxima over elements of quantities ~ strain / Δx) times it.
  const double rounding = kFar * std::exp(2.0) * 2.2e-16;
  for (size_t i = 0; i <= n; ++i) {
    for (const char* k : {"Dxy", "D12", "D13", "D23", "L1", "L2", "L3", "area", "volume", "r_max", "r_min", "D_r",
                          "D_section", "axis_x", "axis_y", "axis_z", "volume_error", "wrinkled_area_fraction"})
      EXPECT_NEAR(at(p.far, i, k), at(p.near, i, k), 30 * rounding) << k << " at row " << i;
    for (const char* k : {"theta_deg", "zeta_deg", "xi_deg"})  // degrees: 57 per radian
      EXPECT_NEAR(at(p.far, i, k), at(p.near, i, k), 57 * 30 * rounding) << k << " at row " << i;
    for (const char* k : {"energy", "tension_max", "max_normal_load", "power"})
      EXPECT_NEAR(at(p.far, i, k), at(p.near, i, k), 1000 * rounding) << k << " at row " << i;
    EXPECT_EQ(at(p.far, i, "tension_min"), at(p.near, i, "tension_min")) << i;  // the tension field: 0
    for (const char* point : {"tip", "pole"})
      for (const char* x : {"x", "y", "z"}) {
        const std::string c = std::string(point) + "_" + x, marker = std::string("marker_") + x;
        EXPECT_NEAR(at(p.far, i, c) - at(p.far, i, marker), at(p.near, i, c) - at(p.near, i, marker), 30 * rounding)
            << c << " at row " << i;
      }
  }
}

TEST(FarCapsuleRun, TheErrorControlledRunFarFromTheOriginCompletesWithTheSameShape) {
  // The default integrator (adaptive-rkc2, tolerance 1e-3): its error estimate also sees the time
  // error of the translation (the centroid follows 400 e^{γ̇t}), so the far run takes smaller
  // steps (measured: 159 steps and 389 evaluations against 28 and 99 at the origin; the step
  // falls like |x_c|^(-1/3)). Its shape agrees within the near run's own time error (measured:
  // 1.1e-4 in L1).
  const Pair p = near_and_far("far-adaptive", {});
  ASSERT_EQ(p.near.rows.size(), p.far.rows.size());
  const size_t n = p.far.rows.size() - 1;
  ASSERT_NEAR(at(p.far, n, "t"), 2.0, 1e-12);
  for (const char* k : {"L1", "L2", "L3", "D13"}) EXPECT_NEAR(at(p.far, n, k), at(p.near, n, k), 5e-4) << k;
}
