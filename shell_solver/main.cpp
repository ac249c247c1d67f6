// capsim-shell: the wall (membrane / shell) server (thin wrapper: CLI + socket loop).
#include <omp.h>

#include "protocol/server_cli.hpp"
#include "protocol/service_limits_cli.hpp"
#include "shell_solver/benchmarks/benchmark_cli.hpp"
#include "shell_solver/service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"capsim-shell: capsule wall solver server (capsim.v1 protocol over ZeroMQ)"};
  capsim::protocol::ServerCli cli;
  cli.server.name = "capsim-shell";
  cli.add_options(app);
  capsim::protocol::ServiceLimitsCli limits;
  limits.add_options(app, "the shell's rotation Newton");
  capsim::wall::BenchmarkCli benchmark;  // `capsim-shell benchmark NAME ...`: standalone, no server
  benchmark.add_to(app);
  CLI11_PARSE(app, argc, argv);
  if (benchmark.selected()) return benchmark.run();
  if (cli.threads > 0) omp_set_num_threads(cli.threads);
  capsim::wall::WallService service(
      {.max_session_bytes = limits.session_cache_bytes(), .deadline_s = limits.deadline_s});
  return cli.run([&](const capsim::protocol::Envelope& r) { return service.handle(r); }, service.capabilities());
}
