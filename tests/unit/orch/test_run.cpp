// Verify that a whole run with in-process stubs reproduces the exact kinematics of affine
// flows (hyperbolic: Dxy = tanh t; shear: the ellipse of [[1, t], [0, 1]]), converges at the
// integrator's order in dt, writes every output of docs/outputs.md, resumes to identical rows (also
// a folder an older build wrote with fewer columns), and refuses a W-method at setup on sides that
// cannot give its Jacobian.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "analysis/motion_analysis.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "orchestrator/outputs/run_folder.hpp"
#include "orchestrator/sides/stub_sides.hpp"
#include "orchestrator/stepping/observables.hpp"
#include "orchestrator/stepping/run.hpp"
#include "orchestrator/stepping/time_stepper.hpp"
#include "tests/support/files.hpp"

using namespace capsim;
using namespace capsim::orch;
namespace fs = std::filesystem;

namespace {
/// The run creates its --out folder itself.
std::string fresh_dir(const std::string& name) { return test::fresh_path("run-" + name); }
using test::slurp;

SceneConfig stub_scene(const std::string& flow, const std::string& integrator, double dt, double t_end) {
  SceneConfig c;
  c.set("solvers.fluid=stub");
  c.set("solvers.shell=stub");
  c.set("mesh.subdivisions=2");
  c.set("flow.kind=" + flow);
  c.set("time.integrator=" + integrator);
  c.set("time.dt=" + std::to_string(dt));
  c.set("time.t_end=" + std::to_string(t_end));
  c.set("output.every=0.1");
  c.set("output.checkpoint_every=0.5");
  // Flat-facet shape measures: an affine flow maps the inscribed polyhedron exactly, so the
  // tests below see only the integrator's error (the curved lift is not affine-covariant).
  c.set("output.shape_measure=flat");
  return c;
}

Table run_scene(const SceneConfig& c, const std::string& dir) {
  auto f = default_side_factory();
  const RunOutcome o = execute(c, {.out_dir = dir, .quiet = true}, *f);
  EXPECT_EQ(o.exit_code, 0) << o.status;
  return read_csv(dir + "/timeseries.csv");
}
}  // namespace

TEST(Run, HyperbolicStubGivesTanh) {
  const std::string d = fresh_dir("tanh");
  const Table t = run_scene(stub_scene("hyperbolic", "rk2", 0.01, 1.0), d);
  ASSERT_EQ(t.rows.size(), 11u);
  for (const auto& r : t.rows) {
    // The icosphere's second moment is isotropic (icosahedral symmetry), so the inertia
    // ellipsoid of the affinely mapped mesh is exactly (e^t, e^-t, 1)·L0: only RK2 error remains.
    EXPECT_NEAR(r[t.col("Dxy")], std::tanh(r[t.col("t")]), 2e-5);
    EXPECT_LT(r[t.col("volume_error")], 1e-5);  // div-free flow: volume changes only by RK2 error
    EXPECT_NEAR(r[t.col("theta_deg")], 0.0, 1e-9);
  }
}

TEST(Run, ShearStubFollowsTheAffineMap) {
  const std::string d = fresh_dir("shear");
  const Table t = run_scene(stub_scene("shear", "euler", 0.05, 2.0), d);
  for (const auto& r : t.rows) {
    const double time = r[t.col("t")];
    Eigen::Matrix2d F;
    F << 1, time, 0, 1;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(F * F.transpose());
    const double a = std::sqrt(es.eigenvalues()(1)), b = std::sqrt(es.eigenvalues()(0));
    Eigen::Vector2d v = es.eigenvectors().col(1);
    double theta = std::atan2(v(1), v(0)) * 180 / std::numbers::pi;
    if (theta > 90) theta -= 180;
    if (theta <= -90) theta += 180;
    // x(t) = F x0 is linear in t: Euler integrates it exactly.
    EXPECT_NEAR(r[t.col("Dxy")], (a - b) / (a + b), 1e-10) << "t = " << time;
    if (time > 0) {
      EXPECT_NEAR(r[t.col("theta_deg")], theta, 1e-8) << "t = " << time;
    }
  }
}

TEST(Run, AxesConvergeAtTheIntegratorOrder) {
  auto err = [](const std::string& integ, double dt) {
    const std::string d = fresh_dir("order-" + integ + std::to_string(dt));
    const Table t = run_scene(stub_scene("hyperbolic", integ, dt, 1.0), d);
    // L1(t)/L1(0) = e^t exactly for the affine map (Dxy itself is superconvergent under
    // Euler: the O(dt) errors of the two axes cancel in their ratio).
    return std::abs(t.rows.back()[t.col("L1")] / t.rows.front()[t.col("L1")] - std::exp(1.0));
  };
  const double e1 = err("euler", 0.02), e2 = err("euler", 0.01);
  EXPECT_NEAR(std::log(e1 / e2) / std::log(2.0), 1.0, 0.1);
  const double r1 = err("rk2", 0.05), r2 = err("rk2", 0.025);
  EXPECT_NEAR(std::log(r1 / r2) / std::log(2.0), 2.0, 0.15);
}

