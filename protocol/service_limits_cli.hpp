// Command-line options of the per-request bounds a solver service applies (capsim.proto,
// "Bounds"): --deadline-s (the deadline of its iterative solves) and --session-cache-mb (the
// memory budget of its session cache). Shared by the two server executables' main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

namespace capsim::protocol {

struct ServiceLimitsCli {
  double deadline_s = 60.0;
  double session_cache_mb = 4096.0;

  /// `iteration` names what the deadline stops ("the lambda != 1 iteration").
  void add_options(CLI::App& app, const std::string& iteration) {
    app.add_option("--deadline-s", deadline_s,
                   "per-request deadline of " + iteration + ", s (Error DEADLINE_EXCEEDED past it)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--session-cache-mb", session_cache_mb,
                   "memory budget of the cached sessions, MiB (the least recently set are dropped)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
  }
  size_t session_cache_bytes() const { return static_cast<size_t>(session_cache_mb * 1024 * 1024); }
};

}  // namespace capsim::protocol
