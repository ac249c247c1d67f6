// Verify, with both real servers and real physics (boundary integrals + membrane), CI-sized
// versions of the coupled results of docs/validation.md: a time step past the stability limit
// of Eq. 3.1 is caught (clear error, or rejected and halved), never silent; RKC2 and P2 walls;
// a capsule on the axis of a Poiseuille flow ends at the rigid sphere's Faxén velocity.
// The small-deformation limit (Barthès-Biesel & Rallison 1981) per law and per λ is
// test_small_deformation.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>

#include "analysis/motion_analysis.hpp"
#include "geometry/icosphere.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"
#include "run_helpers.hpp"

using namespace capsim;

namespace {
int run_capsim(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {proc::bin("capsim")};
  argv.insert(argv.end(), args.begin(), args.end());
  return proc::wait_for(proc::spawn(argv).pid, std::chrono::seconds(300));
}
std::string scene() { return capsim::test::source_path("scenes/default.toml"); }
}  // namespace

TEST(CoupledPhysics, UnstableStepIsCaughtOrHalved) {
  const std::string stop = proc::temp_dir("unstable-stop"), halve = proc::temp_dir("unstable-halve");
  // Fixed-step RK2 with the consistent mass at 5× its stability limit (dt_max ≈ 0.05 here).
  const std::vector<std::string> common = {"--quiet",
                                           "--set",
                                           "mesh.subdivisions=2",
                                           "--set",
                                           "time.dt=0.25",
                                           "--set",
                                           "output.every=0.25",
                                           "--set",
                                           "time.t_end=2",
                                           "--set",
                                           "time.integrator=rk2",
                                           "--set",
                                           "wall.mass_matrix=consistent"};
  std::vector<std::string> a = {"run", scene(), "--out", stop, "--set", "time.on_failure=stop"};
  a.insert(a.end(), common.begin(), common.end());
  EXPECT_EQ(run_capsim(a), 2);
  const std::string s = proc::slurp(stop + "/summary.json");
  // Caught by the orchestrator's volume check after the step, or earlier, at a stage, by a
  // server's fold test (an element turned over: NUMERICAL_FAILURE naming it), whichever first.
  EXPECT_NE(s.find("\"status\": \"failed\""), std::string::npos) << s;
  const bool volume = s.find("\"message\": \"relative volume error") != std::string::npos &&
                      s.find("reduce time.dt") != std::string::npos;
  // A fold is reported with the time, the tensions and the remedies (orchestrator/outputs/fold_report.hpp).
  const bool folded = s.find("NUMERICAL_FAILURE: positions: element ") != std::string::npos &&
                      s.find(" is folded over its neighbours") != std::string::npos &&
                      s.find("The wall folded at element ") != std::string::npos &&
                      s.find(" Remedies: ") != std::string::npos;
  EXPECT_TRUE(volume || folded) << s;
  std::vector<std::string> b = {"run", scene(), "--out", halve, "--set", "time.on_failure=halve"};
  b.insert(b.end(), common.begin(), common.end());
  EXPECT_EQ(run_capsim(b), 0);
  const std::string h = proc::slurp(halve + "/summary.json");
  EXPECT_NE(h.find("\"status\": \"completed\""), std::string::npos) << h;
  EXPECT_EQ(h.find("\"rejected_steps\": 0,"), std::string::npos) << h;
  const orch::Table t = orch::read_csv(halve + "/timeseries.csv");
  EXPECT_LT(t.rows.back()[t.col("volume_error")], 0.05);
}