TEST(Run, WritesTheContractOutputs) {
  const std::string d = fresh_dir("outputs");
  SceneConfig c = stub_scene("shear", "rk2", 0.05, 1.0);
  c.set("output.vtk_every=0.5");
  const Table t = run_scene(c, d);
  for (const char* col : {"t", "Dxy", "theta_deg", "D12", "D13", "D23", "L1", "L2", "L3", "volume", "volume_error",
                          "area", "energy", "tension_min", "tension_max"})
    EXPECT_NO_THROW(t.col(col)) << col;
  for (const char* f :
       {"summary.json", "scene.toml", "capsim.log", "capsule.pvd", "vtk/step_00000000.vtp", "vtk/step_00000002.vtp"})
    EXPECT_TRUE(fs::exists(d + "/" + f)) << f;
  std::ifstream in(d + "/summary.json");
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* k :
       {"\"status\": \"completed\"", "\"t\": 1", "\"steps\"", "\"wall_time_s\"", "\"steady\"", "\"Dxy\""})
    EXPECT_NE(s.find(k), std::string::npos) << k << "\n" << s;
  // The resolved scene is itself a valid scene.
  EXPECT_NO_THROW(SceneConfig::from_file(d + "/scene.toml").validate());
}

// The progress line (docs/outputs.md) shows Dxy at its own t: on the row grid it is that row's
// Dxy (it once showed the previous row's, 0 at t = 0.1 here, since the row at t_n is written in
// the next pass).
TEST(Run, ProgressLineShowsTheDxyOfItsOwnTime) {
  const std::string d = fresh_dir("progress");
  SceneConfig c = stub_scene("hyperbolic", "rk2", 0.05, 0.5);
  c.set("output.progress_every_s=1e-9");  // every step
  const Table t = run_scene(c, d);
  std::istringstream log(slurp(d + "/capsim.log"));
  int on_grid = 0;
  for (std::string line; std::getline(log, line);) {
    double time = 0, dxy = 0;
    const size_t at = line.find("t = ");
    if (at == std::string::npos || line.find("steps/s") == std::string::npos) continue;  // progress lines only
    ASSERT_EQ(std::sscanf(line.c_str() + at, "t = %lf / %*s step %*d Dxy = %lf", &time, &dxy), 2) << line;
    for (const auto& r : t.rows)
      if (std::abs(r[t.col("t")] - time) < 5e-5) {
        EXPECT_NEAR(dxy, r[t.col("Dxy")], 6e-6) << line;  // printed with 5 decimals
        ++on_grid;
      }
  }
  EXPECT_EQ(on_grid, 5) << "one line per row at t = 0.1 … 0.5";
}

TEST(Run, ResumeContinuesToIdenticalRows) {
  const std::string full = fresh_dir("full"), part = fresh_dir("part");
  const Table a = run_scene(stub_scene("hyperbolic", "rk2", 0.01, 2.0), full);
  run_scene(stub_scene("hyperbolic", "rk2", 0.01, 1.0), part);
  auto f = default_side_factory();
  const RunOutcome o = execute(SceneConfig::from_file(part + "/scene.toml"),
                               {.out_dir = part, .resume = true, .t_end_override = 2.0, .quiet = true}, *f);
  ASSERT_EQ(o.exit_code, 0) << o.status;
  const Table b = read_csv(part + "/timeseries.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i)
    for (size_t c = 0; c < a.columns.size(); ++c)
      EXPECT_NEAR(a.rows[i][c], b.rows[i][c], 1e-12) << a.columns[c] << " row " << i;
}

TEST(Run, ResumeWithoutCheckpointIsAClearError) {
  const std::string d = fresh_dir("nockpt");
  fs::create_directories(d);
  SceneConfig c = stub_scene("shear", "rk2", 0.05, 1.0);
  auto f = default_side_factory();
  try {
    execute(c, {.out_dir = d, .resume = true, .quiet = true}, *f);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("no valid checkpoint"), std::string::npos) << e.what();
  }
}

class AdaptiveRun : public ::testing::TestWithParam<const char*> {};

TEST_P(AdaptiveRun, MeetsItsToleranceAndResumesExactly) {
  const std::string method = GetParam();
  auto run = [&](double tol, const std::string& dir, double t_end) {
    SceneConfig c = stub_scene("hyperbolic", method, 0.1, t_end);
    c.set("time.tolerance=" + std::to_string(tol));
    return run_scene(c, dir);
  };
  const Table loose = run(1e-3, fresh_dir("ad-loose-" + method), 2.0),
              tight = run(1e-5, fresh_dir("ad-tight-" + method), 2.0);
  auto err = [](const Table& t) {
    double e = 0;
    for (const auto& r : t.rows) e = std::max(e, std::abs(r[t.col("Dxy")] - std::tanh(r[t.col("t")])));
    return e;
  };
  EXPECT_LT(err(tight), err(loose) / 10);  // local error ∝ tol: global error shrinks with it
  EXPECT_LT(err(tight), 1e-4);
  // Steps ∝ tol^(−1/2) (Heun–Euler) or tol^(−1/3) (RKC2): 100× tighter is ≥ 4.6× more steps.
  EXPECT_GT(tight.rows.back()[tight.col("step")], 3 * loose.rows.back()[loose.col("step")]);
  // Resume: the controller's dt (and RKC's spectral radius) are part of the checkpoint, so the
  // rows are identical.
  const std::string part = fresh_dir("ad-part-" + method);
  run(1e-3, part, 1.0);
  auto f = default_side_factory();
  ASSERT_EQ(execute(SceneConfig::from_file(part + "/scene.toml"),
                    {.out_dir = part, .resume = true, .t_end_override = 2.0, .quiet = true}, *f)
                .exit_code,
            0);
  const Table b = read_csv(part + "/timeseries.csv");
  ASSERT_EQ(b.rows.size(), loose.rows.size());
  for (size_t i = 0; i < b.rows.size(); ++i) EXPECT_EQ(b.rows[i], loose.rows[i]) << "row " << i;
}

