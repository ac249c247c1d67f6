// Verify that wall.wrinkling = "tension-field" reaches the wall of a whole coupled run and does
// what it is for, on the case where a plain membrane fails: a neo-Hookean sphere (λ = 1) in
// uniaxial extension (velocity gradient diag(1, −1/2, −1/2)) at Ca_s = 0.1, P1 s = 2, to γ̇t = 6.
// Every steady state of that flow carries hoop compression. The plain membrane wrinkles at the
// mesh scale and loses its axial symmetry; its summary.json has a "compressed" block and its log
// closes with the warning naming the remedies. The tension-field membrane reaches a steady state
// (L1 still by 1e-4 over the last 2 time units), keeps L2 = L3 to the mesh's own asymmetry (more
// than 10 times closer than the plain one), carries no compression (tension_min ≥ 0) with a
// wrinkled area fraction that it reports, and writes the wrinkle fields into its VTK snapshots.
// The s-convergence of that steady state is bench/coupled/tension_field.py uniaxial. The same
// on P2 elements at s = 1.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"

using namespace capsim;

namespace {

struct RunFolder {
  std::string dir;
  orch::Table t;
  nlohmann::json summary;
};

RunFolder run(const std::string& wrinkling, const std::string& element = "p1", int subdivisions = 2) {
  RunFolder r;
  r.dir = proc::temp_dir("tension-field-" + wrinkling + "-" + element);
  const std::vector<std::string> argv = {proc::bin("capsim"),
                                         "run",
                                         capsim::test::source_path("scenes/default.toml"),
                                         "--out",
                                         r.dir,
                                         "--quiet",
                                         "--set",
                                         "mesh.subdivisions=" + std::to_string(subdivisions),
                                         "--set",
                                         "mesh.element=" + element,
                                         "--set",
                                         "solvers.threads=1",
                                         "--set",
                                         "flow.kind=linear",
                                         "--set",
                                         "flow.gradient=[1,0,0,0,-0.5,0,0,0,-0.5]",
                                         "--set",
                                         "flow.capillary=0.1",
                                         "--set",
                                         "time.t_end=6",
                                         "--set",
                                         "output.every=0.5",
                                         "--set",
                                         "output.vtk_every=3",
                                         "--set",
                                         "wall.wrinkling=" + wrinkling};
  EXPECT_EQ(proc::wait_for(proc::spawn(argv).pid, std::chrono::seconds(240)), 0) << wrinkling;
  r.t = orch::read_csv(r.dir + "/timeseries.csv");
  r.summary = nlohmann::json::parse(proc::slurp(r.dir + "/summary.json"));
  return r;
}

double at(const RunFolder& r, size_t row, const std::string& c) { return r.t.rows[row][r.t.col(c)]; }
double defect(const RunFolder& r, size_t row) {  // (L2 − L3)/(L2 + L3): 0 for an axisymmetric shape
  return (at(r, row, "L2") - at(r, row, "L3")) / (at(r, row, "L2") + at(r, row, "L3"));
}
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

TEST(TensionFieldRun, UniaxialExtensionStaysAxisymmetricAndSteadyWhereThePlainMembraneWrinkles) {
  const RunFolder plain = run("none"), tf = run("tension-field");
  ASSERT_EQ(plain.t.rows.size(), tf.t.rows.size());
  const size_t n = tf.t.rows.size() - 1, two_before = n - 4;  // rows every 0.5
  ASSERT_NEAR(at(tf, n, "t"), 6.0, 1e-12);

  // Plain: compressed (measured T2 −0.69 G... at γ̇t = 6, 65 % of the area), asymmetric (2.2e-2).
  EXPECT_LT(at(plain, n, "tension_min"), -0.1);
  EXPECT_GT(at(plain, n, "compressed_area_fraction"), 0.3);
  EXPECT_EQ(at(plain, n, "wrinkled_area_fraction"), 0.0);
  ASSERT_TRUE(plain.summary.contains("compressed")) << plain.summary.dump();
  EXPECT_EQ(plain.summary["compressed"]["compressed"], true);
  EXPECT_LT(plain.summary["compressed"]["tension_min"].get<double>(), -0.1);
  EXPECT_EQ(plain.summary["compressed"]["remedies"].size(), 2u);
  const std::string closing = last_line(plain.dir + "/capsim.log");
  EXPECT_NE(closing.find("compression"), std::string::npos) << closing;
  EXPECT_NE(closing.find("tension-field"), std::string::npos) << closing;
  EXPECT_NE(closing.find("shell"), std::string::npos) << closing;

  // Tension-field: no compression, part of the wall wrinkled, steady, axisymmetric to the mesh.
  for (size_t i = 1; i <= n; ++i) EXPECT_GE(at(tf, i, "tension_min"), 0.0) << at(tf, i, "t");
  EXPECT_GT(at(tf, n, "wrinkled_area_fraction"), 0.3);
  EXPECT_NEAR(at(tf, n, "compressed_area_fraction"), at(tf, n, "wrinkled_area_fraction"), 0.05);  // little slack
  EXPECT_EQ(at(tf, 0, "compressed_area_fraction"), 0.0);  // the rest state reads taut
  EXPECT_LT(std::abs(at(tf, n, "L1") - at(tf, two_before, "L1")), 1e-4);
  EXPECT_LT(std::abs(defect(tf, n)), 2e-3);
  EXPECT_LT(std::abs(defect(tf, n)), 0.1 * std::abs(defect(plain, n)));
  EXPECT_FALSE(tf.summary.contains("compressed"));
  EXPECT_EQ(last_line(tf.dir + "/capsim.log").find("compression"), std::string::npos);
  // The wall is softer where it wrinkles: the relaxed capsule is longer.
  EXPECT_GT(at(tf, n, "L1"), at(plain, n, "L1"));

  // VTK: the per-node state and direction of the tension-field run, not of the plain one.
  const std::string tf_vtk = proc::slurp(tf.dir + "/vtk/step_00000002.vtp");
  for (const char* field : {"\"wrinkled\"", "\"slack\"", "\"wrinkle_direction\""})
    EXPECT_NE(tf_vtk.find(field), std::string::npos) << field;
  EXPECT_EQ(proc::slurp(plain.dir + "/vtk/step_00000002.vtp").find("\"wrinkled\""), std::string::npos);
}

// The same on P2 elements (s = 1, 162 nodes: the relaxed energy and its gradient at the curved
// elements' quadrature points, in a whole run): no compression, steady, axisymmetric to the mesh
// where the plain P2 membrane is not (measured at γ̇t = 8: defect 2.0e-4 against 2.5e-2, L1 drift
// 1.6e-5; the s = 1-3 convergence is bench/results/tension-field-uniaxial-p2.csv).
TEST(TensionFieldRun, OnP2ElementsTooTheUniaxialCapsuleStaysAxisymmetricAndSteady) {
  const RunFolder plain = run("none", "p2", 1), tf = run("tension-field", "p2", 1);
  ASSERT_EQ(plain.t.rows.size(), tf.t.rows.size());
  const size_t n = tf.t.rows.size() - 1, two_before = n - 4;
  ASSERT_NEAR(at(tf, n, "t"), 6.0, 1e-12);
  EXPECT_EQ(tf.summary["nodes"], 162);  // 6-node elements (P1 s = 1 has 42 nodes)
  EXPECT_LT(at(plain, n, "tension_min"), -0.1);
  ASSERT_TRUE(plain.summary.contains("compressed")) << plain.summary.dump();
  for (size_t i = 1; i <= n; ++i) EXPECT_GE(at(tf, i, "tension_min"), 0.0) << at(tf, i, "t");
  EXPECT_GT(at(tf, n, "wrinkled_area_fraction"), 0.3);
  EXPECT_LT(std::abs(at(tf, n, "L1") - at(tf, two_before, "L1")), 1e-4);
  EXPECT_LT(std::abs(defect(tf, n)), 1e-3);
  EXPECT_LT(std::abs(defect(tf, n)), 0.1 * std::abs(defect(plain, n)));
  EXPECT_FALSE(tf.summary.contains("compressed"));
}

}  // namespace