TEST(CoupledPhysics, Rkc2IsStableAtTheStepWhereRk2BlowsUp) {
  // The same dt = 0.25 with RKC2: the stage count follows the measured spectral radius, the run
  // stays stable and lands near the fine-dt RK2 solution (the time error of dt = 0.25 remains).
  const std::string rkc = proc::temp_dir("rkc"), fine = proc::temp_dir("rk2-fine");
  const std::vector<std::string> common = {
      "--quiet",      "--set", "mesh.subdivisions=2",        "--set", "output.every=0.25", "--set",
      "time.t_end=2", "--set", "wall.mass_matrix=consistent"};
  std::vector<std::string> a = {"run", scene(), "--out", rkc, "--set", "time.integrator=rkc2", "--set", "time.dt=0.25"};
  a.insert(a.end(), common.begin(), common.end());
  ASSERT_EQ(run_capsim(a), 0);
  std::vector<std::string> b = {"run", scene(), "--out", fine, "--set", "time.integrator=rk2", "--set", "time.dt=0.01"};
  b.insert(b.end(), common.begin(), common.end());
  ASSERT_EQ(run_capsim(b), 0);
  const orch::Table x = orch::read_csv(rkc + "/timeseries.csv"), y = orch::read_csv(fine + "/timeseries.csv");
  const double d1 = x.rows.back()[x.col("Dxy")], d2 = y.rows.back()[y.col("Dxy")];
  EXPECT_NEAR(d1, d2, 0.02 * d2);
  EXPECT_LT(x.rows.back()[x.col("volume_error")], 5e-3);  // O(dt²) per step: 3.4e-3 measured
  const std::string log = proc::slurp(rkc + "/capsim.log");
  EXPECT_NE(log.find("RKC2: up to"), std::string::npos);
}

TEST(CoupledPhysics, CurvedP2WallAgreesWithFlatP1) {
  // The seed's membrane model uses P2 curved triangles; at the same vertex mesh the two
  // discretisations converge to the same Dxy(t), so at N_E = 320 they agree to the P1 error
  // (a few per cent at t = 2, docs/validation.md).
  const std::string p1 = proc::temp_dir("p1"), p2 = proc::temp_dir("p2");
  for (const auto& [dir, el] : {std::pair{p1, "p1"}, std::pair{p2, "p2"}})
    ASSERT_EQ(run_capsim({"run", scene(), "--out", dir, "--quiet", "--set", "mesh.subdivisions=2", "--set",
                          std::string("mesh.element=") + el, "--set", "time.t_end=2"}),
              0);
  const orch::Table a = orch::read_csv(p1 + "/timeseries.csv"), b = orch::read_csv(p2 + "/timeseries.csv");
  const double d1 = a.rows.back()[a.col("Dxy")], d2 = b.rows.back()[b.col("Dxy")];
  EXPECT_NEAR(d2, d1, 0.05 * d1);
  EXPECT_GT(d2, 0.3);
  EXPECT_LT(b.rows.back()[b.col("volume_error")], 5e-3);
}

