// capsim: the orchestrator command line (README, docs/outputs.md): run, resume, check, keys, keygen, analyze;
// sweep and plot hand over to the Python scripts of post/ (orchestrator/post_scripts.hpp, docs/sweeps.md).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>

#include "analysis/motion_analysis.hpp"
#include "analysis/wrinkles.hpp"
#include "orchestrator/capsule_shape.hpp"
#include "orchestrator/outputs.hpp"
#include "orchestrator/post_scripts.hpp"
#include "orchestrator/run.hpp"
#include "orchestrator/scene.hpp"
#include "protocol/curve.hpp"

namespace {
extern "C" void on_signal(int) { capsim::orch::request_interrupt(); }
}  // namespace

int main(int argc, char** argv) {
  using namespace capsim::orch;
  using namespace capsim::analysis;
  CLI::App app{"capsim: capsules in Stokes flow — boundary integrals for the fluids, finite elements for the wall"};
  app.require_subcommand(1);

  std::string scene_path, out_dir = "out", resume_dir;
  std::vector<std::string> sets;
  double t_end = std::numeric_limits<double>::quiet_NaN();
  bool quiet = false, force = false;

  auto* run = app.add_subcommand("run", "run a scene");
  run->add_option("scene", scene_path, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", out_dir, "output folder")->capture_default_str();
  run->add_option("--set", sets, "override a scene key: --set flow.capillary=0.3 (repeatable)");
  run->add_flag("--force", force, "replace the run folder DIR (removes only what its manifest .capsim-run lists)");
  run->add_flag("--quiet", quiet, "no progress line, warnings only on the terminal");

  auto* resume = app.add_subcommand("resume", "continue a run from its newest valid checkpoint");
  resume->add_option("dir", resume_dir, "output folder of the run")->required()->check(CLI::ExistingDirectory);
  resume->add_option("--t-end", t_end, "new end time");
  resume->add_option("--set", sets,
                     "change a flow.* or time.* key from the resumed time on, e.g. --set flow.capillary=0.9 "
                     "(repeatable; recorded in DIR/changes.csv)");
  resume->add_flag("--quiet", quiet, "no progress line");

  auto* check = app.add_subcommand("check", "validate a scene and print it resolved");
  check->add_option("scene", scene_path, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  check->add_option("--set", sets, "override a scene key (repeatable)");

  app.add_subcommand("keys", "list every scene key with its default");

  std::string key_prefix;
  auto* keygen =
      app.add_subcommand("keygen", "write a CURVE key pair PREFIX.public and PREFIX.secret (docs/remote.md)");
  keygen->add_option("prefix", key_prefix, "path prefix of the two files (neither may exist)")->required();

  // analyze wrinkles DIR: seed §5.4.4 on a VTK snapshot of a run (analysis/wrinkles.hpp)
  auto* analyze = app.add_subcommand("analyze", "post-process a run's outputs");
  analyze->require_subcommand(1);
  std::string wr_dir;
  double wr_time = -1;
  bool wr_json = false, wr_section = false;
  WrinkleOptions wr_opt;
  auto* wrinkles =
      analyze->add_subcommand("wrinkles", "wrinkle wavelength and amplitude in the yz-plane section (seed 5.4.4)");
  wrinkles->add_option("dir", wr_dir, "output folder of the run (needs output.vtk_every > 0)")
      ->required()
      ->check(CLI::ExistingDirectory);
  wrinkles->add_option("--time", wr_time, "snapshot nearest this time (default: the last)");
  wrinkles->add_option("--window", wr_opt.window, "|s| range around the shear plane")->capture_default_str();
  wrinkles->add_option("--hysteresis", wr_opt.hysteresis, "minimum jump between extrema (default dx^2/4)");
  wrinkles->add_flag("--json", wr_json, "JSON output");
  wrinkles->add_flag("--section", wr_section, "with --json: include the whole section s, residual");

  // analyze motion DIR: seed 6.2.4 / 7.2.3 on a run's timeseries.csv (analysis/motion_analysis.hpp)
  std::string mo_dir;
  bool mo_json = false, mo_series = false;
  double mo_from = -std::numeric_limits<double>::infinity(), mo_to = std::numeric_limits<double>::infinity();
  auto* motion = analyze->add_subcommand(
      "motion", "period, moving averages, equilibrium values, regime, tau (seed 6.2.4, 7.2.3, Eq. 7.8)");
  motion->add_option("dir", mo_dir, "output folder of the run")->required()->check(CLI::ExistingDirectory);
  motion->add_flag("--json", mo_json, "JSON output");
  motion->add_flag("--series", mo_series, "with --json: include t and the moving averages");
  motion->add_option("--from", mo_from,
                     "analyze only the rows with t >= this (a phase of a run, e.g. of flow.capillary_after)");
  motion->add_option("--to", mo_to, "analyze only the rows with t <= this");

  // sweep SPEC --out DIR / plot DIR: post/sweep.py, post/plot.py (docs/sweeps.md)
  std::string sweep_spec, sweep_out, sweep_engine = "local", plot_dir;
  int sweep_jobs = 1;
  bool sweep_dry = false;
  auto* sweep = app.add_subcommand("sweep", "run a grid of scenes through Snakemake (docs/sweeps.md)");
  sweep->add_option("spec", sweep_spec, "sweep specification (TOML)")->required()->check(CLI::ExistingFile);
  sweep->add_option("--out", sweep_out, "sweep folder (runs/, summary.csv, ...)")->required();
  sweep->add_option("--jobs", sweep_jobs, "points run at the same time")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sweep->add_option("--engine", sweep_engine, "where the points run")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  sweep->add_flag("--dry-run", sweep_dry, "print what would run, run nothing");
  auto* plot = app.add_subcommand("plot", "PNG figures and their data (CSV) of a run or a sweep, into DIR/plots/");
  plot->add_option("dir", plot_dir, "run or sweep folder")->required()->check(CLI::ExistingDirectory);

  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGXFSZ, SIG_IGN);  // past a file-size limit a write fails with EFBIG (checked) instead of killing capsim
  try {
    if (app.got_subcommand("keys")) {
      for (const auto& [k, d] : SceneConfig::documented_keys()) std::printf("%-28s %s\n", k.c_str(), d.c_str());
      return 0;
    }
    if (app.got_subcommand("keygen")) {
      capsim::protocol::write_keypair(key_prefix, capsim::protocol::generate_keypair());
      std::printf("wrote %s.public and %s.secret (mode 0600)\n", key_prefix.c_str(), key_prefix.c_str());
      return 0;
    }
    if (analyze->got_subcommand("motion")) {
      Table t = read_csv((std::filesystem::path(mo_dir) / "timeseries.csv").string());
      const size_t tc = t.col("t");
      std::erase_if(t.rows,
                    [&](const std::vector<double>& r) { return r.size() <= tc || r[tc] < mo_from || r[tc] > mo_to; });
      const MotionAnalysis a = analyze_motion(motion_series(t.columns, t.rows));
      std::cout << (mo_json ? motion_json(a, mo_series) : motion_text(a));
      return 0;
    }

    if (app.got_subcommand("sweep")) {
      std::vector<std::string> a{sweep_spec, "--out",      sweep_out,  "--jobs",         std::to_string(sweep_jobs),
                                 "--engine", sweep_engine, "--capsim", self_executable()};
      if (sweep_dry) a.push_back("--dry-run");
      exec_post_script("sweep.py", a);
    }
    if (app.got_subcommand("plot")) exec_post_script("plot.py", {plot_dir});
    if (app.got_subcommand("analyze")) {
      const SurfaceSnapshot snap = snapshot_at(wr_dir, wr_time);
      WrinkleResult r = analyze_wrinkles(snap.X, snap.T, wr_opt);
      r.time = snap.t;
      if (wr_json)
        std::cout << wrinkles_json(r, wr_section);
      else
        std::cout << snap.path << "\n" << wrinkles_text(r);
      return 0;
    }
    if (app.got_subcommand("check")) {
      SceneConfig c = SceneConfig::from_file(scene_path);
      for (const auto& s : sets) c.set(s);
      c.validate();
      build_reference_mesh(c.scene()), build_initial_mesh(c.scene());  // a bad capsule.mesh_file is a bad scene
      std::cout << c.to_toml();
      return 0;
    }
    auto factory = default_side_factory();
    RunOutcome out;
    if (app.got_subcommand("run")) {
      SceneConfig c = SceneConfig::from_file(scene_path);
      for (const auto& s : sets) c.set(s);
      c.validate();
      out = execute(c, {.out_dir = out_dir, .resume = false, .force = force, .quiet = quiet}, *factory);
    } else {
      const std::string scene_file = (std::filesystem::path(resume_dir) / "scene.toml").string();
      if (!std::filesystem::exists(scene_file))
        throw SceneError("cannot resume " + resume_dir + ": no scene.toml there");
      SceneConfig c = SceneConfig::from_file(scene_file);
      out = execute(
          c, {.out_dir = resume_dir, .resume = true, .t_end_override = t_end, .resume_sets = &sets, .quiet = quiet},
          *factory);
    }
    if (out.exit_code != 0) std::fprintf(stderr, "capsim: %s: %s\n", out.status.c_str(), out.message.c_str());
    return out.exit_code;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "capsim: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "capsim: error: %s\n", e.what());
    return 2;
  }
}