INSTANTIATE_TEST_SUITE_P(Run, AdaptiveRun, ::testing::Values("adaptive", "adaptive-rkc2"));

TEST(Run, DefaultToleranceIsTheMeshsDxCubedEndToEnd) {
  // time.tolerance = 0 reaches the stepper as c·Δx³ of the run's mesh (c the default
  // StepperOptions' mesh_tolerance_coefficient): the same rows as the explicit value, other rows
  // than a tighter one.
  SceneConfig c = stub_scene("hyperbolic", "adaptive-rkc2", 0.1, 1.0);
  c.set("time.tolerance=0");
  c.set("mesh.subdivisions=4");  // 2562 nodes: c·Δx³ = 4.0e-3, inside the clamp (s = 2, 3 sit on its cap)
  const geo::Mesh mesh = build_initial_mesh(c.scene());
  const double dx = geo::mean_edge_length(mesh.X, mesh.T);
  const StepperOptions o;
  const double expected = o.mesh_tolerance_coefficient * dx * dx * dx;
  ASSERT_GT(expected, o.mesh_tolerance_min);
  ASSERT_LT(expected, o.mesh_tolerance_max);
  char tol[40];
  std::snprintf(tol, sizeof(tol), "time.tolerance=%.17g", expected);
  const Table by_default = run_scene(c, fresh_dir("tol-default"));
  c.set(tol);
  const Table explicit_value = run_scene(c, fresh_dir("tol-explicit"));
  c.set("time.tolerance=1e-6");
  const Table tighter = run_scene(c, fresh_dir("tol-tighter"));
  ASSERT_EQ(by_default.rows.size(), explicit_value.rows.size());
  for (size_t i = 0; i < by_default.rows.size(); ++i)
    EXPECT_EQ(by_default.rows[i], explicit_value.rows[i]) << "row " << i;
  EXPECT_GT(tighter.rows.back()[tighter.col("step")], by_default.rows.back()[by_default.col("step")]);
}

namespace {
// A fluid that leaks volume: the free flow plus a uniform outward normal velocity ε.
class LeakyFluid : public FluidSide {
 public:
  void setup(const FluidSetupData& d) override { flow_ = d.flow, T_ = d.mesh.T; }
  FluidOutput evaluate(double, const geo::Points& X, const geo::Points&, const geo::Points&) override {
    FluidOutput o;
    o.velocity = flow_.velocity(X) + 1e-2 * geo::area_weighted_node_normals(X, T_);
    return o;
  }
  std::string describe() const override { return "leaky"; }

 private:
  physics::BackgroundFlow flow_;
  geo::Triangles T_;
};
struct LeakyFactory : SideFactory {
  std::unique_ptr<FluidSide> make_fluid(const Scene&, const std::string&, const std::string&) override {
    return std::make_unique<LeakyFluid>();
  }
  std::unique_ptr<WallSide> make_wall(const Scene&, const std::string&, const std::string&) override {
    return std::make_unique<ZeroLoadWall>();
  }
};
}  // namespace

TEST(Run, VolumeCorrectionRemovesTheFluxAndReportsIt) {
  for (const bool on : {true, false}) {
    const std::string d = fresh_dir(on ? "vc-on" : "vc-off");
    SceneConfig c = stub_scene("shear", "rk2", 0.02, 1.0);
    c.set(std::string("time.volume_correction=") + (on ? "true" : "false"));
    LeakyFactory f;
    ASSERT_EQ(execute(c, {.out_dir = d, .quiet = true}, f).exit_code, 0);
    const Table t = read_csv(d + "/timeseries.csv");
    const auto& last = t.rows.back();
    if (on) {
      EXPECT_LT(last[t.col("volume_error")], 1e-6);  // RK2 leaves O(dt³) per step
      EXPECT_NEAR(last[t.col("volume_flux_removed")], 1e-2, 1e-3);
    } else {
      EXPECT_NEAR(last[t.col("volume_error")], std::exp(3 * 1e-2) - 1, 3e-3);  // dV/dt ≈ εA ≈ 3εV
      EXPECT_EQ(last[t.col("volume_flux_removed")], 0.0);
    }
  }
}