TEST(CoupledPhysics, ElasticEnergyChangesByThePowerOfTheLoad) {
  // With the flat consistent mass, M q = ∂W/∂x and the column power = vᵀ M q = ∫ q·v dS, so
  // dE/dt = power exactly for the velocity the nodes move with (volume correction off: its
  // projection moves nodes without a velocity). E(t) − E(0) against the trapezoidal ∫ power dt
  // over every RK2 step then differs by the O(dt²) time error only: 9.4e-6 relative at
  // dt = 0.005 (s = 1, γ̇t ≤ 1). The row-sum mass (M q = ∂W/∂x with another M) misses by
  // 1.4e-2, and a load off by any factor from the reported energy (a modulus or Ca_s convention
  // applied to one but not the other) would miss by O(1).
  const std::string d = proc::temp_dir("power");
  ASSERT_EQ(run_capsim({"run", scene(), "--out", d, "--quiet", "--set", "mesh.subdivisions=1", "--set", "time.t_end=1",
                        "--set", "time.integrator=rk2", "--set", "time.dt=0.005", "--set", "output.every=0.005",
                        "--set", "wall.mass_matrix=consistent", "--set", "time.volume_correction=false"}),
            0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  const size_t P = t.col("power"), E = t.col("energy"), T = t.col("t");
  double work = 0.0;
  for (size_t i = 1; i < t.rows.size(); ++i)
    work += 0.5 * (t.rows[i][P] + t.rows[i - 1][P]) * (t.rows[i][T] - t.rows[i - 1][T]);
  const double dE = t.rows.back()[E] - t.rows.front()[E];
  EXPECT_GT(dE, 1.0);                  // the capsule has stored energy by γ̇t = 1 (1.41 measured)
  EXPECT_NEAR(work, dE, 2.5e-5 * dE);  // 2.7× the measured 9.4e-6
}

TEST(CoupledPhysics, StiffSpheroidFollowsJefferysOrbit) {
  // Ca_s = 0.002: the a/b = 2 spheroid with its axis in the shear plane (ζ0 = 90°) turns as a
  // rigid body, Jeffery (1922): period 2π(r + 1/r) = 5π for r = 2, measured here by the motion
  // analysis (the marker's return to e_x). 42 nodes (s = 1): 15.94, 1.5 % above (s = 2: 15.737,
  // 0.18 %; docs/outputs.md "Motion"); the band is 2.5 %. The axis stays in the shear plane.
  const std::string d = proc::temp_dir("jeffery");
  ASSERT_EQ(
      run_capsim({"run", scene(), "--out", d, "--quiet", "--set", "capsule.shape=spheroid", "--set",
                  "capsule.aspect_ratio=2", "--set", "capsule.orientation_deg=90", "--set", "flow.capillary=0.002",
                  "--set", "wall.law=skalak", "--set", "mesh.subdivisions=1", "--set", "time.t_end=20"}),
      0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  const analysis::MotionAnalysis m = analysis::analyze_motion(analysis::motion_series(t.columns, t.rows));
  const double jeffery = 2 * std::numbers::pi * (2 + 0.5);
  EXPECT_EQ(m.period_source, "marker");
  EXPECT_NEAR(m.period, jeffery, 0.025 * jeffery);
  EXPECT_GT(m.zeta_min_deg, 89.9);
  const std::string s = proc::slurp(d + "/summary.json");
  EXPECT_NE(s.find("\"period_source\": \"marker\""), std::string::npos) << s;
}

namespace {
std::vector<std::string> small_run(const std::string& dir, const std::vector<std::string>& sets) {
  std::vector<std::string> a = {
      "run", scene(), "--out", dir, "--quiet", "--set", "mesh.subdivisions=1", "--set", "solvers.threads=1"};
  for (const auto& s : sets) a.insert(a.end(), {"--set", s});
  return a;
}
}  // namespace

TEST(CoupledPhysics, ResumeWithANewCapillaryNumberEqualsTheScheduledSwitch) {
  // Ca_s 0.6 -> 0.2 at t = 1 (seed Fig. 6.13's hysteresis test), two ways: the scene's schedule
  // flow.capillary_after, or a run to t = 1 resumed with --set flow.capillary=0.2. Same rows to
  // 1e-12 (the adaptive RKC2 step, its spectral radius and the wall server's new setup alike),
  // and both unlike the run that keeps Ca_s = 0.6.
  const std::string sched = proc::temp_dir("ca-schedule"), res = proc::temp_dir("ca-resume"),
                    kept = proc::temp_dir("ca-kept");
  ASSERT_EQ(run_capsim(small_run(sched, {"time.t_end=2", "flow.capillary_after=[1, 0.2]"})), 0);
  ASSERT_EQ(run_capsim(small_run(res, {"time.t_end=1"})), 0);
  ASSERT_EQ(run_capsim({"resume", res, "--t-end", "2", "--set", "flow.capillary=0.2", "--quiet"}), 0);
  ASSERT_EQ(run_capsim(small_run(kept, {"time.t_end=2"})), 0);
  proc::expect_same_rows(sched, res);
  const orch::Table a = orch::read_csv(sched + "/timeseries.csv"), c = orch::read_csv(kept + "/timeseries.csv");
  for (size_t i = 0; i <= 10; ++i) EXPECT_EQ(a.rows[i], c.rows[i]) << "row " << i;  // t <= 1: the same run
  EXPECT_GT(std::abs(a.rows.back()[a.col("Dxy")] - c.rows.back()[c.col("Dxy")]), 0.01);
  const std::string step = std::to_string(static_cast<long>(a.rows[10][a.col("step")]));
  EXPECT_EQ(proc::slurp(sched + "/changes.csv"),
            "t,step,key,from,to,by\n1," + step + ",flow.capillary,0.6,0.2,schedule\n");
  EXPECT_EQ(
      proc::slurp(res + "/changes.csv"),
      "t,step,key,from,to,by\n1," + step + ",flow.capillary,0.6,0.2,resume\n1," + step + ",time.t_end,1,2,resume\n");
}

TEST(CoupledPhysics, AfterTheFlowStopsTheCapsuleRelaxesToTheSphere) {
  // flow.stop_at = 2 (seed Fig. 7.6b's relaxation phase): at rest the membrane's elastic load
  // alone drives the flow, so the deformation decays at every row (42 nodes: Dxy 0.478 at the
  // stop, 0.119 = 0.25 of it at t = 6) and the volume is kept.
  const std::string d = proc::temp_dir("relax");
  ASSERT_EQ(run_capsim(small_run(d, {"time.t_end=6", "flow.stop_at=2"})), 0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  const size_t at_stop = 20;
  ASSERT_EQ(t.rows[at_stop][0], 2.0);
  const double d0 = t.rows[at_stop][t.col("Dxy")];
  EXPECT_GT(d0, 0.1);
  for (size_t i = at_stop + 1; i < t.rows.size(); ++i)
    EXPECT_LT(t.rows[i][t.col("Dxy")], t.rows[i - 1][t.col("Dxy")]) << "t = " << t.rows[i][0];
  EXPECT_LT(t.rows.back()[t.col("Dxy")], 0.3 * d0);
  EXPECT_LT(std::abs(t.rows.back()[t.col("volume_error")]), 1e-12);
}

TEST(CoupledPhysics, APrestressedSphereAtRestCarriesTheEquibiaxialTension) {
  // capsule.prestress = 0.05 on the unit-sphere reference, fluid at rest: every flat facet is the
  // reference one scaled by λ = 1.05, so the neo-Hookean tension is Gs (1 − λ⁻⁶) everywhere
  // (Gs = 1/Ca_s), and the uniform normal load leaves the sphere at rest.
  const std::string d = proc::temp_dir("prestress");
  ASSERT_EQ(run_capsim(small_run(d, {"time.t_end=1", "flow.kind=quiescent", "capsule.prestress=0.05"})), 0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  const double expected = (1 - std::pow(1.05, -6)) / 0.6;
  EXPECT_NEAR(t.rows[0][t.col("tension_min")], expected, 1e-9 * expected);
  EXPECT_NEAR(t.rows[0][t.col("tension_max")], expected, 1e-9 * expected);
  EXPECT_NEAR(t.rows[0][t.col("r_max")], 1.05, 1e-14);
  EXPECT_LT(t.rows.back()[t.col("D_r")], 3e-3);  // 42 nodes: 1.6e-3 at t = 1, the single layer's discretisation error
}

TEST(CoupledPhysics, TheEvansFungDiscRunsEndToEnd) {
  // capsule.shape = "rbc" (162 nodes) in shear at Ca_s = 0.1: the run completes, starts with its
  // short axis on e_z (ζ = 0, the tip M at the dimple z = R0 c0/2 = 0.14354) and keeps its volume.
  const std::string d = proc::temp_dir("rbc");
  ASSERT_EQ(
      run_capsim(small_run(d, {"time.t_end=1", "capsule.shape=rbc", "mesh.subdivisions=2", "flow.capillary=0.1"})), 0);
  const orch::Table t = orch::read_csv(d + "/timeseries.csv");
  EXPECT_NEAR(t.rows[0][t.col("zeta_deg")], 0.0, 1e-9);
  EXPECT_NEAR(t.rows[0][t.col("tip_z")], 0.5 * 0.81 / 3.91 * geo::evans_fung_radius(), 1e-12);
  EXPECT_NEAR(t.rows[0][t.col("r_max")], geo::evans_fung_radius(), 1e-12);
  EXPECT_EQ(t.rows.back()[0], 1.0);
  EXPECT_LT(std::abs(t.rows.back()[t.col("volume_error")]), 1e-10);  // measured 9e-12 (volume correction)
  EXPECT_NE(proc::slurp(d + "/summary.json").find("\"status\": \"completed\""), std::string::npos);
}

namespace {
// The front marker's (the node at +e_x, on the Poiseuille axis) mean velocity along e_x over
// [t − 0.2, t], for each t, from a run's rows every 0.05.
std::vector<double> marker_velocity(const orch::Table& tab, const std::vector<double>& times) {
  std::vector<double> v;
  const size_t x = tab.col("marker_x");
  for (double t : times) {
    const auto row = static_cast<size_t>(std::lround(t / 0.05));
    EXPECT_NEAR(tab.rows.at(row)[0], t, 1e-12);
    v.push_back((tab.rows[row][x] - tab.rows[row - 4][x]) / 0.2);
  }
  return v;
}
}  // namespace

TEST(CoupledPhysics, OnThePoiseuilleAxisTheCapsuleTranslatesAtTheRigidSpheresFaxenVelocity) {
  // flow.kind = "poiseuille", U = 1, R = 3, the capsule centred on the axis, NH, Ca_s = 0.025. The
  // flow is axisymmetric about the capsule, so at steady state the wall cannot tank-tread (a
  // meridional circulation would strain it without end): the capsule moves as a rigid body, and
  // the strain of the flow vanishes on the axis, so its deformation is tiny (D23 ≈ 1e-4). A rigid
  // sphere there moves with Faxén's U (1 − 2a²/(3R²)) (u∞ + a²/6 ∇²u∞, a = 1; the drop's
  // a²/10 when the wall is slack, at the start). Measured steady velocity − Faxén: −1.1e-5
  // (icosahedron s = 2, λ = 1, t = 2; −3.7e-6 at s = 3: mesh error), −1.0e-5 (λ = 5, t = 4),
  // −9.4e-6 (octahedron s = 3, 258 nodes, λ = 1, t = 4): the band 3.5e-5 is 3× the largest and
  // 5e-4 of the Faxén term 2/27. λ sets the way there: at t = 1, λ = 5 is still 1.4e-3 above the
  // steady velocity, λ = 1 5.4e-5 (a factor 26; asserted ≥ 5, so a λ that does not reach the
  // fluid fails).
  const double faxen = 1 - 2.0 / 27.0;
  struct Case {
    const char* name;
    std::vector<std::string> sets;
    double t_end;
  };
  const std::vector<Case> cases = {{"icosa-lambda1", {"mesh.subdivisions=2"}, 2},
                                   {"icosa-lambda5", {"mesh.subdivisions=2", "flow.viscosity_ratio=5"}, 4},
                                   {"octa-lambda1", {"mesh.base=octahedron", "mesh.subdivisions=3"}, 4}};
  double at_one[2];
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const std::string d = proc::temp_dir(std::string("poiseuille-") + c.name);
    std::vector<std::string> sets = {
        "flow.kind=poiseuille", "flow.tube_radius=3", "flow.centerline_velocity=1",           "flow.capillary=0.025",
        "wall.law=neo-hookean", "output.every=0.05",  "time.t_end=" + std::to_string(c.t_end)};
    sets.insert(sets.end(), c.sets.begin(), c.sets.end());
    ASSERT_EQ(run_capsim(small_run(d, sets)), 0) << c.name;
    const orch::Table t = orch::read_csv(d + "/timeseries.csv");
    const std::vector<double> v = marker_velocity(t, {1.0, c.t_end});
    std::printf("%s: marker velocity at t = 1 %.7f, at t = %g %.7f; Faxen %.7f, steady - Faxen %.2e\n", c.name, v[0],
                c.t_end, v[1], faxen, v[1] - faxen);
    EXPECT_NEAR(v[1], faxen, 3.5e-5) << c.name;
    if (k < 2) at_one[k] = v[0] - v[1];
  }
  EXPECT_GT(at_one[1], 5 * at_one[0]);
}
