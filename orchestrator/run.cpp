#include "orchestrator/run.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>
#include <random>
#include <sstream>
#include <zmq.hpp>

#include "analysis/motion_analysis.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"
#include "orchestrator/atomic_file.hpp"
#include "orchestrator/checkpoint.hpp"
#include "orchestrator/integrator.hpp"
#include "orchestrator/observables.hpp"
#include "orchestrator/outputs.hpp"
#include "orchestrator/parameter_changes.hpp"
#include "orchestrator/process.hpp"
#include "orchestrator/remote_side.hpp"
#include "orchestrator/run_folder.hpp"
#include "orchestrator/stub_sides.hpp"

namespace capsim::orch {
namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_interrupt = 0;

using Clock = std::chrono::steady_clock;

std::string random_session_id() {
  std::random_device rd;
  std::ostringstream o;
  o << std::hex << rd() << rd();
  return "run-" + o.str();
}

uint64_t scene_hash(const SceneConfig& c) {
  // The flow.* and time.* keys may change on resume (capsim resume --t-end / --set, recorded in
  // changes.csv): the identity of the run is every other key's value.
  std::string kept;
  for (const std::string& k : c.keys())
    if (k.rfind("flow.", 0) != 0 && k.rfind("time.", 0) != 0) kept += k + " = " + c.value_text(k) + "\n";
  return fnv1a64(kept.data(), kept.size());
}

geo::BackgroundFlow flow_of(const Scene& s) {
  geo::BackgroundFlow f;
  const std::string& k = s.flow.kind;
  f.kind = k == "shear" ? geo::FlowKind::kShear : k == "hyperbolic" ? geo::FlowKind::kHyperbolic
         : k == "quiescent" ? geo::FlowKind::kQuiescent : k == "linear" ? geo::FlowKind::kLinear
                                                                        : geo::FlowKind::kPoiseuille;
  if (s.flow.gradient.size() == 9)
    for (int i = 0; i < 9; ++i) f.gradient(i / 3, i % 3) = s.flow.gradient[i];
  f.centerline_velocity = s.flow.centerline_velocity;
  f.tube_radius = s.flow.tube_radius;
  return f;
}

/// A CURVE key file named by a scene key; a bad file is a bad scene (names the key).
std::string read_scene_key(const std::string& path, bool secret, const std::string& key) {
  try {
    return protocol::read_key_file(path, secret);
  } catch (const std::invalid_argument& e) {
    throw SceneError("scene key '" + key + "' = \"" + path + "\": " + e.what());
  }
}

class StandardFactory : public SideFactory {
 public:
  std::unique_ptr<FluidSide> make_fluid(const Scene& s, const std::string& dir, const std::string& sid) override {
    if (s.solvers.fluid == "stub") return std::make_unique<FreeFlowFluid>();
    return std::make_unique<RemoteFluid>(ctx_, options(s, s.solvers.fluid, s.solvers.fluid_public_key, "capsim-fluid", dir, "fluid", sid));
  }
  std::unique_ptr<WallSide> make_wall(const Scene& s, const std::string& dir, const std::string& sid) override {
    if (s.solvers.shell == "stub") return std::make_unique<ZeroLoadWall>();
    return std::make_unique<RemoteWall>(ctx_, options(s, s.solvers.shell, s.solvers.shell_public_key, "capsim-shell", dir, "shell", sid));
  }