namespace {
// A wall whose solve fails (NUMERICAL_FAILURE, as a shell Newton that does not converge) on one
// evaluation of the run, then works again.
class OnceFailingWall : public WallSide {
 public:
  explicit OnceFailingWall(int fail_at) : fail_at_(fail_at) {}
  void setup(const WallSetupData&) override {}
  WallOutput evaluate(double t, const geo::Points& X, const std::vector<double>& state) override {
    if (++calls_ == fail_at_) throw SideError(FailureKind::kNumerical, "rotation Newton did not converge (test)");
    return ZeroLoadWall().evaluate(t, X, state);
  }
  std::string describe() const override { return "once-failing"; }

 private:
  int fail_at_, calls_ = 0;
};
struct OnceFailingFactory : SideFactory {
  std::unique_ptr<FluidSide> make_fluid(const Scene&, const std::string&, const std::string&) override {
    return std::make_unique<FreeFlowFluid>();
  }
  std::unique_ptr<WallSide> make_wall(const Scene&, const std::string&, const std::string&) override {
    return std::make_unique<OnceFailingWall>(20);
  }
};
}  // namespace

// A SIGINT or SIGTERM that arrives before execute() (while capsim reads the scene) is not lost:
// the run stops at its first check, interrupted (exit 130) with a checkpoint to resume from.
TEST(Run, AnInterruptBeforeTheRunStartsStopsIt) {
  const std::string d = fresh_dir("interrupt-before");
  request_interrupt();
  auto f = default_side_factory();
  const RunOutcome o = execute(stub_scene("hyperbolic", "rk2", 0.05, 1.0), {.out_dir = d, .quiet = true}, *f);
  clear_interrupt();
  EXPECT_EQ(o.exit_code, 130) << o.status;
  EXPECT_EQ(o.status, "interrupted");
  EXPECT_FALSE(fs::is_empty(d + "/checkpoints"));
  EXPECT_LT(read_csv(d + "/timeseries.csv").rows.size(), 3u);  // not the 11 rows of a whole run
}

// docs/errors.md: a server's NUMERICAL_FAILURE is answered by retrying the step with a smaller dt —
// the default (time.on_failure = "halve"); "stop" ends the run with a checkpoint and exit 2.
TEST(Run, NumericalFailureIsRetriedWithHalfTheStepByDefault) {
  const std::string d = fresh_dir("numerical-default"), e = fresh_dir("numerical-stop");
  OnceFailingFactory f;
  const SceneConfig c = stub_scene("hyperbolic", "rk2", 0.05, 1.0);
  ASSERT_EQ(execute(c, {.out_dir = d, .quiet = true}, f).exit_code, 0);
  const nlohmann::json summary = nlohmann::json::parse(slurp(d + "/summary.json"));
  EXPECT_EQ(summary["status"], "completed") << summary;
  EXPECT_EQ(summary["rejected_steps"], 1) << summary;
  const Table t = read_csv(d + "/timeseries.csv");
  EXPECT_NEAR(t.rows.back()[t.col("Dxy")], std::tanh(1.0), 1e-3);  // the run went on to the end
  SceneConfig stop = c;
  stop.set("time.on_failure=stop");
  OnceFailingFactory g;
  EXPECT_EQ(execute(stop, {.out_dir = e, .quiet = true}, g).exit_code, 2);
  EXPECT_NE(slurp(e + "/summary.json").find("rotation Newton did not converge (test)"), std::string::npos);
}

TEST(Run, ResumingACompletedRunAddsNoRow) {
  const std::string d = fresh_dir("resume-done");
  const Table a = run_scene(stub_scene("hyperbolic", "rk2", 0.05, 1.0), d);
  auto f = default_side_factory();
  ASSERT_EQ(
      execute(SceneConfig::from_file(d + "/scene.toml"), {.out_dir = d, .resume = true, .quiet = true}, *f).exit_code,
      0);
  const Table b = read_csv(d + "/timeseries.csv");
  ASSERT_EQ(b.rows.size(), a.rows.size());
  EXPECT_EQ(b.rows.back(), a.rows.back());
}

namespace {
// Cut timeseries.csv back to its header and first `rows` rows (as a crash or a full disk may).
void keep_csv_rows(const std::string& dir, long rows) {
  std::ifstream in(dir + "/timeseries.csv");
  std::string line, kept;
  for (long n = -1; n < rows && std::getline(in, line); ++n) kept += line + "\n";
  in.close();
  std::ofstream(dir + "/timeseries.csv") << kept;
}
RunOutcome resume(const std::string& dir, double t_end = std::numeric_limits<double>::quiet_NaN()) {
  auto f = default_side_factory();
  return execute(SceneConfig::from_file(dir + "/scene.toml"),
                 {.out_dir = dir, .resume = true, .t_end_override = t_end, .quiet = true}, *f);
}
}  // namespace

