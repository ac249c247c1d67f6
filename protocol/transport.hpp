// ZeroMQ transport of the capsim.v1 protocol. Server: a ROUTER socket that answers every
// request frame with exactly one Envelope frame, turning every framing problem (garbage,
// several frames, oversize, wrong version) and every exception into a typed Error reply and
// serving on. Client: a DEALER socket with per-request timeout and bounded retries, closing and
// reconnecting the socket between tries (zguide "lazy pirate"), matching replies by request_id.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
#include <zmq.hpp>

#include "protocol/envelope.hpp"

namespace capsim::protocol {

/// This process's peak resident memory (VmHWM of /proc/self/status), 0 if unknown.
uint64_t peak_rss_bytes();

/// One frame holding `envelope` serialised straight into the message buffer: the bytes of
/// SerializeAsString() without the intermediate string and the copy into the frame.
zmq::message_t to_frame(const Envelope& envelope);

/// Keep freed heap memory for the next message instead of giving it back to the kernel after
/// every request (glibc: trim and mmap thresholds raised, see transport.cpp). Called by the
/// Server and Client constructors; idempotent; does nothing if the MALLOC_TRIM_THRESHOLD_ or
/// MALLOC_MMAP_THRESHOLD_ environment variables choose otherwise.
void keep_heap_between_messages();

struct ServerOptions {
  std::string endpoint = "tcp://127.0.0.1:5555";
  bool allow_remote = false;           ///< bind a non-loopback address only when asked
  size_t max_message_bytes = 512u << 20;  ///< larger frames get Error{BAD_MESSAGE}
  std::string name = "capsim-server";  ///< Pong.server
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Maps one request envelope to one reply envelope (the service). May throw RequestError
/// (→ that Error) or any std::exception (→ Error{INTERNAL}).
using Handler = std::function<Envelope(const Envelope&)>;

class Server {
 public:
  explicit Server(const ServerOptions& options);
  ~Server();
  /// The endpoint actually bound (resolves tcp://…:* to the chosen port).
  std::string bound_endpoint() const;
  /// Serve until a Shutdown request is answered or `stop()` is called from a signal handler.
  /// Ping is answered here with `capabilities`; version checks happen before `handler`.
  void serve(const Handler& handler, const std::vector<std::string>& capabilities);
  /// Ask serve() to return after the request in progress (async-signal-safe).
  static void request_stop();

 private:
  ServerOptions options_;
  zmq::context_t context_;
  zmq::socket_t socket_;
};

/// Pure function behind Server::serve for one received frame list, testable without sockets:
/// parses, checks version and framing, answers Ping/Shutdown, otherwise calls `handler`.
/// Sets `*shutdown` when the request was a Shutdown.
Envelope answer_frames(const std::vector<std::string>& payload_frames, const Handler& handler,
                       const ServerOptions& options, const std::vector<std::string>& capabilities,
                       bool* shutdown);
/// The same on frames that stay owned by the caller (Server::serve: views of the received
/// ZeroMQ messages, parsed without copying them).
Envelope answer_frame_views(const std::vector<std::string_view>& payload_frames, const Handler& handler,
                            const ServerOptions& options, const std::vector<std::string>& capabilities,
                            bool* shutdown);

struct ClientOptions {
  std::chrono::milliseconds timeout{60000};  ///< per try
  int retries = 3;                            ///< tries in all (≥ 1)
  size_t max_message_bytes = 1u << 30;
  /// Optional liveness probe polled while waiting (e.g. "is the spawned child still
  /// running?"); returning false ends the wait at once with kPeerDied.
  std::function<bool()> peer_alive;
};

enum class ClientStatus { kOk, kTimeout, kBadReply, kPeerDied };

struct ClientReply {
  ClientStatus status = ClientStatus::kOk;
  Envelope envelope;      ///< valid when kOk (may hold an Error body: a solver error)
  std::string message;    ///< for kTimeout / kBadReply
  int tries = 0;
};

class Client {
 public:
  Client(zmq::context_t& context, std::string endpoint, ClientOptions options = {});
  /// Send `request` (its request_id is overwritten by a fresh one) and wait for the matching
  /// reply; on timeout, reconnect and resend up to options.retries tries in all.
  ClientReply request(Envelope request);
  /// One try with a custom timeout and no retry (liveness checks).
  ClientReply request_once(Envelope request, std::chrono::milliseconds timeout);
  const std::string& endpoint() const { return endpoint_; }
  /// Drop the socket and open a new one (after a server restart).
  void reconnect();

 private:
  ClientReply attempt(const Envelope& request, std::chrono::milliseconds timeout);
  zmq::context_t& context_;
  std::string endpoint_;
  ClientOptions options_;
  std::unique_ptr<zmq::socket_t> socket_;
  uint64_t next_request_id_ = 1;
};

}  // namespace capsim::protocol