 private:
  static ConnectionOptions options(const Scene& s, const std::string& target, const std::string& server_key_file,
                                   const std::string& exe, const std::string& dir, const std::string& tag,
                                   const std::string& sid) {
    ConnectionOptions o;
    if (!server_key_file.empty()) {
      o.curve_server_key = read_scene_key(server_key_file, false, "solvers." + tag + "_public_key");
      o.curve_secret_key = read_scene_key(s.solvers.client_secret_key, true, "solvers.client_secret_key");
    }
    o.target = target;
    o.server_executable = (fs::path(executable_dir()) / exe).string();
    o.server_args = {"--threads", std::to_string(s.solvers.threads), "--log-level", "info"};
    o.log_path = (fs::path(dir) / "logs" / (tag + ".log")).string();
    o.timeout_s = s.solvers.timeout_s;
    o.retries = s.solvers.retries;
    o.max_restarts = s.solvers.max_restarts;
    o.session_id = sid;
    return o;
  }
  zmq::context_t ctx_{1};
};

void setup_logging(const std::string& dir, bool quiet) {
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>((fs::path(dir) / "capsim.log").string(), false);
  auto err = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  err->set_level(quiet ? spdlog::level::warn : spdlog::level::info);
  auto logger = std::make_shared<spdlog::logger>("capsim", spdlog::sinks_init_list{file, err});
  logger->set_level(spdlog::level::info);
  logger->flush_on(spdlog::level::info);
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  spdlog::set_default_logger(logger);
}

class Progress {
 public:
  Progress(bool quiet, double every_s, double t_end) : tty_(!quiet && ::isatty(STDERR_FILENO)), every_s_(every_s), t_end_(t_end) {}
  void update(double t, long step, double dxy, long steps_this_session) {
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < (tty_ ? 0.5 : every_s_)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = steps_this_session / std::max(elapsed, 1e-9);
    const double t_rate = (t - t_start_) / std::max(elapsed, 1e-9);
    const double eta = t_rate > 0 ? (t_end_ - t) / t_rate : 0.0;
    char line[256];
    std::snprintf(line, sizeof(line), "t = %.4f / %.4g  step %ld  Dxy = %.5f  %.2f steps/s  ETA %.0f s", t, t_end_, step, dxy, rate, eta);
    if (tty_) std::fprintf(stderr, "\r%s\033[K", line);
    else spdlog::info("{}", line);
  }
  void start(double t) { t_start_ = t; }
  void finish() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool tty_;
  double every_s_, t_end_, t_start_ = 0;
  Clock::time_point start_ = Clock::now(), last_ = Clock::now() - std::chrono::hours(1);
};

struct MeshInfo {
  int nodes = 0, elements = 0;
  double dx = 0;
};

/// Where this session's time went: server-side compute vs the whole call (compute +
/// serialisation + transport), per side (issue 5: the cost of the process split).
struct CallTiming {
  double fluid_compute_s = 0, fluid_call_s = 0, wall_compute_s = 0, wall_call_s = 0;
  double fluid_peak_mb = 0, wall_peak_mb = 0;  ///< servers' peak resident memory (0: unknown)
};

/// Rewrite DIR/summary.json (best effort: "" on success, else why it could not be written).
std::string write_summary(const std::string& dir, const std::string& status, const std::string& message, const RunState& st,
                          double wall_time, double t_end, double dt, int restarts, const MeshInfo& mesh,
                          const CallTiming& timing = {}) {
  std::ostringstream o;
  o.precision(17);
  o << "{\n  \"status\": \"" << json_escape(status) << "\",\n";
  o << "  \"nodes\": " << mesh.nodes << ",\n  \"elements\": " << mesh.elements << ",\n  \"dx\": " << mesh.dx << ",\n";
  o << "  \"timing\": {\"fluid_compute_s\": " << timing.fluid_compute_s << ", \"fluid_call_s\": " << timing.fluid_call_s
    << ", \"wall_compute_s\": " << timing.wall_compute_s << ", \"wall_call_s\": " << timing.wall_call_s << "},\n";
  o << "  \"peak_memory_mb\": {\"capsim\": " << protocol::peak_rss_bytes() / 1048576.0 << ", \"fluid\": " << timing.fluid_peak_mb
    << ", \"shell\": " << timing.wall_peak_mb << "},\n";
  o << "  \"message\": \"" << json_escape(message) << "\",\n";
  o << "  \"t\": " << st.t << ",\n  \"t_end\": " << t_end << ",\n  \"steps\": " << st.step << ",\n";
  o << "  \"dt\": " << dt << ",\n  \"wall_time_s\": " << wall_time << ",\n";
  o << "  \"fluid_evaluations\": " << st.fluid_evaluations << ",\n  \"wall_evaluations\": " << st.wall_evaluations << ",\n";
  o << "  \"rejected_steps\": " << st.rejected_steps << ",\n  \"server_restarts\": " << restarts << ",\n";
  o << "  \"steady_window\": " << std::max(1.0, 0.1 * t_end) << ",\n  \"steady\": {";
  std::string motion;  // the motion analysis' summary fields (analysis/motion_analysis.hpp)
  try {
    const Table t = read_csv((fs::path(dir) / "timeseries.csv").string());
    const auto means = steady_means(t, std::max(1.0, 0.1 * t_end));
    bool first = true;
    for (const auto& c : t.columns) {
      if (!means.count(c)) continue;
      const double v = means.at(c);
      o << (first ? "\n" : ",\n") << "    \"" << json_escape(c) << "\": ";
      if (std::isfinite(v)) o << v; else o << "null";
      first = false;
    }
    motion = analysis::motion_summary_fields(analysis::analyze_motion(analysis::motion_series(t.columns, t.rows)));
  } catch (const std::exception&) {
  }
  o << "\n  }" << (motion.empty() ? "" : ",\n  " + motion) << "\n}\n";
  return write_file_best_effort((fs::path(dir) / "summary.json").string(), o.str());
}

/// Set `status` and `message` in DIR/summary.json and keep its other fields (a resume refused
/// before any state is loaded); a summary that is absent becomes those two fields. Best effort.
std::string mark_summary(const std::string& dir, const std::string& status, const std::string& message) {
  const std::string path = (fs::path(dir) / "summary.json").string();
  std::string text;
  try {
    text = read_file(path);
  } catch (const std::exception&) {
  }
  std::istringstream in(text);
  std::string line, out;
  bool has_status = false;
  while (std::getline(in, line)) {
    if (line.rfind("  \"status\": ", 0) == 0) line = "  \"status\": \"" + json_escape(status) + "\",", has_status = true;
    if (line.rfind("  \"message\": ", 0) == 0) line = "  \"message\": \"" + json_escape(message) + "\",";
    out += line + "\n";
  }
  if (!has_status) out = "{\n  \"status\": \"" + json_escape(status) + "\",\n  \"message\": \"" + json_escape(message) + "\"\n}\n";
  return write_file_best_effort(path, out);
}

/// The closing log lines: where the calls' time went, and the steady means.
void log_session_end(const std::string& dir, const std::string& status, const RunState& st, double wall_time, double t_end,
                     const CallTiming& timing) {
  if (timing.fluid_call_s > 0)
    spdlog::info("time in calls: fluid {:.3f} s ({:.1f} % outside its compute: serialisation + transport), wall {:.3f} s ({:.1f} %)",
                 timing.fluid_call_s, 100 * (1 - timing.fluid_compute_s / timing.fluid_call_s), timing.wall_call_s,
                 timing.wall_call_s > 0 ? 100 * (1 - timing.wall_compute_s / timing.wall_call_s) : 0.0);
  std::map<std::string, double> means;
  try {
    means = steady_means(read_csv((fs::path(dir) / "timeseries.csv").string()), std::max(1.0, 0.1 * t_end));
  } catch (const std::exception&) {
  }
  spdlog::info("{} at t = {} after {} steps in {:.2f} s; steady Dxy = {:.6f}, theta = {:.3f} deg", status, st.t, st.step,
               wall_time, means.count("Dxy") ? means.at("Dxy") : NAN, means.count("theta_deg") ? means.at("theta_deg") : NAN);
}

/// How a session ends. The first failure is kept: a full disk that also refuses the final
/// checkpoint still reports the write that failed first.
struct Ending {
  std::string status = "completed", message;
  int exit_code = 0;
  void fail(const std::string& cause, int code) {
    if (status == "failed") return;
    message = message.empty() ? cause : message + "; " + cause;
    status = "failed";
    exit_code = code;
  }
};

/// List in the manifest every fixed-name output of a run before any of them is written
/// (checkpoints and snapshots are listed one by one as they are written).
void record_outputs(RunFolder& folder, const Scene& s) {
  for (const char* e : {"capsim.log", "scene.toml", "summary.json", "timeseries.csv", "checkpoints/", "logs/"}) folder.record(e);
  if (s.solvers.fluid == "spawn") folder.record("logs/fluid.log");
  if (s.solvers.shell == "spawn") folder.record("logs/shell.log");
  if (s.output.vtk_every > 0) folder.record("vtk/"), folder.record("capsule.pvd");
}

/// Resume: the newest valid checkpoint whose rows timeseries.csv still holds. A CSV shorter
/// than the newest checkpoint (rows lost by a crash or a full disk) falls back to an older one,
/// and the rows after it are recomputed. Throws SceneError when none is usable.
RunState resume_state(const std::string& dir, uint64_t hash, const geo::Mesh& mesh) {
  const std::string ckdir = (fs::path(dir) / "checkpoints").string();
  const long rows = count_complete_rows((fs::path(dir) / "timeseries.csv").string());
  std::vector<std::string> skipped;
  auto ck = latest_checkpoint(ckdir, hash, &skipped, rows);
  for (const auto& s : skipped) spdlog::warn("skipping checkpoint {}", s);
  if (!ck)
    throw SceneError("cannot resume " + dir + ": no valid checkpoint in " + ckdir +
                     (skipped.empty() ? "" : " (" + std::to_string(skipped.size()) + " skipped, see capsim.log); start again with capsim run --force"));
  if (ck->X.rows() != mesh.num_nodes())
    throw SceneError("cannot resume " + dir + ": checkpoint has " + std::to_string(ck->X.rows()) + " nodes, the scene's mesh " + std::to_string(mesh.num_nodes()));
  spdlog::info("resuming {} at t = {}, step {}", dir, ck->t, ck->step);
  return std::move(*ck);
}

}  // namespace