// A CSV shorter than the newest checkpoint (rows lost) resumes from the newest
// checkpoint whose rows it holds, and the rows it lost are recomputed to the same values.
TEST(Run, ResumeFallsBackToTheNewestCheckpointTheCsvHolds) {
  const std::string full = fresh_dir("fallback-full"), part = fresh_dir("fallback-part");
  const Table a = run_scene(stub_scene("hyperbolic", "rk2", 0.01, 3.0), full);
  run_scene(stub_scene("hyperbolic", "rk2", 0.01, 2.0), part);  // checkpoints kept: t = 1, 1.5, 2
  keep_csv_rows(part, 13);                                      // rows t = 0 … 1.2: only t = 1 is covered
  const RunOutcome o = resume(part, 3.0);
  ASSERT_EQ(o.exit_code, 0) << o.message;
  const Table b = read_csv(part + "/timeseries.csv");
  ASSERT_EQ(b.rows.size(), a.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) EXPECT_EQ(a.rows[i], b.rows[i]) << "row " << i;
  const std::string log = slurp(part + "/capsim.log");
  EXPECT_NE(log.find("counts 21 timeseries rows, the CSV holds 13"), std::string::npos) << log;
  EXPECT_NE(log.find("resuming " + part + " at t = 1,"), std::string::npos) << log;
}

namespace {
// Drop the last `k` columns of timeseries.csv, header and rows (as a build with fewer columns wrote it).
void drop_last_columns(const std::string& dir, size_t k) {
  std::ifstream in(dir + "/timeseries.csv");
  std::string line, kept;
  while (std::getline(in, line)) {
    for (size_t i = 0; i < k; ++i) line.erase(line.rfind(','));
    kept += line + "\n";
  }
  in.close();
  std::ofstream(dir + "/timeseries.csv") << kept;
}
}  // namespace

// A run folder whose timeseries.csv an older build wrote with fewer columns resumes under the
// current header: the kept rows remapped to it (nan in the columns they lacked), the new rows
// the same as an uninterrupted run's, and the folder resumes again past those NaN fields (a
// NaN is a value, as a tip that met no element writes it, not a torn row). Before, the new
// rows were appended wider than the old header, and the next resume found no valid checkpoint.
TEST(Run, ResumeAfterAColumnSetChangeKeepsOneHeaderAndResumesAgain) {
  const std::string full = fresh_dir("columns-full"), d = fresh_dir("columns-old");
  const Table a = run_scene(stub_scene("hyperbolic", "rk2", 0.01, 3.0), full);
  run_scene(stub_scene("hyperbolic", "rk2", 0.01, 2.0), d);
  drop_last_columns(d, 2);
  ASSERT_EQ(read_csv(d + "/timeseries.csv").columns.size(), a.columns.size() - 2);
  ASSERT_EQ(resume(d, 2.5).exit_code, 0);
  const Table b = read_csv(d + "/timeseries.csv");
  ASSERT_EQ(b.columns, a.columns);
  ASSERT_EQ(b.rows.size(), 26u);  // t = 0, 0.1, ..., 2.5: no row left out by a reader
  const size_t n = a.columns.size();
  for (size_t i = 0; i < b.rows.size(); ++i) {
    const bool old = i <= 20;  // t <= 2: written before the resume
    for (size_t c = 0; c < n; ++c) {
      if (old && c >= n - 2) {
        EXPECT_TRUE(std::isnan(b.rows[i][c])) << "row " << i << " " << a.columns[c];
      } else {
        EXPECT_EQ(b.rows[i][c], a.rows[i][c]) << "row " << i << " " << a.columns[c];
      }
    }
  }
  ASSERT_EQ(resume(d, 3.0).exit_code, 0);
  const std::string log = slurp(d + "/capsim.log");
  EXPECT_NE(log.find("resuming " + d + " at t = 2.5,"), std::string::npos) << log;
  const Table c = read_csv(d + "/timeseries.csv");
  ASSERT_EQ(c.rows.size(), a.rows.size());
  EXPECT_EQ(c.rows.back(), a.rows.back());
}

// Resume with every checkpoint corrupt is refused, and summary.json says so.
TEST(Run, ResumeWithEveryCheckpointCorruptMarksTheSummaryFailed) {
  const std::string d = fresh_dir("all-corrupt");
  run_scene(stub_scene("shear", "rk2", 0.05, 1.0), d);
  for (const auto& e : fs::directory_iterator(d + "/checkpoints")) fs::resize_file(e.path(), 10);
  EXPECT_THROW(resume(d, 2.0), SceneError);
  const std::string s = slurp(d + "/summary.json");
  EXPECT_NE(s.find("\"status\": \"failed\""), std::string::npos) << s;
  EXPECT_NE(s.find("no valid checkpoint"), std::string::npos) << s;
  EXPECT_NE(s.find("\"steps\": 20"), std::string::npos) << s;  // the other fields are kept
}

