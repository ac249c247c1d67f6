// Verify the orchestrator's links to its servers: a spawned server's socket lives in a fresh
// 0700 folder and is connected to only after the server reported it bound (sockets pre-placed at
// the old predictable path receive nothing; a server that never reports is never used); the
// folder outlives restarts and is removed at the end; a whole coupled run over CURVE on loopback
// tcp gives the rows of the spawned run, and unknown or missing client keys get no service.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <zmq.hpp>

#include "geometry/icosphere.hpp"
#include "orchestrator/outputs/outputs.hpp"
#include "orchestrator/sides/remote_side.hpp"
#include "process_helpers.hpp"
#include "protocol/curve.hpp"

using namespace capsim;
namespace fs = std::filesystem;

namespace {

/// Set an environment variable for the scope of one test.
struct ScopedEnv {
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) saved_ = old;
    had_ = std::getenv(name) != nullptr;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, saved_.c_str(), 1);
    else
      ::unsetenv(name_);
  }
  const char* name_;
  std::string saved_;
  bool had_ = false;
};

orch::ConnectionOptions spawn_options(const std::string& exe, const std::string& dir) {
  orch::ConnectionOptions o;
  o.server_executable = exe;
  o.server_args = {"--threads", "1", "--log-level", "error"};
  o.log_path = dir + "/server.log";
  o.timeout_s = 10;
  o.session_id = "links-test";
  return o;
}

orch::FluidSetupData free_flow(const geo::Mesh& m) {
  orch::FluidSetupData d;
  d.mesh = m;
  d.model = protocol::FluidModel::kFreeFlow;
  return d;
}

std::vector<fs::path> capsim_dirs(const std::string& runtime) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(runtime))
    if (e.is_directory() && e.path().filename().string().rfind("capsim-", 0) == 0) out.push_back(e.path());
  return out;
}

int run_capsim(const std::vector<std::string>& args, const std::string& log = "/dev/null") {
  std::vector<std::string> argv = {proc::bin("capsim")};
  argv.insert(argv.end(), args.begin(), args.end());
  const proc::Child c = proc::spawn(argv, false, log);
  return proc::wait_for(c.pid, std::chrono::seconds(240));
}

}  // namespace