void request_interrupt() { g_interrupt = 1; }

std::unique_ptr<SideFactory> default_side_factory() { return std::make_unique<StandardFactory>(); }

double automatic_dt(const Scene& s, const geo::Mesh& mesh) {
  const double dx = geo::mean_edge_length(mesh.X, mesh.T);  // Δx of Eq. 3.1 / Table 3.1
  // Eq. 3.1: measured limit dt_max ≈ (0.23–0.40)·Δx·Ca_s for the strain-hardening GH law and
  // (0.4–0.7)·Δx·Ca_s for NH, Euler and RK2 alike (docs/validation.md, "Stability"); take 0.12,
  // a factor 2 below the smallest measured.
  double dt = 0.12 * dx * s.flow.capillary;
  // RKC2 takes as many stages as the stiffness needs: its dt is an accuracy choice, half an
  // element of travel at unit shear rate (the adaptive methods start from the stable RK2 dt).
  if (s.solvers.wall_physics != "finite-element" || s.time.integrator == "rkc2") dt = 0.5 * dx;
  dt = std::min(dt, s.output.every);
  // Land exactly on the output grid: an integer number of steps per output interval.
  const double n = std::ceil(s.output.every / dt - 1e-9);
  return s.output.every / n;
}

FluidSetupData fluid_setup_data(const Scene& scene, const geo::Mesh& mesh) {
  return FluidSetupData{mesh, flow_of(scene), scene.flow.viscosity_ratio, scene.solvers.fluid_model,
                        scene.solvers.fluid_method, scene.solvers.fluid_quadrature, scene.solvers.fluid_tolerance,
                        scene.solvers.fluid_geometry};
}

