// Verify that capsule.shape = "file" runs end to end through `capsim run` with both real servers:
// the example scene (scenes/peanut.toml) starts at ℓ = 1 with its long axis where ζ0 puts it, a
// file holding exactly the nodes of a built-in spheroid reproduces the built-in run's rows bit for
// bit, and `capsim check` reports a broken mesh file as a bad scene.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <numbers>

#include "geometry/icosphere.hpp"
#include "io/surface_files.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"

using namespace capsim;

namespace {
std::string source(const std::string& rel) { return capsim::test::source_path(rel); }

int run_capsim(const std::vector<std::string>& args, const std::string& log = "/dev/null") {
  std::vector<std::string> argv = {proc::bin("capsim")};
  argv.insert(argv.end(), args.begin(), args.end());
  return proc::wait_for(proc::spawn(argv, false, log).pid, std::chrono::seconds(300));
}

std::vector<std::string> with_sets(std::vector<std::string> a, const std::vector<std::string>& sets) {
  for (const auto& s : sets) a.insert(a.end(), {"--set", s});
  return a;
}
}  // namespace

TEST(FileShapeRun, TheExampleSceneRunsEndToEnd) {
  // The peanut's mesh is mirror-symmetric in the three coordinate planes (the icosahedron's
  // vertices (0, ±1, ±φ) and their cyclic shifts, mapped by a function of z), so its volume
  // centroid is the origin and its principal axes are the file's axes: the tracked axis starts
  // on the tilted z, (0, −sin 45°, cos 45°).
  const std::string d = proc::temp_dir("peanut");
  ASSERT_EQ(run_capsim(with_sets({"run", source("scenes/peanut.toml"), "--out", d, "--quiet"},
                                 {"time.t_end=0.5", "solvers.threads=1", "output.vtk_every=0"})),
            0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  EXPECT_NEAR(t.rows[0][t.col("volume")], 4 * std::numbers::pi / 3, 1e-12);
  EXPECT_NEAR(t.rows[0][t.col("axis_y")], -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(t.rows[0][t.col("axis_z")], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(t.rows[0][t.col("zeta_deg")], 45.0, 1e-9);
  EXPECT_EQ(t.rows.back()[0], 0.5);
  // The volume projection leaves O(ΔV²) of a step's volume change (volume_constraint.hpp): with
  // the mesh-tied tolerance at 162 nodes (1e-2) the measured error is 7.4e-10.
  EXPECT_LT(std::abs(t.rows.back()[t.col("volume_error")]), 2e-9);
  EXPECT_NE(proc::slurp(d + "/summary.json").find("\"status\": \"completed\""), std::string::npos);
  EXPECT_NE(proc::slurp(d + "/scene.toml").find("mesh_file = \"" + source("scenes/meshes/peanut.off") + "\""),
            std::string::npos);
}

TEST(FileShapeRun, AFileOfTheBuiltInSpheroidReproducesItsRowsBitForBit) {
  // The 42 nodes of capsule.shape = "spheroid" (a/b = 2, s = 1) written with 17 digits and read
  // as they are (capsule.mesh_scaling = "none", ζ0 = 0: no tilt applied): the same positions, the
  // same node order and triangles, so the servers and the integrator see the same numbers.
  const std::string d = proc::temp_dir("file-vs-builtin");
  geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  geo::map_to_spheroid(m.X, 2.0, 0.0);
  io::write_off(d + "/spheroid.off", m.X, m.T);
  const std::vector<std::string> common = {"time.t_end=1", "solvers.threads=1", "flow.capillary=0.3"};
  std::vector<std::string> builtin = common, file = common;
  builtin.insert(builtin.end(), {"capsule.shape=spheroid", "capsule.aspect_ratio=2", "mesh.subdivisions=1"});
  file.insert(file.end(),
              {"capsule.shape=file", "capsule.mesh_file=" + d + "/spheroid.off", "capsule.mesh_scaling=none"});
  ASSERT_EQ(run_capsim(with_sets({"run", source("scenes/default.toml"), "--out", d + "/builtin", "--quiet"}, builtin)),
            0);
  ASSERT_EQ(run_capsim(with_sets({"run", source("scenes/default.toml"), "--out", d + "/file", "--quiet"}, file)), 0);
  const orch::Table a = orch::read_csv(d + "/builtin/timeseries.csv"), b = orch::read_csv(d + "/file/timeseries.csv");
  ASSERT_EQ(a.rows.size(), 11u);
  ASSERT_EQ(b.rows.size(), a.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) EXPECT_EQ(a.rows[i], b.rows[i]) << "row " << i;
  EXPECT_GT(a.rows.back()[a.col("Dxy")], a.rows[0][a.col("Dxy")] + 1e-3);  // the capsule has deformed
}

TEST(FileShapeRun, CheckReportsABrokenMeshFileAsABadScene) {
  const std::string d = proc::temp_dir("check-open");
  geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  io::write_off(d + "/open.off", m.X, m.T.topRows(m.num_elements() - 1));
  const std::string log = d + "/stderr.txt";
  EXPECT_EQ(run_capsim(with_sets({"check", source("scenes/default.toml")},
                                 {"capsule.shape=file", "capsule.mesh_file=" + d + "/open.off"}),
                       log),
            1);
  const std::string e = proc::slurp(log);
  EXPECT_NE(e.find("capsim: scene key 'capsule.mesh_file' = \"" + d + "/open.off\": " + d + "/open.off: triangle "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("has no neighbour: the surface is open"), std::string::npos) << e;
}
