// Verify that `capsim run` and `capsim resume`, as a user calls them, keep their promises against
// a run folder someone tampered with (docs/outputs.md "Run folders", docs/errors.md
// "Checkpoints"): a link planted at any name capsim writes is refused and its target outside the
// folder untouched; deleting .capsim-lock under a live run lets no --force in; a checkpoint that
// is a FIFO, too large, or forged with a recomputed checksum is skipped and the run resumes from
// an older one to the uninterrupted run's rows; a changed capsule.mesh_file is refused by name;
// garbage rows in timeseries.csv are dropped and recomputed; a mesh file whose header counts more
// than the file holds is a scene error (exit 1); and a run that fails before its first row leaves
// a folder a plain rerun may use (DESIGN.md §8).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <filesystem>

#include "geometry/icosphere.hpp"
#include "io/surface_files.hpp"
#include "orchestrator/outputs/checkpoint.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "process_helpers.hpp"

using namespace capsim;
namespace fs = std::filesystem;

namespace {

// In-process stubs: 41 rows (t = 0 … 4), a checkpoint every 1.0 (step 20, 40, 60, 80).
std::string write_scene(const std::string& dir, double t_end = 4.0, const std::string& extra = "") {
  const std::string path = dir + "/scene.in.toml";
  std::ofstream(path) << extra << "[flow]\nkind = \"shear\"\n"
                      << "[time]\nintegrator = \"rk2\"\ndt = 0.05\nt_end = " << t_end << "\n"
                      << "[output]\nevery = 0.1\ncheckpoint_every = 1.0\n[solvers]\nfluid = \"stub\"\nshell = "
                         "\"stub\"\n";
  return path;
}

int run_capsim(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv = {proc::bin("capsim")};
  argv.insert(argv.end(), args.begin(), args.end());
  return proc::wait_for(proc::spawn(argv, false, log).pid, std::chrono::seconds(60));
}

/// A completed run of write_scene() in DIR/out; its rows.
orch::Table finished_run(const std::string& d, const std::string& extra = "") {
  EXPECT_EQ(run_capsim({"run", write_scene(d, 4.0, extra), "--out", d + "/out", "--quiet"}, d + "/run.log"), 0)
      << proc::slurp(d + "/run.log");
  return orch::read_csv(d + "/out/timeseries.csv");
}

/// Resume DIR/out to completion; exit 0 and the rows equal `reference` bit for bit.
void expect_resume_recomputes(const std::string& d, const orch::Table& reference) {
  ASSERT_EQ(run_capsim({"resume", d + "/out", "--quiet"}, d + "/resume.log"), 0) << proc::slurp(d + "/resume.log");
  const orch::Table t = orch::read_csv(d + "/out/timeseries.csv");
  EXPECT_EQ(t.rows, reference.rows);
}

/// Rewrite checkpoint `name` of DIR/out with `forge` applied and a checksum of its own.
void forge_checkpoint(const std::string& d, const std::string& name, void (*forge)(orch::RunState&)) {
  const std::string path = d + "/out/checkpoints/" + name, bytes = proc::slurp(path);
  uint64_t hash = 0;
  std::memcpy(&hash, bytes.data() + 12, 8);  // after the magic and the format version
  orch::RunState s = orch::decode_checkpoint(bytes, hash);
  forge(s);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << orch::encode_checkpoint(s, hash);
}

}  // namespace

TEST(HostileRunFolders, ALinkAtANameCapsimWritesIsRefusedAndItsTargetUntouched) {
  const std::string d = proc::temp_dir("links"), outside = d + "/precious";
  for (const char* name : {".capsim-lock", "capsim.log", "timeseries.csv", "checkpoints"}) {
    for (const bool empty : {true, false}) {
      SCOPED_TRACE(std::string(name) + (empty ? " in an empty folder" : " in a run folder"));
      std::ofstream(outside) << "precious\n";
      fs::remove_all(d + "/out");
      if (empty) fs::create_directories(d + "/out");
      if (!empty) finished_run(d);
      fs::remove_all(d + "/out/" + std::string(name));
      fs::create_symlink(outside, d + "/out/" + std::string(name));
      EXPECT_EQ(run_capsim({"run", write_scene(d), "--out", d + "/out", "--quiet", "--force"}, d + "/1.log"), 1);
      EXPECT_NE(proc::slurp(d + "/1.log").find("holds the link"), std::string::npos) << proc::slurp(d + "/1.log");
      if (!empty) {
        EXPECT_EQ(run_capsim({"resume", d + "/out", "--quiet"}, d + "/2.log"), 1);
      }
      EXPECT_EQ(proc::slurp(outside), "precious\n");
    }
  }
}