// Resume --t-end below the run's time is an error, and nothing is rewritten.
TEST(Run, ResumeToAnEarlierEndIsRefused) {
  const std::string d = fresh_dir("t-end-back");
  run_scene(stub_scene("shear", "rk2", 0.05, 2.0), d);
  const std::string scene = slurp(d + "/scene.toml"), csv = slurp(d + "/timeseries.csv");
  try {
    resume(d, 1.0);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("below the run's current time t = 2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(d + "/scene.toml"), scene);
  EXPECT_EQ(slurp(d + "/timeseries.csv"), csv);
  EXPECT_EQ(resume(d, 2.0).exit_code, 0);  // the same end is no error
}

// A second run on a run folder is refused unless forced; forced, it starts afresh
// (no checkpoint or snapshot of the first run survives into the second).
TEST(Run, SecondRunOnARunFolderNeedsForce) {
  const std::string d = fresh_dir("rerun");
  SceneConfig c = stub_scene("shear", "rk2", 0.05, 1.0);
  c.set("output.vtk_every=0.5");
  run_scene(c, d);
  auto f = default_side_factory();
  EXPECT_THROW(execute(c, {.out_dir = d, .quiet = true}, *f), RunFolderError);
  c.set("output.vtk_every=0");
  c.set("time.t_end=0.5");
  ASSERT_EQ(execute(c, {.out_dir = d, .force = true, .quiet = true}, *f).exit_code, 0);
  EXPECT_FALSE(fs::exists(d + "/vtk"));
  EXPECT_FALSE(fs::exists(d + "/checkpoints/step_0000000020.ckpt"));
  EXPECT_EQ(read_csv(d + "/timeseries.csv").rows.size(), 6u);
}

namespace {
/// An a/b = 2 spheroid tilted by ζ0 = 30° (e'_z = (0, −sin 30°, cos 30°)) carried by the stub's
/// linear flow u = ω × x, |ω| = 0.5: a rigid rotation about e_z or e_x (RK2, dt = 0.05).
SceneConfig rotating_spheroid(const std::string& about, double t_end) {
  SceneConfig c = stub_scene("linear", "rk2", 0.05, t_end);
  c.set("capsule.shape=spheroid");
  c.set("capsule.aspect_ratio=2");
  c.set("capsule.orientation_deg=30");
  c.set("output.shape_measure=curved");
  c.set(about == "z" ? "flow.gradient=[0, 0.5, 0, -0.5, 0, 0, 0, 0, 0]"
                     : "flow.gradient=[0, 0, 0, 0, 0, 0.5, 0, -0.5, 0]");
  return c;
}
/// RK2's rotation per step of a rotation at rate 0.5 with dt = 0.05 (I + hA + h²A²/2 turns the
/// rotation plane by atan2(hω, 1 − (hω)²/2) and scales it by √(1 + (hω)⁴/4)): its angular rate.
double rk2_rate() {
  const double hw = 0.05 * 0.5;
  return std::atan2(hw, 1 - hw * hw / 2) / 0.05;
}
}  // namespace

TEST(Run, RigidPrecessionAboutTheVorticityAxisGivesZetaXiAndPeriod) {
  // ω = −0.5 e_z turns the tilted spheroid about e_z: ζ = ξ = 30° at all times, the tip M and the
  // material pole A coincide at the distance a = 2^(2/3) from the centroid, and the marker (the
  // node on e'_x = e_x) returns to the e_x axis every 2π/0.5 = 4π. RK2 grows the rotation plane's
  // components by 1 + (ω dt)⁴/8 per step (4.9e-8), which tilts the axis by about 4e-5° per unit
  // time (measured 4.04e-5), and shifts the phase by O((ω dt)²).
  const std::string d = fresh_dir("precession");
  const Table t = run_scene(rotating_spheroid("z", 30), d);
  const double a = std::cbrt(4.0);
  for (const auto& r : t.rows) {
    EXPECT_NEAR(r[t.col("zeta_deg")], 30.0, 6e-5 * r[0] + 1e-9) << r[0];
    EXPECT_NEAR(r[t.col("xi_deg")], 30.0, 6e-5 * r[0] + 1e-9) << r[0];
    const Eigen::Vector3d tip(r[t.col("tip_x")], r[t.col("tip_y")], r[t.col("tip_z")]);
    const Eigen::Vector3d pole(r[t.col("pole_x")], r[t.col("pole_y")], r[t.col("pole_z")]);
    EXPECT_NEAR(tip.norm(), a, 6e-7 * r[0] + 1e-9) << r[0];
    EXPECT_LT((tip - pole).norm(), 6e-7 * r[0] + 1e-9) << r[0];  // the same distortion: 4.5e-7 per unit time
  }
  const std::string s = slurp(d + "/summary.json");
  const analysis::MotionAnalysis m = analysis::analyze_motion(analysis::motion_series(t.columns, t.rows));
  EXPECT_EQ(m.period_source, "marker");
  EXPECT_NEAR(m.period, 2 * std::numbers::pi / rk2_rate(), 1e-7);  // 4π·(1 − 1.0e-4): RK2's phase
  EXPECT_EQ(m.regime, "wobbling") << m.reason;                     // off the plane, turning as a whole about e_z
  EXPECT_NE(s.find("\"regime\": \"wobbling\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"period\": " + std::to_string(m.period).substr(0, 6)), std::string::npos) << s;
}

TEST(Run, TrackedAxisFollowsARotationThroughZeroAndNinetyDegrees) {
  // ω = −0.5 e_x: the revolution axis is R(30° − 0.5 t) e_z (rotation about e_x), so
  // ζ = acos|cos(30° − 0.5 t)| passes 0° and 90° repeatedly; the axis column keeps that one
  // direction (no sign flip, no jump to another principal axis).
  const std::string d = fresh_dir("tumble-x");
  const Table t = run_scene(rotating_spheroid("x", 12), d);
  for (const auto& r : t.rows) {
    const double th = 30 * std::numbers::pi / 180 - rk2_rate() * r[0];  // the yz-plane turns rigidly
    const Eigen::Vector3d expected(0, -std::sin(th), std::cos(th));
    const Eigen::Vector3d axis(r[t.col("axis_x")], r[t.col("axis_y")], r[t.col("axis_z")]);
    EXPECT_GT(axis.dot(expected), 1 - 1e-9) << "t = " << r[0];
    EXPECT_NEAR(r[t.col("zeta_deg")], std::acos(std::abs(std::cos(th))) * 180 / std::numbers::pi, 1e-7)
        << "t = " << r[0];
  }
}

TEST(Run, ResumeKeepsTheTrackedAxis) {
  // Resumed at t = 4, when the axis has turned 115° from e'_z: a resume that restarted the
  // tracking from e'_z would pick the opposite sign of the axis; the checkpoint carries it.
  const std::string full = fresh_dir("axis-full"), part = fresh_dir("axis-part");
  const Table a = run_scene(rotating_spheroid("x", 8), full);
  run_scene(rotating_spheroid("x", 4), part);
  auto f = default_side_factory();
  ASSERT_EQ(execute(SceneConfig::from_file(part + "/scene.toml"),
                    {.out_dir = part, .resume = true, .t_end_override = 8.0, .quiet = true}, *f)
                .exit_code,
            0);
  const Table b = read_csv(part + "/timeseries.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) EXPECT_EQ(a.rows[i], b.rows[i]) << "row " << i;
  EXPECT_LT(a.rows.back()[a.col("axis_z")], -0.5);  // the axis has turned past 90°
}

namespace {
RunOutcome resume_with(const std::string& dir, double t_end, const std::vector<std::string>& sets) {
  auto f = default_side_factory();
  return execute(SceneConfig::from_file(dir + "/scene.toml"),
                 {.out_dir = dir, .resume = true, .t_end_override = t_end, .resume_sets = &sets, .quiet = true}, *f);
}
}  // namespace

TEST(Run, FlowStopAtFreezesAFreeFlowCapsuleAtExactlyThatTime) {
  // The stub fluid moves the nodes with the far flow only: from flow.stop_at = 1.01 on (off the
  // output grid and off the dt = 0.04 grid) nothing moves, and every later row equals the row of a
  // run that ends at 1.01. A step straddling 1.01 would leave the positions of some other time.
  const std::string stopped = fresh_dir("stop-at"), ended = fresh_dir("stop-end");
  SceneConfig c = stub_scene("shear", "rk2", 0.04, 2.0);
  c.set("flow.stop_at=1.01");
  const Table a = run_scene(c, stopped);
  const Table b = run_scene(stub_scene("shear", "rk2", 0.04, 1.01), ended);
  const std::vector<double>& at_stop = b.rows.back();
  ASSERT_EQ(at_stop[0], 1.01);
  for (const auto& r : a.rows) {
    if (r[0] < 1.01) continue;
    for (const char* col : {"Dxy", "theta_deg", "L1", "L3", "marker_x", "marker_y", "tip_x", "pole_y"})
      EXPECT_NEAR(r[a.col(col)], at_stop[b.col(col)], 1e-13) << col << " at t = " << r[0];
  }
  for (size_t i = 0; i < b.rows.size() - 1; ++i)
    EXPECT_EQ(a.rows[i], b.rows[i]) << "row " << i;  // the same before the stop
  EXPECT_GT(std::abs(b.rows.back()[b.col("Dxy")] - b.rows[b.rows.size() - 2][b.col("Dxy")]),
            1e-4);  // it was still moving
  // 31 steps: three per output interval (0.04, 0.04, 0.02) up to t = 1, then one of 0.01.
  EXPECT_EQ(slurp(stopped + "/changes.csv"), "t,step,key,from,to,by\n1.01,31,flow.kind,shear,quiescent,schedule\n");
}

TEST(Run, ResumeSetChangesFlowAndTimeKeysOnlyAndRecordsThem) {
  const std::string d = fresh_dir("resume-set");
  run_scene(stub_scene("shear", "rk2", 0.05, 1.0), d);
  const std::string csv = slurp(d + "/timeseries.csv");
  try {
    resume_with(d, 2.0, {"capsule.orientation_deg=10"});
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("only flow.* and time.* keys may change"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(d + "/timeseries.csv"), csv);
  EXPECT_FALSE(fs::exists(d + "/changes.csv"));
  // flow.* keys are not the run's identity: the checkpoint at t = 1 is found, and the run goes
  // on with the new flow (hyperbolic from t = 1: theta jumps to the new flow's axes).
  ASSERT_EQ(resume_with(d, 1.5, {"flow.kind=hyperbolic", "flow.capillary=0.3"}).exit_code, 0);
  EXPECT_EQ(
      slurp(d + "/changes.csv"),
      "t,step,key,from,to,by\n"
      "1,20,flow.kind,shear,hyperbolic,resume\n1,20,flow.capillary,0.6,0.3,resume\n1,20,time.t_end,1,1.5,resume\n");
  EXPECT_NE(slurp(d + "/scene.toml").find("kind = \"hyperbolic\""), std::string::npos);
  const Table t = read_csv(d + "/timeseries.csv");
  EXPECT_EQ(t.rows.back()[0], 1.5);
}

namespace {
/// Stub sides that keep what they were set up with.
struct RecordingFactory : SideFactory {
  struct Fluid : FreeFlowFluid {
    explicit Fluid(geo::Points* seen) : seen_(seen) {}
    void setup(const FluidSetupData& d) override { *seen_ = d.mesh.X, FreeFlowFluid::setup(d); }
    geo::Points* seen_;
  };
  struct Wall : ZeroLoadWall {
    explicit Wall(geo::Points* seen) : seen_(seen) {}
    void setup(const WallSetupData& d) override { *seen_ = d.mesh.X; }
    geo::Points* seen_;
  };
  std::unique_ptr<FluidSide> make_fluid(const Scene&, const std::string&, const std::string&) override {
    return std::make_unique<Fluid>(&fluid_mesh);
  }
  std::unique_ptr<WallSide> make_wall(const Scene&, const std::string&, const std::string&) override {
    return std::make_unique<Wall>(&wall_mesh);
  }
  geo::Points fluid_mesh, wall_mesh;
};
}  // namespace

TEST(Run, TheWallGetsTheReferenceShapeAndTheRunStartsFromThePrestressedShape) {
  // capsule.shape = spheroid a/b = 2 tilted 30°, capsule.reference = sphere, prestress 0.1: the
  // wall server is set up with the unit sphere, the fluid server and the rows with 1.1 × the
  // spheroid, node for node.
  SceneConfig c = stub_scene("quiescent", "rk2", 0.05, 0.1);
  for (const char* k : {"capsule.shape=spheroid", "capsule.aspect_ratio=2", "capsule.orientation_deg=30",
                        "capsule.reference=sphere", "capsule.prestress=0.1"})
    c.set(k);
  RecordingFactory f;
  const std::string d = fresh_dir("prestress");
  ASSERT_EQ(execute(c, {.out_dir = d, .quiet = true}, f).exit_code, 0);
  const geo::Mesh sphere = build_reference_mesh(stub_scene("quiescent", "rk2", 0.05, 0.1).scene());
  // The reference sphere is tilted like the shape, so node i of the reference maps to node i of
  // the spheroid by the stretch along the tilted axes alone.
  geo::Points tilted = sphere.X;
  geo::map_to_spheroid(tilted, 1.0, 30.0);
  ASSERT_EQ(f.wall_mesh.rows(), sphere.num_nodes());
  EXPECT_LT((f.wall_mesh - tilted).cwiseAbs().maxCoeff(), 1e-15);
  geo::Points expected = sphere.X;
  geo::map_to_spheroid(expected, 2.0, 30.0);
  expected *= 1.1;
  EXPECT_LT((f.fluid_mesh - expected).cwiseAbs().maxCoeff(), 1e-15);
  const Table t = read_csv(d + "/timeseries.csv");
  EXPECT_NEAR(t.rows[0][t.col("volume")], geo::enclosed_volume(expected, sphere.T), 1e-13);
  EXPECT_NEAR(t.rows[0][t.col("zeta_deg")], 30.0, 1e-9);
  // Area dilatation against the sphere: the spheroid's tips are stretched, times 1.1² overall.
  EXPECT_GT(t.rows[0][t.col("area_ratio_max")], 1.21);
  // A reference spheroid of its own aspect ratio, under a sphere.
  c.set("capsule.shape=sphere");
  c.set("capsule.aspect_ratio=1");
  c.set("capsule.reference=spheroid");
  c.set("capsule.reference_aspect_ratio=0.5");
  geo::Points oblate = sphere.X;
  geo::map_to_spheroid(oblate, 0.5, 30.0);
  EXPECT_LT((build_reference_mesh(c.scene()).X - oblate).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((build_initial_mesh(c.scene()).X - 1.1 * tilted).cwiseAbs().maxCoeff(), 1e-15);
  c.set("capsule.reference=initial");
  EXPECT_THROW(c.validate(), SceneError);  // reference_aspect_ratio without a reference spheroid
}

TEST(Run, AWMethodOnSidesWithoutATangentIsRefusedAtSetup) {
  for (const char* method : {"ros2", "ros34pw2"}) {
    const std::string d = fresh_dir(std::string("rosw-stub-") + method);
    auto f = default_side_factory();
    const RunOutcome o = execute(stub_scene("shear", method, 0.05, 1.0), {.out_dir = d, .quiet = true}, *f);
    EXPECT_EQ(o.exit_code, 2) << o.status;
    const std::string summary = slurp(d + "/summary.json");
    EXPECT_NE(summary.find("needs the wall's tangent and the fluid's near-field operator"), std::string::npos)
        << summary;
    EXPECT_NE(summary.find("cannot give the wall's tangent"), std::string::npos) << summary;
    EXPECT_EQ(read_csv(d + "/timeseries.csv").rows.size(), 0u);  // refused before the first step
  }
}
