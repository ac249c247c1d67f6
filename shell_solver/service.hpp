// Wall service: maps one capsim.v1 request (ShellSetup, ShellEvaluate) to the wall kernels
// (membrane, MITC3 shell) or a stub (edge springs, zero load) and one reply, without
// any socket. Sessions cache topology and parameters; the wall state (shell rotations) travels
// with each request and reply, so the server holds none between requests.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "protocol/envelope.hpp"
#include "protocol/session_cache.hpp"

namespace capsim::wall {

struct WallServiceOptions {
  size_t max_sessions = 16;                    ///< least recently used sessions beyond this are dropped
  size_t max_session_bytes = size_t(4) << 30;  ///< … and beyond this many accounted bytes
  /// Per-request deadline of the shell's rotation Newton, seconds from the request's arrival:
  /// Error{DEADLINE_EXCEEDED} past it (below the orchestrator's default timeout_s, 120 s).
  double deadline_s = 60.0;
};

class WallService {
 public:
  explicit WallService(WallServiceOptions options = {});
  ~WallService();
  protocol::Envelope handle(const protocol::Envelope& request);
  std::vector<std::string> capabilities() const;

 private:
  struct Session;
  protocol::Envelope setup(const protocol::Envelope& request);
  protocol::Envelope evaluate(const protocol::Envelope& request);
  WallServiceOptions options_;
  protocol::SessionCache<Session> sessions_;
};

}  // namespace capsim::wall