TEST(HostileRunFolders, DeletingTheLockFileUnderALiveRunLetsNoForceIn) {
  const std::string d = proc::temp_dir("lock-deleted"), out = d + "/out";
  const proc::Child run = proc::spawn({proc::bin("capsim"), "run", write_scene(d, 400.0), "--out", out, "--quiet"});
  for (int i = 0; i < 4000 && proc::count_lines(out + "/timeseries.csv") < 20; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(proc::count_lines(out + "/timeseries.csv"), 20);
  fs::remove(out + "/.capsim-lock");
  EXPECT_EQ(run_capsim({"run", write_scene(d, 1.0), "--out", out, "--quiet", "--force"}, d + "/force.log"), 1);
  EXPECT_NE(proc::slurp(d + "/force.log").find("in use by another capsim"), std::string::npos)
      << proc::slurp(d + "/force.log");
  EXPECT_EQ(run_capsim({"resume", out, "--quiet"}, d + "/resume.log"), 1);
  const long rows = proc::count_lines(out + "/timeseries.csv");
  ::kill(run.pid, SIGINT);  // the first run checkpoints and stops, its rows all there
  EXPECT_EQ(proc::wait_for(run.pid, std::chrono::seconds(30)), 130);
  EXPECT_GE(proc::count_lines(out + "/timeseries.csv"), rows);
  EXPECT_NE(proc::slurp(out + "/summary.json").find("\"interrupted\""), std::string::npos);
}

TEST(HostileRunFolders, ACheckpointThatIsAFifoOrTooLargeIsSkippedNotRead) {
  const std::string d = proc::temp_dir("fifo");
  const orch::Table reference = finished_run(d);
  ASSERT_EQ(::mkfifo((d + "/out/checkpoints/step_0000000090.ckpt").c_str(), 0600), 0);
  std::ofstream(d + "/out/checkpoints/step_0000000099.ckpt", std::ios::binary) << std::string(16 << 20, '\0');
  expect_resume_recomputes(d, reference);
  EXPECT_NE(proc::slurp(d + "/out/capsim.log").find("not a regular file"), std::string::npos);
  EXPECT_NE(proc::slurp(d + "/out/capsim.log").find("larger than"), std::string::npos);
}

// The audit's forgeries, each with a checksum of its own: none is trusted, each is skipped and
// the run resumes from the checkpoint before it to the very rows of the uninterrupted run.
TEST(HostileRunFolders, AForgedCheckpointIsSkippedAndTheRowsRecomputed) {
  const std::vector<std::pair<const char*, void (*)(orch::RunState&)>> forgeries = {
      {"dt = 0", [](orch::RunState& s) { s.dt = 0; }},
      {"t = -1e6", [](orch::RunState& s) { s.t = -1e6; }},
      {"next_output = -1e12", [](orch::RunState& s) { s.next_output = -1000000000000L; }},
      {"rows_written = -5", [](orch::RunState& s) { s.rows_written = -5; }},
      {"vtk_written = 1e18", [](orch::RunState& s) { s.vtk_written = 1000000000000000000L; }},
  };
  const std::string d = proc::temp_dir("forged");
  const orch::Table reference = finished_run(d);
  for (const auto& [what, forge] : forgeries) {
    SCOPED_TRACE(what);
    forge_checkpoint(d, "step_0000000080.ckpt", forge);  // the final one: resume starts there
    expect_resume_recomputes(d, reference);
    EXPECT_NE(proc::slurp(d + "/out/capsim.log").find("skipping checkpoint"), std::string::npos);
  }
}

TEST(HostileRunFolders, GarbageRowsInTheTimeseriesAreDroppedAndRecomputed) {
  const std::string d = proc::temp_dir("garbage-rows");
  const orch::Table reference = finished_run(d);
  const std::string csv = d + "/out/timeseries.csv", text = proc::slurp(csv);
  // Row 25 (t = 2.4) garbled, row 30 NaN: resume keeps the rows before 25, from the checkpoint at t = 2.
  size_t at = 0;
  for (int i = 0; i < 26; ++i) at = text.find('\n', at) + 1;
  const size_t comma = text.find(',', at), end = text.find('\n', at);
  for (const std::string& bad : {std::string("garbage,1,2\n"), "nan" + text.substr(comma, end - comma) + "\n"}) {
    SCOPED_TRACE(bad.substr(0, 12));
    std::ofstream(csv, std::ios::trunc) << text.substr(0, at) << bad << text.substr(text.find('\n', at) + 1);
    expect_resume_recomputes(d, reference);
    EXPECT_NE(proc::slurp(d + "/out/capsim.log").find("data row 26"), std::string::npos)
        << proc::slurp(d + "/out/capsim.log");
  }
}

TEST(HostileRunFolders, AChangedMeshFileIsRefusedByName) {
  const std::string d = proc::temp_dir("mesh-changed"), mesh = d + "/capsule.off";
  const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  io::write_off(mesh, m.X, m.T);
  const std::string extra = "[capsule]\nshape = \"file\"\nmesh_file = \"" + mesh + "\"\n";
  const orch::Table reference = finished_run(d, extra);
  geo::Points moved = m.X;
  moved.col(0) *= 1.05;  // the audit's 5 %, along x: a shape equal-volume scaling does not undo
  io::write_off(mesh, moved, m.T);
  EXPECT_EQ(run_capsim({"resume", d + "/out", "--quiet", "--t-end", "5"}, d + "/resume.log"), 1);
  EXPECT_NE(proc::slurp(d + "/resume.log").find("capsule.mesh_file \"" + mesh + "\" is not the file the run started"),
            std::string::npos)
      << proc::slurp(d + "/resume.log");
  io::write_off(mesh, m.X, m.T);  // the original back: the run goes on
  EXPECT_EQ(run_capsim({"resume", d + "/out", "--quiet", "--t-end", "5"}, d + "/resume.log"), 0)
      << proc::slurp(d + "/resume.log");
}

// A header that counts more than the file holds, or than capsim runs, is refused before anything
// is allocated (it ended in std::bad_alloc, exit 2): a scene error, exit 1, naming the counts.
TEST(HostileRunFolders, AMeshHeaderCountingMoreThanTheFileHoldsIsASceneError) {
  const std::string d = proc::temp_dir("mesh-counts");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"huge.off", "OFF\n1000000000 320 0\n0 0 0\n"},
      {"big.off", "OFF\n900000 320 0\n0 0 0\n"},
      {"huge.vtp",
       "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"1000000000000\" NumberOfPolys=\"20\">"
       "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray></Points>"
       "</Piece></PolyData></VTKFile>\n"}};
  for (const auto& [name, text] : files) {
    SCOPED_TRACE(name);
    std::ofstream(d + "/" + name) << text;
    const std::string extra = "[capsule]\nshape = \"file\"\nmesh_file = \"" + d + "/" + name + "\"\n";
    EXPECT_EQ(run_capsim({"check", write_scene(d, 4.0, extra)}, d + "/check.log"), 1) << proc::slurp(d + "/check.log");
    const std::string why = proc::slurp(d + "/check.log");
    EXPECT_TRUE(why.find("bytes can hold") != std::string::npos ||
                why.find("more than capsim runs") != std::string::npos)
        << why;
  }
}

TEST(HostileRunFolders, ARunThatFailsBeforeItsFirstRowLeavesAFolderAPlainRerunMayUse) {
  const std::string d = proc::temp_dir("failed-first"), mesh = d + "/capsule.off";
  std::ofstream(mesh) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";  // not a closed wall
  const std::string extra = "[capsule]\nshape = \"file\"\nmesh_file = \"" + mesh + "\"\n";
  EXPECT_EQ(run_capsim({"run", write_scene(d, 1.0, extra), "--out", d + "/out", "--quiet"}, d + "/1.log"), 1)
      << proc::slurp(d + "/1.log");
  EXPECT_EQ(run_capsim({"resume", d + "/out", "--quiet"}, d + "/resume.log"), 1);
  EXPECT_NE(proc::slurp(d + "/resume.log").find("no --force needed"), std::string::npos)
      << proc::slurp(d + "/resume.log");
  const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  io::write_off(mesh, m.X, m.T);
  EXPECT_EQ(run_capsim({"run", write_scene(d, 1.0, extra), "--out", d + "/out", "--quiet"}, d + "/2.log"), 0)
      << proc::slurp(d + "/2.log");
  EXPECT_EQ(orch::read_csv(d + "/out/timeseries.csv").rows.size(), 11u);
}
