// Shared command line and main loop of the two solver servers: --bind, --allow-remote,
// --insecure, --curve-secret, --curve-allow, --ready-fd, --threads, --log-level,
// --max-message-mb; SIGINT/SIGTERM stop the loop cleanly. Each server's main.cpp stays a thin
// wrapper that builds its service and calls run().
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <string>
#include <vector>

#include "protocol/transport.hpp"

namespace capsim::protocol {

/// End the process with exit code 0 (and a line on stderr naming `what`) unless it has ended by
/// itself within `limit`: armed by run() once serve() has returned, so that a teardown stuck in
/// libzmq cannot keep a server that was asked to stop alive. Its reply is out by then.
void exit_unless_done_within(std::chrono::milliseconds limit, const std::string& what);

struct ServerCli {
  ServerOptions server;
  int threads = 0;
  std::string log_level = "info";
  double max_message_mb = 512;
  std::string curve_secret_file;  ///< the server's own secret key (capsim keygen)
  std::string curve_allow_file;   ///< authorised client public keys, one per line
  int ready_fd = -1;              ///< where to report the bound endpoint (spawned servers)

  /// Register the options on `app` (or on a subcommand).
  void add_options(CLI::App& app);
  /// Configure logging, read the key files, bind, then print "listening on ENDPOINT" on stdout
  /// (one line, flushed) and, with --ready-fd N, write the same line to file descriptor N and
  /// close it: the orchestrator connects to a spawned server only after reading that line, so
  /// it never talks to a socket the server has not bound. Serve until Shutdown or a signal.
  /// Returns the process exit code (2 for a bad option or a failed bind).
  int run(const Handler& handler, const std::vector<std::string>& capabilities);

 private:
  void load_keys();
  void report_ready(const std::string& endpoint) const;
};

}  // namespace capsim::protocol
