#include "protocol/server_cli.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "protocol/endpoint.hpp"

namespace capsim::protocol {
namespace {
extern "C" void on_signal(int) { Server::request_stop(); }

/// How long the Server's teardown (sockets closed, ZeroMQ context terminated) may take once
/// serve() has returned. libzmq's zmq_ctx_term can block for ever on a CURVE socket on a slow
/// machine (libzmq issue 2733, open); a server asked to stop must stop.
constexpr std::chrono::seconds kTeardownLimit{5};
}  // namespace

void exit_unless_done_within(std::chrono::milliseconds limit, const std::string& what) {
  std::thread([limit, what] {
    std::this_thread::sleep_for(limit);
    std::fprintf(stderr, "%s did not finish within %lld ms; exiting without it\n", what.c_str(),
                 static_cast<long long>(limit.count()));
    std::fflush(stderr);
    std::_Exit(0);
  }).detach();
}

void ServerCli::add_options(CLI::App& app) {
  app.add_option("--bind", server.endpoint, "endpoint to bind: tcp://127.0.0.1:PORT (PORT may be *), ipc://PATH")
      ->capture_default_str();
  app.add_flag("--allow-remote", server.allow_remote,
               "allow binding a non-loopback address (serve other machines); needs --curve-secret and "
               "--curve-allow, or --insecure");
  app.add_flag("--insecure", server.insecure,
               "with --allow-remote: serve other machines without authentication or encryption");
  app.add_option("--curve-secret", curve_secret_file, "file with this server's CURVE secret key (capsim keygen)");
  app.add_option("--curve-allow", curve_allow_file, "file of authorised client CURVE public keys, one per line");
  app.add_option("--ready-fd", ready_fd,
                 "after binding, write 'listening on ENDPOINT' to this file descriptor and close it")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "OpenMP threads for the solver (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.add_option("--max-message-mb", max_message_mb, "largest accepted request frame, MiB")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void ServerCli::load_keys() {
  if (!curve_secret_file.empty()) server.curve_secret_key = read_key_file(curve_secret_file, true);
  if (!curve_allow_file.empty()) server.curve_allowed_keys = read_allowed_keys(curve_allow_file);
  server.on_refused = [](const std::string& what) { spdlog::warn("{}", what); };
}

void ServerCli::report_ready(const std::string& endpoint) const {
  std::printf("listening on %s\n", endpoint.c_str());
  std::fflush(stdout);
  spdlog::info("listening on {}", endpoint);
  if (ready_fd < 0) return;
  const std::string line = "listening on " + endpoint + "\n";
  if (::write(ready_fd, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
    throw std::runtime_error("--ready-fd " + std::to_string(ready_fd) + ": cannot write the endpoint");
  ::close(ready_fd);
}

int ServerCli::run(const Handler& handler, const std::vector<std::string>& capabilities) {
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + server.name + "] [%l] %v");
  server.max_message_bytes = static_cast<size_t>(max_message_mb * 1024 * 1024);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    load_keys();
    server.validate();
    Server s(server);
    report_ready(s.bound_endpoint());  // first line on stdout, before any log line
    if (server.insecure)
      spdlog::warn("--insecure: serving {} without authentication or encryption; anyone who reaches it can use it",
                   server.endpoint);
    if (!server.curve_secret_key.empty())
      spdlog::info("CURVE on; {} client key(s) admitted", server.curve_allowed_keys.size());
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
    exit_unless_done_within(kTeardownLimit, server.name + ": the ZeroMQ teardown");
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "%s: %s\n", server.name.c_str(), e.what());
    return 2;
  }
}

}  // namespace capsim::protocol
