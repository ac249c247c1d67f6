// Shared command line and main loop of the two solver servers: --bind, --allow-remote,
// --threads, --log-level, --max-message-mb; SIGINT/SIGTERM stop the loop cleanly. Each
// server's main.cpp stays a thin wrapper that builds its service and calls run().
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "protocol/transport.hpp"

namespace capsim::protocol {

struct ServerCli {
  ServerOptions server;
  int threads = 0;
  std::string log_level = "info";
  double max_message_mb = 512;

  /// Register the options on `app` (or on a subcommand).
  void add_options(CLI::App& app);
  /// Configure logging, bind, print "listening on ENDPOINT" on stdout (one line, flushed: the
  /// orchestrator waits for it when it spawns a server), and serve until Shutdown or a signal.
  /// Returns the process exit code.
  int run(const Handler& handler, const std::vector<std::string>& capabilities);
};

}  // namespace capsim::protocol
