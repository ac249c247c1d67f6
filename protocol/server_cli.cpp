#include "protocol/server_cli.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>

namespace capsim::protocol {
namespace {
extern "C" void on_signal(int) { Server::request_stop(); }
}  // namespace

void ServerCli::add_options(CLI::App& app) {
  app.add_option("--bind", server.endpoint, "endpoint to bind: tcp://127.0.0.1:PORT (PORT may be *), ipc://PATH")
      ->capture_default_str();
  app.add_flag("--allow-remote", server.allow_remote, "allow binding a non-loopback address (serve other machines)");
  app.add_option("--threads", threads, "OpenMP threads for the solver (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.add_option("--max-message-mb", max_message_mb, "largest accepted request frame, MiB")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

int ServerCli::run(const Handler& handler, const std::vector<std::string>& capabilities) {
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + server.name + "] [%l] %v");
  server.max_message_bytes = static_cast<size_t>(max_message_mb * 1024 * 1024);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    Server s(server);
    std::printf("listening on %s\n", s.bound_endpoint().c_str());
    std::fflush(stdout);
    spdlog::info("listening on {}", s.bound_endpoint());
    s.serve(
        [&](const Envelope& req) {
          spdlog::debug("request {} '{}' session '{}'", req.request_id(), body_name(req), req.session_id());
          try {
            return handler(req);
          } catch (const RequestError& e) {
            spdlog::warn("request {} '{}': {} {}", req.request_id(), body_name(req), code_name(e.code()), e.what());
            throw;
          }
        },
        capabilities);
    spdlog::info("shutting down");
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "%s: %s\n", server.name.c_str(), e.what());
    return 2;
  }
}

}  // namespace capsim::protocol