WallSetupData wall_setup_data(const Scene& scene, const geo::Mesh& mesh) {
  WallSetupData wd;
  wd.mesh = mesh;
  wd.model = scene.wall.model;
  wd.law = scene.wall.law;
  wd.physics = scene.solvers.wall_physics;
  wd.capillary = scene.flow.capillary;
  wd.skalak_c = scene.wall.skalak_c;
  wd.poisson = scene.wall.poisson;
  wd.thickness = scene.wall.thickness;
  wd.mass_matrix = scene.wall.mass_matrix;
  return wd;
}

RunOutcome execute(const SceneConfig& config_in, const RunOptions& opt, SideFactory& factory) {
  g_interrupt = 0;
  const std::string dir = opt.out_dir;
  SceneConfig config = config_in;
  if (opt.resume && !std::isnan(opt.t_end_override)) {
    std::ostringstream v;
    v.precision(17);
    v << "time.t_end=" << opt.t_end_override;
    config.set(v.str());
  }
  for (const std::string& a : opt.resume_sets ? *opt.resume_sets : std::vector<std::string>{}) {
    if (!opt.resume) throw SceneError("resume_sets given to a run that is not a resume");
    check_resume_assignment(a);
    config.set(a);
  }
  const Scene scene = config.scene();
  using Mode = RunFolder::Mode;
  RunFolder folder = RunFolder::open(dir, opt.resume ? Mode::kResume : opt.force ? Mode::kReplace : Mode::kNew);
  try {
    record_outputs(folder, scene);
    create_folders((fs::path(dir) / "logs").string());
    setup_logging(dir, opt.quiet);
  } catch (const std::exception& e) {  // OutputError, or spdlog's when capsim.log cannot be opened
    const std::string m = std::string("cannot start the run: ") + e.what();
    mark_summary(dir, "failed", m);
    return {2, "failed", m};
  }
  const auto session_start = Clock::now();
  const uint64_t hash = scene_hash(config);

  const geo::Mesh mesh = build_reference_mesh(scene), initial = build_initial_mesh(scene);
  for (const geo::Mesh* m : {&mesh, &initial})
    if (const auto chk = geo::check_closed_surface(*m); !chk.ok) {
      std::string p;
      for (const auto& q : chk.problems) p += q + "; ";
      throw SceneError(std::string(m == &mesh ? "reference" : "initial") + " mesh is not a valid closed wall: " + p);
    }
  const Integrator method = parse_integrator(scene.time.integrator);
  const MeshInfo mesh_info{initial.num_nodes(), initial.num_elements(), geo::mean_edge_length(initial.X, initial.T)};
  ObservableContext obs = make_observable_context(initial, scene.output.shape_measure == "curved",
                                                  geo::spheroid_axis(scene.capsule.orientation_deg));
  obs.X0 = mesh.X;  // local area dilatation against the stress-free reference

  RunState st;
  const bool adaptive = is_adaptive(method);
  Scene active = scene;  // the phase of the schedule in effect (flow.stop_at, flow.capillary_after)
  double dt_nominal = 0, eps = 0, dt_min = 0;
  // A phase's nominal step; after a change of parameters, a fixed step restarts from it and an
  // adaptive one from at most it, and the RKC spectral radius is estimated anew.
  auto adopt_phase = [&](const Scene& phase, bool numerics_changed) {
    active = phase;
    dt_nominal = phase.time.dt > 0 ? phase.time.dt : automatic_dt(phase, initial);
    eps = 1e-9 * dt_nominal;
    dt_min = dt_nominal / 1024.0;
    if (!numerics_changed) return;
    st.dt = adaptive ? std::min(st.dt, dt_nominal) : dt_nominal;
    st.spectral_radius_step = -1;
    st.good_steps_since_rejection = 0;
  };
  auto record = [&](const std::vector<ParameterChange>& changes) {
    if (changes.empty()) return;
    folder.record("changes.csv");
    record_changes(dir, changes);
    for (const auto& c : changes) spdlog::info("t = {}: {} {} -> {} ({})", c.t, c.key, c.from, c.to, c.by);
  };
  const std::string ckdir = (fs::path(dir) / "checkpoints").string();
  if (opt.resume) {
    try {
      st = resume_state(dir, hash, mesh);
    } catch (const SceneError& e) {
      spdlog::error("{}", e.what());
      if (const std::string err = mark_summary(dir, "failed", e.what()); !err.empty()) spdlog::error("summary.json: {}", err);
      throw;
    }
    if (scene.time.t_end < st.t - 1e-12 * std::max(1.0, st.t))
      throw SceneError(fmt::format("--t-end {:.10g} is below the run's current time t = {:.10g}: a run cannot be shortened; "
                                   "give --t-end >= {:.10g}", scene.time.t_end, st.t, st.t));
    const auto changes = resume_changes(config_in, config, st.t, st.step);
    bool numerics = false;  // a new end time alone leaves the steps as they were
    for (const auto& c : changes) numerics = numerics || c.key != "time.t_end";
    adopt_phase(phase_before(scene, st.t, 1e-9 * st.dt), numerics);
    record(changes);
  } else {
    st.X = initial.X;
    st.motion_axis = initial_motion_axis(obs, st.X);
    adopt_phase(scene, false);
    st.dt = dt_nominal;
  }
  const double wall_time_base = st.wall_time_s;
  auto wall_time = [&] { return wall_time_base + std::chrono::duration<double>(Clock::now() - session_start).count(); };

  spdlog::info("capsim run: {} nodes, {} elements, flow {}, Ca_s = {}, lambda = {}, {} dt = {}, t_end = {}", mesh.num_nodes(),
               mesh.num_elements(), scene.flow.kind, scene.flow.capillary, scene.flow.viscosity_ratio, scene.time.integrator,
               st.dt, scene.time.t_end);

  const std::string sid = random_session_id();
  std::unique_ptr<FluidSide> fluid;
  std::unique_ptr<WallSide> wall;
  Ending end;
  int restarts = 0;
  auto count_restarts = [&] {
    int r = 0;
    if (fluid) r += fluid->restarts();
    if (wall) r += wall->restarts();
    return r;
  };

  std::optional<TimeseriesWriter> ts;
  try {
    write_file_atomic((fs::path(dir) / "scene.toml").string(), config.to_toml());
    fluid = factory.make_fluid(scene, dir, sid);
    wall = factory.make_wall(scene, dir, sid);
    fluid->setup(fluid_setup_data(active, initial));
    wall->setup(wall_setup_data(active, mesh));
    spdlog::info("fluid: {}; wall: {}", fluid->describe(), wall->describe());
    ts.emplace((fs::path(dir) / "timeseries.csv").string(), timeseries_columns(), opt.resume ? st.rows_written : -1);
    if (const std::string err = write_summary(dir, "running", "", st, wall_time(), scene.time.t_end, st.dt, 0, mesh_info); !err.empty())
      throw OutputError(err);
  } catch (const SideError& e) {
    spdlog::error("{}", e.what());
    end.fail(e.what(), 3);  // the final checkpoint below lets `capsim resume` go on once the server is back
  } catch (const OutputError& e) {
    spdlog::error("{}", e.what());
    end.fail(e.what(), 2);
  }

  CallTiming timing;
  const StageFunction f = [&](double t, const geo::Points& X, const std::vector<double>& state, const geo::Points& warm) {
    Stage s;
    const auto t0 = Clock::now();
    s.wall = wall->evaluate(t, X, state);
    const auto t1 = Clock::now();
    ++st.wall_evaluations;
    const FluidOutput fo = fluid->evaluate(t, X, s.wall.load, warm);
    ++st.fluid_evaluations;
    timing.wall_call_s += std::chrono::duration<double>(t1 - t0).count();
    timing.fluid_call_s += std::chrono::duration<double>(Clock::now() - t1).count();
    timing.wall_compute_s += s.wall.compute_seconds;
    timing.fluid_compute_s += fo.compute_seconds;
    s.velocity = fo.velocity;
    s.fluid_iterations = fo.iterations;
    if (scene.time.volume_correction) {
      // Remove the discrete normal flux of the fluid's velocities along ∂V/∂X, so the
      // polyhedral volume is stationary at every stage (dV/dt = Σ v·G = 0). The boundary
      // integral flux error is O(h²) but grows like 1/(1 − (1−λ)/(1+λ)) as λ → 0; what is
      // removed is reported (column volume_flux_removed) so the error stays visible.
      const geo::Points G = geo::volume_gradient(X, mesh.T);
      const double flux = (s.velocity.array() * G.array()).sum(), gg = G.squaredNorm();
      s.velocity -= (flux / gg) * G;
      s.flux_removed = flux / geo::surface_area(X, mesh.T);
    }
    return s;
  };

  const double t_end = scene.time.t_end;
  auto due = [&](long k, double every) { return every > 0 && k * every <= st.t + eps; };
  std::vector<std::pair<long, double>> snapshots;
  for (long k = 0; k < st.vtk_written; ++k) snapshots.emplace_back(k, k * scene.output.vtk_every);
  Progress progress(opt.quiet, scene.output.progress_every_s, t_end);
  progress.start(st.t);
  long steps_session = 0;
  double last_dxy = 0.0;  // for the progress line
  bool have_dxy = false;  // from the first stage when a resumed run starts between rows
  std::optional<RunState> previous;  // state before the last step, for rejection
  constexpr long kRhoEvery = 25;  // steps between spectral-radius estimates (RKC)
  int max_rkc_stages = 0;

  auto save_checkpoint = [&] {
    st.wall_time_s = wall_time();
    if (ts) ts->sync();  // the rows it counts are on disk before the checkpoint is
    folder.record("checkpoints/" + checkpoint_name(st.step));
    const std::string p = write_checkpoint(ckdir, st, hash);
    spdlog::debug("checkpoint {}", p);
  };

  std::optional<Stage> cached_first;  // stage 1 at (st.t, st.X), kept across an error-test rejection
  const double dt_max = scene.output.every;
  while (end.status == "completed") {
    try {
      if (!cached_first) cached_first = f(st.t, st.X, st.wall_state, st.last_velocity);
      const Stage& first = *cached_first;
      if (due(st.next_output, scene.output.every)) {
        const auto row = observe(obs, st.t, st.step, st.dt, st.X, first.wall, first.fluid_iterations, first.flux_removed, st.motion_axis, first.velocity);
        ts->append(row);
        last_dxy = row[1];
        have_dxy = true;
        st.last_row_t = st.t;
        while (due(st.next_output, scene.output.every)) ++st.next_output;
        st.rows_written = ts->rows();
      }
      if (!have_dxy) {  // a resumed run between output rows
        last_dxy = observe(obs, st.t, st.step, st.dt, st.X, first.wall, first.fluid_iterations, first.flux_removed, st.motion_axis, first.velocity)[1];
        have_dxy = true;
      }
      if (due(st.next_vtk, scene.output.vtk_every)) {
        const VtkFields vf{&first.velocity, &first.wall.load, &first.wall.node_tension_min, &first.wall.node_tension_max};
        folder.record(vtk_snapshot_name(st.vtk_written));
        write_vtk_snapshot(dir, st.vtk_written, st.t, st.X, mesh.T, vf);
        snapshots.emplace_back(st.vtk_written, st.t);
        write_pvd(dir, snapshots);
        ++st.vtk_written;
        while (due(st.next_vtk, scene.output.vtk_every)) ++st.next_vtk;
      }
      const bool done = st.t >= t_end - eps;
      if (done) {
        if (st.last_row_t != st.t) {  // t_end off the output grid: still end with a row
          ts->append(observe(obs, st.t, st.step, st.dt, st.X, first.wall, first.fluid_iterations, first.flux_removed, st.motion_axis, first.velocity));
          st.last_row_t = st.t;
          st.rows_written = ts->rows();
        }
        break;
      }
      if (due(st.next_checkpoint, scene.output.checkpoint_every)) {
        while (due(st.next_checkpoint, scene.output.checkpoint_every)) ++st.next_checkpoint;
        save_checkpoint();
      }
      if (g_interrupt) {
        end.status = "interrupted";
        end.message = "stopped by a signal; resume with: capsim resume " + dir;
        end.exit_code = 130;
        break;
      }
      // A scheduled change takes effect for the steps from its time on (the row there is the
      // old phase's); the sides get the new parameters and stage 1 is evaluated anew.
      if (const Scene next = phase_from(scene, st.t, eps); next.flow.kind != active.flow.kind || next.flow.capillary != active.flow.capillary) {
        record(scheduled_changes(active, next, st.t, st.step));
        if (next.flow.kind != active.flow.kind) fluid->setup(fluid_setup_data(next, initial));
        if (next.flow.capillary != active.flow.capillary) wall->setup(wall_setup_data(next, mesh));
        adopt_phase(next, true);
        cached_first.reset();
        continue;
      }
      // Next event time: step sizes are clipped so outputs, snapshots, checkpoints and scheduled
      // changes fall exactly on their grids (and a resumed run takes the very same steps).
      double t_event = std::min(t_end, next_change_time(scene, st.t, eps));
      if (scene.output.every > 0) t_event = std::min(t_event, st.next_output * scene.output.every);
      if (scene.output.vtk_every > 0) t_event = std::min(t_event, st.next_vtk * scene.output.vtk_every);
      if (scene.output.checkpoint_every > 0) t_event = std::min(t_event, st.next_checkpoint * scene.output.checkpoint_every);
      const bool hit = t_event - st.t <= st.dt * (1 + 1e-9);
      const double h = hit ? t_event - st.t : st.dt;
      previous = st;
      int rkc_stage_count = 2;
      if (is_rkc(method)) {
        // ρ(∂v/∂x) by the power method every kRhoEvery steps (and at the first): it moves
        // slowly with the deformation. Margin 1.25: the power method approaches ρ from below.
        if (st.spectral_radius_step < 0 || st.step - st.spectral_radius_step >= kRhoEvery) {
          int n = 0;
          st.spectral_radius = spectral_radius(f, st.t, st.X, first, &n);
          st.spectral_radius_step = st.step;
          spdlog::debug("spectral radius {} at t = {} ({} evaluations)", st.spectral_radius, st.t, n);
        }
        rkc_stage_count = rkc_stages(1.25 * h * st.spectral_radius);
        max_rkc_stages = std::max(max_rkc_stages, rkc_stage_count);
      }
      // Blow-up checks and the volume projection, applied to the new positions before anything
      // is evaluated there.
      std::string refusal;
      const StepFinisher finish = [&](geo::Points& Xn) {
        if (!Xn.allFinite()) {
          refusal = "non-finite positions after the step from t = " + std::to_string(st.t) + " (dt = " + std::to_string(h) + "): unstable; reduce time.dt (Eq. 3.1: dt < O(dx Ca_s))";
          return false;
        }
        const double vol = geo::enclosed_volume(Xn, mesh.T);
        const double verr = std::abs(vol - obs.volume0) / obs.volume0;
        if (verr > scene.time.max_volume_error) {
          refusal = "relative volume error " + std::to_string(verr) + " exceeds time.max_volume_error = " + std::to_string(scene.time.max_volume_error) + " at t = " + std::to_string(st.t + h) + ": unstable or under-resolved; reduce time.dt";
          return false;
        }
        if (scene.time.volume_correction) {
          // The stages' flux removal makes dV/dt = 0 at each stage; what is left is the step's
          // O(dt²) volume change (the volume is not linear in X). One Newton step along ∂V/∂X
          // puts it back to O(ΔV²): a displacement ~ΔV/A normal to the wall, far below the
          // time error (large RKC2 steps: 1e-4 → 1e-8).
          const geo::Points G = geo::volume_gradient(Xn, mesh.T);
          const double g2 = G.squaredNorm();
          if (g2 > 0) Xn += ((obs.volume0 - vol) / g2) * G;
        }
        return true;
      };
      StepResult r = advance(method, f, st.t, h, st.X, first, rkc_stage_count, finish);
      if (adaptive) {
        const StepControl c = is_rkc(method) ? control_step_rkc(h, r.error_estimate, scene.time.tolerance)
                                             : control_step(h, r.error_estimate, scene.time.tolerance);
        if (!c.accept) {
          st.dt = std::max(c.next_dt, dt_min);
          ++st.rejected_steps;
          if (st.dt > dt_min) continue;  // retry from the same state; stage 1 is reused
          throw SideError(FailureKind::kNumerical, "adaptive step size fell below dt_min = " + std::to_string(dt_min));
        }
        // Grow from the nominal step, not from a step clipped short by an output time.
        st.dt = std::min(hit ? std::max(st.dt, c.next_dt) : c.next_dt, dt_max);
      }
      if (!r.acceptable) throw SideError(FailureKind::kNumerical, refusal);
      st.X = std::move(r.X);
      st.wall_state = std::move(r.wall_state);
      st.last_velocity = std::move(r.last_velocity);
      st.motion_axis = track_motion_axis(obs, st.X, st.motion_axis);  // every step: one physical axis
      st.t = hit ? t_event : st.t + h;
      ++st.step;
      cached_first.reset();
      if (r.next_first) cached_first = std::move(r.next_first);  // RKC: v at the new point is known
      ++steps_session;
      // After a rejection, a fixed-step run earns its nominal dt back: double it after 50
      // good steps, so one transient failure does not slow the rest of the run.
      if (!adaptive && st.dt < dt_nominal && ++st.good_steps_since_rejection >= 50) {
        st.dt = std::min(2 * st.dt, dt_nominal);
        st.good_steps_since_rejection = 0;
      }
      progress.update(st.t, st.step, last_dxy, steps_session);
    } catch (const SideError& e) {
      if (e.kind() == FailureKind::kNumerical && scene.time.on_failure == "halve" && previous && st.dt / 2 >= dt_min) {
        const long fe = st.fluid_evaluations, we = st.wall_evaluations;
        st = *previous;  // reject: back to the state before the failed step
        st.fluid_evaluations = fe, st.wall_evaluations = we;
        cached_first.reset();
        st.dt /= 2;
        ++st.rejected_steps;
        st.good_steps_since_rejection = 0;
        spdlog::warn("step rejected ({}); retrying from t = {} with dt = {}", e.what(), st.t, st.dt);
        continue;
      }
      if (e.kind() == FailureKind::kNumerical && previous) {
        const long fe = st.fluid_evaluations, we = st.wall_evaluations;
        st = *previous;
        st.fluid_evaluations = fe, st.wall_evaluations = we;
      }
      spdlog::error("{}", e.what());
      end.fail(e.what(), e.kind() == FailureKind::kUnreachable ? 3 : 2);
    } catch (const OutputError& e) {  // full disk, file-size limit, I/O error: the rows so far stay valid
      spdlog::error("{}", e.what());
      end.fail(e.what(), 2);
    } catch (const std::exception& e) {
      spdlog::error("internal error: {}", e.what());
      end.fail(std::string("internal error: ") + e.what(), 2);
    }
  }
  progress.finish();
  if (is_rkc(method))
    spdlog::info("RKC2: up to {} stages per step this session; last spectral radius estimate {:.4g} at step {}",
                 max_rkc_stages, st.spectral_radius, st.spectral_radius_step);
  restarts = count_restarts();
  if (fluid) timing.fluid_peak_mb = fluid->peak_memory_bytes() / 1048576.0;
  if (wall) timing.wall_peak_mb = wall->peak_memory_bytes() / 1048576.0;
  try {
    save_checkpoint();
  } catch (const std::exception& e) {
    spdlog::error("final checkpoint failed: {}", e.what());
    end.fail(std::string("final checkpoint: ") + e.what(), 2);
  }
  if (const std::string err = write_summary(dir, end.status, end.message, st, wall_time(), t_end, st.dt, restarts, mesh_info, timing);
      !err.empty()) {
    // Even the in-place rewrite failed (a full disk): the exit code and stderr carry the status.
    const std::string cause = "summary.json not written (" + err + ")";
    if (end.status == "failed") end.message += "; " + cause;
    else end.fail(cause, 2);
    spdlog::error("{}", cause);
  }
  log_session_end(dir, end.status, st, wall_time(), t_end, timing);
  return {end.exit_code, end.status, end.message};
}

}  // namespace capsim::orch
