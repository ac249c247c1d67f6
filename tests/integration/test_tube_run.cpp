// Verify that `[walls] kind = "tube"` reaches the fluid server of a whole run and is written
// out: the capsule of scenes/tube_capsule.toml (a/R = 0.3, Poiseuille flow, P1 s = 1) runs a few
// steps with the tube's wall sent over the wire; the server builds the wall's solver (the
// 1640-node tube's dense operator, 194 MB, shows in the fluid server's peak memory in
// summary.json, and the progress lines report its direct solve: 0 GMRES iterations), the wall is
// written once as walls.vtp with the
// tube's nodes, and the capsule moves down the tube at about the free sphere's speed. A capsule
// that does not fit in the tube, or a tube without its Poiseuille flow, is refused at setup with
// a message naming the gap or the key.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "process_helpers.hpp"

using namespace capsim;

namespace {

std::string scene() { return capsim::test::source_path("scenes/tube_capsule.toml"); }

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `output`: capsim.log, or what capsim printed where the run did not start.
int run(const std::string& dir, const std::vector<std::string>& sets, std::string* output = nullptr) {
  std::vector<std::string> argv = {proc::bin("capsim"),
                                   "run",
                                   scene(),
                                   "--out",
                                   dir,
                                   "--set",
                                   "mesh.subdivisions=1",
                                   "--set",
                                   "solvers.threads=1",
                                   "--set",
                                   "time.t_end=0.02",
                                   "--set",
                                   "output.every=0.01",
                                   "--set",
                                   "output.progress_every_s=0.001"};
  for (const std::string& s : sets) argv.insert(argv.end(), {"--set", s});
  const std::string printed = dir + ".printed";
  const int rc = proc::wait_for(proc::spawn(argv, false, printed).pid, std::chrono::seconds(240));
  if (output) *output = read_all(dir + "/capsim.log") + read_all(printed);
  return rc;
}

TEST(TubeRun, TheWallReachesTheServerAndIsWrittenOnce) {
  const std::string dir = proc::temp_dir("tube-run");
  std::string log;
  ASSERT_EQ(run(dir, {}, &log), 0) << log;
  EXPECT_NE(log.find("rigid walls: tube R = 3.3333333333333335, x in [-8, 8]"), std::string::npos) << log;
  std::smatch m;
  // the dense direct solve (≤ 2000 wall nodes): no GMRES
  ASSERT_TRUE(std::regex_search(log, m, std::regex("u_x = ([0-9.]+)  wall solve direct"))) << log;
  const std::string summary = read_all(dir + "/summary.json");
  std::smatch mem;
  ASSERT_TRUE(std::regex_search(summary, mem, std::regex("\"fluid\": ([0-9.]+)"))) << summary;
  EXPECT_GT(std::stod(mem[1]), 190.0);       // the wall reached the server: its 4920² operator, 194 MB
  EXPECT_NEAR(std::stod(m[1]), 0.94, 0.01);  // 1 - (2/3)(a/R)^2 at the start (no load yet)
  const std::string vtp = read_all(dir + "/walls.vtp");
  ASSERT_FALSE(vtp.empty());
  std::smatch n;
  ASSERT_TRUE(std::regex_search(vtp, n, std::regex("NumberOfPoints=\"([0-9]+)\"")));
  EXPECT_EQ(std::stoi(n[1]), 1640);  // the tube of walls.spacing = 0.5 (log: 1640 nodes)
  EXPECT_NE(read_all(dir + "/.capsim-run").find("walls.vtp"), std::string::npos);
}

// walls.caps = "hemisphere" reaches the wall that is sent and written: the hemispheres' rings
// replace the discs' (measured 1880 nodes, against 1640).
TEST(TubeRun, HemisphereCapsReachTheWall) {
  const std::string dir = proc::temp_dir("tube-run-dome");
  std::string log;
  ASSERT_EQ(run(dir, {"walls.caps=hemisphere"}, &log), 0) << log;
  const std::string vtp = read_all(dir + "/walls.vtp");
  std::smatch n;
  ASSERT_TRUE(std::regex_search(vtp, n, std::regex("NumberOfPoints=\"([0-9]+)\"")));
  std::printf("hemisphere-capped tube: %d nodes\n", std::stoi(n[1]));
  EXPECT_GT(std::stoi(n[1]), 1640);
  EXPECT_LT(std::stoi(n[1]), 2000);  // still the dense direct solve
}

TEST(TubeRun, ACapsuleThatDoesNotFitIsRefusedNamingTheGap) {
  const std::string dir = proc::temp_dir("tube-no-fit");
  std::string log;
  EXPECT_EQ(run(dir, {"flow.tube_radius=1.05"}, &log), 1);  // a scene error (docs/errors.md)
  EXPECT_NE(log.find("does not fit in the tube: gap 0.05"), std::string::npos) << log;
}

TEST(TubeRun, ATubeNeedsItsPoiseuilleFlow) {
  const std::string dir = proc::temp_dir("tube-shear");
  std::string log;
  EXPECT_EQ(run(dir, {"flow.kind=shear"}, &log), 1);
  EXPECT_NE(log.find("needs flow.kind = \"poiseuille\""), std::string::npos) << log;
}

}  // namespace