TEST(RemoteLinks, SpawnedServerSocketIsPrivateAndSquattersGetNothing) {
  const std::string d = proc::temp_dir("squat");
  const std::string runtime = d + "/runtime";
  fs::create_directories(runtime);
  ScopedEnv xdg("XDG_RUNTIME_DIR", runtime);
  // Another local process listens where the ipc socket used to be: $XDG_RUNTIME_DIR/capsim-PID-EXE-N.sock.
  zmq::context_t squat_ctx(1);
  std::vector<zmq::socket_t> squatters;
  for (int n = 0; n < 4; ++n) {
    squatters.emplace_back(squat_ctx, zmq::socket_type::router);
    squatters.back().set(zmq::sockopt::linger, 0);
    squatters.back().bind("ipc://" + runtime + "/capsim-" + std::to_string(::getpid()) + "-capsim-fluid-" +
                          std::to_string(n) + ".sock");
  }
  const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  protocol::Context ctx;
  {
    orch::RemoteFluid fluid(ctx, spawn_options(proc::bin("capsim-fluid"), d));
    fluid.setup(free_flow(m));
    const orch::FluidOutput out = fluid.evaluate(0.0, m.X, geo::Points::Zero(m.num_nodes(), 3), geo::Points());
    EXPECT_LT((out.velocity - physics::BackgroundFlow{}.velocity(m.X)).cwiseAbs().maxCoeff(), 1e-14);
    const auto dirs = capsim_dirs(runtime);
    ASSERT_EQ(dirs.size(), 1u);
    struct stat st {};
    ASSERT_EQ(::stat(dirs[0].c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0700u);
    EXPECT_NE(fluid.describe().find(dirs[0].string() + "/"), std::string::npos) << fluid.describe();
    // Killed and restarted: same folder, a fresh server reporting again.
    ASSERT_EQ(::kill(fluid.connection().process()->pid(), SIGKILL), 0);
    (void)fluid.evaluate(0.0, m.X, geo::Points::Zero(m.num_nodes(), 3), geo::Points());
    EXPECT_EQ(fluid.restarts(), 1);
    EXPECT_EQ(capsim_dirs(runtime), dirs);
  }
  EXPECT_TRUE(capsim_dirs(runtime).empty()) << "socket folder left behind";
  for (auto& s : squatters) {
    zmq::message_t msg;
    EXPECT_FALSE(s.recv(msg, zmq::recv_flags::dontwait).has_value()) << "a squatter received a request";
  }
  fs::remove_all(d);
}

TEST(RemoteLinks, ServerThatNeverReportsItsEndpointIsNotUsed) {
  const std::string d = proc::temp_dir("no-report");
  // Binds and serves where it is told, but closes the ready descriptor without a word.
  const std::string fake = d + "/silent-fluid";
  std::ofstream(fake) << "#!/bin/sh\nexec " << proc::bin("capsim-fluid") << " --bind \"$2\" --log-level error 3>&-\n";
  fs::permissions(fake, fs::perms(0755));
  protocol::Context ctx;
  try {
    orch::RemoteFluid fluid(ctx, spawn_options(fake, d));
    FAIL() << "connected to a server that did not report its endpoint";
  } catch (const orch::SideError& e) {
    EXPECT_EQ(e.kind(), orch::FailureKind::kUnreachable);
    EXPECT_NE(std::string(e.what()).find("without reporting its endpoint"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(RemoteLinks, CoupledRunOverCurveGivesTheRowsOfTheSpawnedRun) {
  const std::string d = proc::temp_dir("curve-run");
  // capsim keygen: the two files, 0600 secret, no overwrite.
  for (const char* who : {"fluid", "shell", "client"}) ASSERT_EQ(run_capsim({"keygen", d + "/" + who}), 0);
  EXPECT_NE(run_capsim({"keygen", d + "/client"}), 0);
  struct stat st {};
  ASSERT_EQ(::stat((d + "/client.secret").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const std::string client_public = protocol::read_key_file(d + "/client.public", false);
  std::ofstream(d + "/allow") << "# the orchestrator\n" << client_public << "\n";
  std::vector<proc::Child> servers;
  std::vector<std::string> endpoints;
  for (const char* who : {"fluid", "shell"}) {
    servers.push_back(proc::spawn({proc::bin(std::string("capsim-") + who), "--bind", "tcp://127.0.0.1:*", "--threads",
                                   "1", "--curve-secret", d + "/" + who + ".secret", "--curve-allow", d + "/allow"},
                                  true, d + "/" + who + ".log"));
    const std::string line = proc::read_line(servers.back().out_fd);
    ASSERT_EQ(line.rfind("listening on ", 0), 0u) << line;
    endpoints.push_back(line.substr(13));
  }
  const std::string scene = capsim::test::source_path("scenes/default.toml");
  const std::vector<std::string> common = {"--quiet",          "--set", "mesh.subdivisions=1", "--set",
                                           "time.t_end=0.3",   "--set", "output.every=0.05",   "--set",
                                           "solvers.threads=1"};
  auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = {"run", scene, "--out", out};
    a.insert(a.end(), common.begin(), common.end());
    for (auto& e : extra) a.insert(a.end(), {"--set", e});
    return run_capsim(a);
  };
  const std::vector<std::string> remote = {"solvers.fluid=" + endpoints[0],
                                           "solvers.shell=" + endpoints[1],
                                           "solvers.fluid_public_key=" + d + "/fluid.public",
                                           "solvers.shell_public_key=" + d + "/shell.public",
                                           "solvers.retries=1",
                                           "solvers.timeout_s=20"};
  ASSERT_EQ(run(d + "/spawned", {}), 0);
  std::vector<std::string> with_key = remote;
  with_key.push_back("solvers.client_secret_key=" + d + "/client.secret");
  ASSERT_EQ(run(d + "/curve", with_key), 0);
  const orch::Table a = orch::read_csv(d + "/spawned/timeseries.csv"), b = orch::read_csv(d + "/curve/timeseries.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_GE(a.rows.size(), 7u);
  for (size_t i = 0; i < a.rows.size(); ++i)
    for (size_t c = 0; c < a.columns.size(); ++c)
      if (a.columns[c].find("wall") == std::string::npos && a.columns[c].find("seconds") == std::string::npos) {
        EXPECT_EQ(a.rows[i][c], b.rows[i][c]) << a.columns[c] << " at row " << i;
      }
  // A key the servers do not list: refused at the handshake, the run stops at its setup (exit
  // code 3) saying so, without waiting for timeouts.
  ASSERT_EQ(run_capsim({"keygen", d + "/stranger"}), 0);
  std::vector<std::string> stranger = remote;
  stranger.push_back("solvers.client_secret_key=" + d + "/stranger.secret");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run(d + "/stranger-run", stranger), 3);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(15));
  const std::string refused = proc::slurp(d + "/stranger-run/summary.json");
  EXPECT_NE(refused.find("refused this client's CURVE key"), std::string::npos) << refused;
  // No keys at all against a CURVE server: no service (exit code 3, unreachable).
  EXPECT_EQ(run(d + "/anonymous-run", {"solvers.fluid=" + endpoints[0], "solvers.shell=" + endpoints[1],
                                       "solvers.retries=1", "solvers.timeout_s=20"}),
            3);
  for (auto& s : servers) {
    ::kill(s.pid, SIGTERM);
    EXPECT_EQ(proc::wait_for(s.pid, std::chrono::seconds(10)), 0);
  }
  std::string fluid_out;  // the server's log lines went to its stdout, our pipe
  for (char buf[4096]; const ssize_t n = ::read(servers[0].out_fd, buf, sizeof buf);) {
    if (n < 0) break;
    fluid_out.append(buf, static_cast<size_t>(n));
  }
  EXPECT_NE(fluid_out.find("refused a CURVE client"), std::string::npos) << "the server does not log refusals";
  fs::remove_all(d);
}
