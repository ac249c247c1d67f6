// Verify that a run folder is only ever written when it is absent, empty or capsim's own (with
// its manifest .capsim-run), that replacing one (--force) removes exactly what the manifest lists
// and never follows a link or a path out of the folder, and that the lock admits one live run
// or resume at a time while a lock file left by a dead process is taken over.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "orchestrator/run_folder.hpp"

using namespace capsim::orch;
namespace fs = std::filesystem;
using Mode = RunFolder::Mode;

namespace {
fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("capsim-folder-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}
void touch(const fs::path& p, const std::string& text = "x") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}
std::string refusal(const fs::path& d, Mode m) {
  try {
    RunFolder::open(d.string(), m);
  } catch (const RunFolderError& e) {
    return e.what();
  }
  return "";
}
/// A folder as a finished run leaves it: manifest listing the outputs it wrote.
fs::path finished_run(const std::string& name) {
  const fs::path d = fresh(name);
  RunFolder f = RunFolder::open(d.string(), Mode::kNew);
  for (const char* e :
       {"timeseries.csv", "checkpoints/", "checkpoints/step_0000000010.ckpt", "vtk/", "vtk/step_00000000.vtp"}) {
    f.record(e);
    if (e[std::strlen(e) - 1] != '/') touch(d / e);
  }
  return d;
}
}  // namespace

TEST(RunFolder, NewFolderHoldsAManifestListingItselfAndTheLock) {
  const fs::path d = fresh("new");
  { RunFolder f = RunFolder::open(d.string(), Mode::kNew); }
  std::ifstream in(d / kManifestName);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("\n.capsim-lock\n"), std::string::npos) << all;
  EXPECT_NE(all.find("\n.capsim-run\n"), std::string::npos) << all;
  fs::create_directories(fresh("empty"));
  EXPECT_NO_THROW(RunFolder::open(fresh("empty").string(), Mode::kNew));
}

TEST(RunFolder, ForeignFolderIsRefusedAndLeftUntouched) {
  const fs::path d = fresh("foreign");
  touch(d / "vtk" / "holiday.png");  // as `--out ~` with a ~/vtk of the user's own
  touch(d / "checkpoints" / "mine.ckpt");
  for (const Mode m : {Mode::kNew, Mode::kReplace})
    EXPECT_NE(refusal(d, m).find("not a capsim run folder"), std::string::npos);
  EXPECT_NE(refusal(d, Mode::kResume).find("not a capsim run folder"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "vtk" / "holiday.png"));
  EXPECT_TRUE(fs::exists(d / "checkpoints" / "mine.ckpt"));
  EXPECT_FALSE(fs::exists(d / kLockName));  // nothing written into a folder that is refused
  EXPECT_FALSE(fs::exists(d / kManifestName));
}

TEST(RunFolder, ExistingRunFolderNeedsReplaceWhichRemovesOnlyWhatItListed) {
  const fs::path d = finished_run("replace");
  EXPECT_NE(refusal(d, Mode::kNew).find("--force"), std::string::npos);
  touch(d / "notes.txt");
  touch(d / "vtk" / "mine.txt");
  touch(d / "checkpoints" / "step_0000000099.ckpt");  // capsim's name pattern, but not listed
  { RunFolder f = RunFolder::open(d.string(), Mode::kReplace); }
  EXPECT_FALSE(fs::exists(d / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(d / "vtk" / "step_00000000.vtp"));
  EXPECT_FALSE(fs::exists(d / "checkpoints" / "step_0000000010.ckpt"));
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  EXPECT_TRUE(fs::exists(d / "vtk" / "mine.txt"));  // listed folder kept: it is not empty
  EXPECT_TRUE(fs::exists(d / "checkpoints" / "step_0000000099.ckpt"));
}

TEST(RunFolder, ReplaceRemovesListedFoldersThatAreEmptyThen) {
  const fs::path d = finished_run("rmdir");
  { RunFolder f = RunFolder::open(d.string(), Mode::kReplace); }
  EXPECT_FALSE(fs::exists(d / "vtk"));
  EXPECT_FALSE(fs::exists(d / "checkpoints"));
  EXPECT_TRUE(fs::exists(d / kManifestName));
}

TEST(RunFolder, ReplaceNeverLeavesTheFolder) {
  const fs::path d = finished_run("escape"), outside = fresh("outside");
  touch(outside / "step_00000000.vtp", "precious");
  touch(outside / "victim");
  fs::remove_all(d / "vtk");
  fs::create_directory_symlink(outside, d / "vtk");  // a listed folder replaced by a link
  { std::ofstream(d / kManifestName, std::ios::app) << "../" << outside.filename().string() << "/victim\n"; }
  EXPECT_NE(refusal(d, Mode::kReplace).find("outside the folder"), std::string::npos);
  EXPECT_TRUE(fs::exists(outside / "victim"));
  // Without the bad line, the link itself is no way out either.
  {
    RunFolder f = RunFolder::open(fresh("escape-2").string(), Mode::kNew);
    f.record("vtk/step_00000000.vtp");
    fs::create_directory_symlink(outside, fs::path(f.dir()) / "vtk");
  }
  { RunFolder f = RunFolder::open(fresh("escape-2").string(), Mode::kReplace); }
  EXPECT_TRUE(fs::exists(outside / "step_00000000.vtp"));
}

TEST(RunFolder, LockAdmitsOneLiveRunAndIsTakenOverFromADeadOne) {
  const fs::path d = fresh("lock");
  std::optional<RunFolder> first(RunFolder::open(d.string(), Mode::kNew));
  const std::string why = refusal(d, Mode::kResume);
  EXPECT_NE(why.find("in use by another capsim (pid " + std::to_string(::getpid()) + ")"), std::string::npos) << why;
  EXPECT_NE(refusal(d, Mode::kReplace).find("in use"), std::string::npos);
  first.reset();
  EXPECT_NO_THROW(RunFolder::open(d.string(), Mode::kResume));
  // A lock file whose holder died (its pid written, the flock gone with it) is taken over.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  std::ofstream(d / kLockName) << dead << "\n";
  EXPECT_NO_THROW(RunFolder::open(d.string(), Mode::kResume));
}

TEST(RunFolder, ResumeAdoptsAFolderOfAnOlderCapsim) {
  const fs::path d = fresh("legacy");
  touch(d / "scene.toml");
  touch(d / "checkpoints" / "step_0000000010.ckpt");
  { RunFolder f = RunFolder::open(d.string(), Mode::kResume); }
  EXPECT_TRUE(fs::exists(d / kManifestName));
  EXPECT_NE(refusal(fresh("absent"), Mode::kResume).find("no such folder"), std::string::npos);
}
