// `capsim-shell benchmark NAME [--n N] [--thickness T] [--element mitc3|mitc3+] [--json]`: registers the
// subcommand on the server's CLI11 app and prints one result, as a JSON object with --json.
// Linked only into the capsim-shell executable (it does I/O; the kernels in
// linear_benchmarks.* do not).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace capsim::wall {

struct BenchmarkCli {
  std::string name;
  int n = 16;
  double thickness = 0.0;
  int steps = 20;
  bool json = false;
  std::string element = "mitc3+";
  CLI::App* command = nullptr;

  /// Add the `benchmark` subcommand to `app`.
  void add_to(CLI::App& app);
  /// True when the subcommand was given on the command line.
  bool selected() const { return command != nullptr && command->parsed(); }
  /// Run it and print the result on stdout; returns the exit code (0 ok, 1 solve failed, 2 bad argument).
  int run() const;
};

}  // namespace capsim::wall
