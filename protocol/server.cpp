// The ROUTER side of the transport: option checks, the pure frame → reply function, and the
// serving loop.
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "common/peak_memory.hpp"
#include "protocol/endpoint.hpp"
#include "protocol/zmq_transport.hpp"

namespace capsim::protocol {
namespace {

volatile std::sig_atomic_t g_stop = 0;
/// How long the close after a Shutdown may take to write the reply out to the asking peer.
constexpr int kShutdownReplyLingerMs = 1000;

/// CAPSIM_TEST_NO_CONNECTION_GUARD=1 serves without the ConnectionGuard: only so that the tests
/// of its bounds can show that they fail without it (docs/testing.md).
bool guard_disabled_for_tests() {
  const char* v = std::getenv("CAPSIM_TEST_NO_CONNECTION_GUARD");
  return v && std::string(v) == "1";
}

Envelope bare_error(ErrorCode code, const std::string& msg) {
  Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.mutable_error()->set_code(code);
  e.mutable_error()->set_message(msg);
  return e;
}

Envelope oversize_error(size_t size, size_t limit) {
  return bare_error(
      capsim::v1::Error::BAD_MESSAGE,
      "message of " + std::to_string(size) + " bytes exceeds the limit of " + std::to_string(limit) + " bytes");
}

}  // namespace

void ServerOptions::validate() const {
  validate_endpoint(endpoint);
  refuse_foreign_ipc_path(endpoint);
  if (max_message_bytes < 1024) throw std::invalid_argument("max_message_bytes must be >= 1024");
  const bool curve = !curve_secret_key.empty();
  if (curve && !is_z85_key(curve_secret_key))
    throw std::invalid_argument("the CURVE secret key is not 40 Z85 characters");
  if (curve && curve_allowed_keys.empty())
    throw std::invalid_argument("--curve-secret needs --curve-allow FILE: the client public keys to admit");
  if (!curve && !curve_allowed_keys.empty()) throw std::invalid_argument("--curve-allow needs --curve-secret FILE");
  if (insecure && !allow_remote) throw std::invalid_argument("--insecure only makes sense with --allow-remote");
  if (insecure && curve) throw std::invalid_argument("--insecure contradicts --curve-secret: choose one");
  if (is_local_endpoint(endpoint)) return;
  std::string remote;
  for (const auto& a : tcp_addresses(endpoint))
    if (!is_loopback_host(a)) remote = a;
  if (!allow_remote)
    throw std::invalid_argument("refusing to bind '" + endpoint + "': '" + remote +
                                "' is not loopback or ipc; pass --allow-remote (with --curve-secret and "
                                "--curve-allow, see docs/remote.md) to serve other hosts");
  if (!curve && !insecure)
    throw std::invalid_argument("refusing to serve '" + endpoint +
                                "' to other hosts without CURVE: pass "
                                "--curve-secret FILE --curve-allow FILE (docs/remote.md), or --insecure to "
                                "serve anyone who reaches the port, unauthenticated and unencrypted");
}

bool shutdown_allowed_from(const std::string& peer_address, const std::string& endpoint) {
  if (!peer_address.empty()) return is_loopback_host(peer_address);
  return tcp_addresses(endpoint).empty();  // no peer IP: allowed only where nothing listens on tcp
}

Envelope answer_frames(const std::vector<std::string>& frames, const Handler& handler, const ServerOptions& options,
                       const std::vector<std::string>& capabilities, bool* shutdown, bool peer_may_shut_down) {
  return answer_frame_views(std::vector<std::string_view>(frames.begin(), frames.end()), handler, options, capabilities,
                            shutdown, peer_may_shut_down);
}

Envelope answer_frame_views(const std::vector<std::string_view>& frames, const Handler& handler,
                            const ServerOptions& options, const std::vector<std::string>& capabilities, bool* shutdown,
                            bool peer_may_shut_down) {
  *shutdown = false;
  if (frames.size() != 1)
    return bare_error(capsim::v1::Error::BAD_MESSAGE, "expected exactly one frame holding one Envelope, got " +
                                                          std::to_string(frames.size()) +
                                                          " frames (no empty delimiter frame: use DEALER, not REQ)");
  const std::string_view payload = frames[0];
  if (payload.size() > options.max_message_bytes) return oversize_error(payload.size(), options.max_message_bytes);
  Envelope request;
  if (payload.empty() || payload.size() > static_cast<size_t>(std::numeric_limits<int>::max()) ||
      !request.ParseFromArray(payload.data(), static_cast<int>(payload.size())))
    return bare_error(capsim::v1::Error::BAD_MESSAGE,
                      "frame of " + std::to_string(payload.size()) + " bytes is not a serialized capsim.v1.Envelope");
  if (request.protocol_version() != kProtocolVersion)
    return error_reply(request, capsim::v1::Error::VERSION_MISMATCH,
                       "client speaks protocol version " + std::to_string(request.protocol_version()) +
                           ", this server speaks " + std::to_string(kProtocolVersion));
  try {
    switch (request.body_case()) {
      case Envelope::kPing: {
        Envelope r = reply_to(request);
        auto* pong = r.mutable_pong();
        pong->set_protocol_version(kProtocolVersion);
        pong->set_server(options.name);
        pong->set_peak_rss_bytes(common::peak_rss_bytes());
        for (const auto& c : capabilities) pong->add_capabilities(c);
        return r;
      }
      case Envelope::kShutdown: {
        if (!peer_may_shut_down)
          return error_reply(request, capsim::v1::Error::UNAUTHORIZED,
                             "Shutdown refused: only loopback, ipc or CURVE-authorised peers may stop this server");
        *shutdown = true;
        Envelope r = reply_to(request);
        r.mutable_ack();
        return r;
      }
      case Envelope::BODY_NOT_SET:
        return error_reply(request, capsim::v1::Error::BAD_MESSAGE, "envelope has no body");
      default: {
        Envelope r = handler(request);
        r.set_protocol_version(kProtocolVersion);
        r.set_session_id(request.session_id());
        r.set_request_id(request.request_id());
        return r;
      }
    }
  } catch (const RequestError& e) {
    return error_reply(request, e.code(), e.what());
  } catch (const std::exception& e) {
    return error_reply(request, capsim::v1::Error::INTERNAL, std::string("internal error: ") + e.what());
  }
}

struct Server::Impl {
  explicit Impl(const ServerOptions& options);
  bool peer_may_shut_down(const zmq::message_t& frame) const;
  void serve(const Handler& handler, const std::vector<std::string>& capabilities);
  ServerOptions options_;
  zmq::context_t context_{1};
  std::unique_ptr<ZapHandler> zap_;  ///< CURVE only; bound before socket_ binds
  zmq::socket_t socket_;
  std::unique_ptr<ConnectionGuard> guard_;  ///< made before socket_ binds, destroyed before it closes
};

Server::Server(const ServerOptions& options) : impl_(std::make_unique<Impl>(options)) {}

Server::Impl::Impl(const ServerOptions& options) : options_(options) {
  // Reset here, not in serve(): a SIGTERM that arrives between the bind (after which a
  // spawned server reports its endpoint) and serve() must still stop the loop.
  g_stop = 0;
  options_.validate();
  keep_heap_between_messages();
  const bool curve = !options_.curve_secret_key.empty();
  if (curve && !curve_available()) throw std::runtime_error("--curve-secret: this libzmq was built without CURVE");
  // The ZAP handler first: a CURVE socket that finds none admits every client.
  if (curve) zap_ = std::make_unique<ZapHandler>(context_, options_.curve_allowed_keys, options_.on_refused);
  socket_ = zmq::socket_t(context_, zmq::socket_type::router);
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::router_mandatory, false);
  // A frame above the hard cap is never buffered: libzmq's decoder reads the size in the
  // frame header and drops the connection (the request gets no reply).
  socket_.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(options_.hard_message_cap()));
  socket_.set(zmq::sockopt::handshake_ivl, options_.handshake_ms);
  socket_.set(zmq::sockopt::ipv6, is_ipv6_endpoint(options_.endpoint));
  if (!guard_disabled_for_tests())
    guard_ =
        std::make_unique<ConnectionGuard>(context_, socket_,
                                          GuardBounds{connection_bound(options_.max_connections),
                                                      options_.in_flight_per_connection(), options_.in_flight_total()},
                                          options_.on_refused);
  if (curve) {
    socket_.set(zmq::sockopt::curve_server, true);
    socket_.set(zmq::sockopt::curve_secretkey, options_.curve_secret_key);
    socket_.set(zmq::sockopt::zap_domain, "capsim");
  }
  socket_.bind(bindable_endpoint(options_.endpoint));
}

bool Server::Impl::peer_may_shut_down(const zmq::message_t& frame) const {
  if (zap_) return true;  // every peer of a CURVE server passed the ZAP allow-list
  const char* address = zmq_msg_gets(const_cast<zmq_msg_t*>(frame.handle()), "Peer-Address");
  return shutdown_allowed_from(address ? address : "", options_.endpoint);
}

Server::~Server() = default;

std::string Server::bound_endpoint() const { return impl_->socket_.get(zmq::sockopt::last_endpoint); }

void Server::request_stop() { g_stop = 1; }

void Server::serve(const Handler& handler, const std::vector<std::string>& capabilities) {
  impl_->serve(handler, capabilities);
}

void Server::Impl::serve(const Handler& handler, const std::vector<std::string>& capabilities) {
  while (!g_stop) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, std::chrono::milliseconds(200));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw;
    }
    if (!(item.revents & ZMQ_POLLIN)) continue;
    // ROUTER: first frame is the peer identity added by ZeroMQ, the rest is the payload.
    zmq::message_t identity;
    if (!socket_.recv(identity, zmq::recv_flags::none)) continue;
    // The descriptor the message came in on (ZMQ_SRCFD: deprecated in libzmq 4.3 but the only
    // way to it): the guard counts the bytes of that connection as delivered from here on.
    const int source_fd = zmq_msg_get(identity.handle(), ZMQ_SRCFD);
    // The payload frames stay in their messages; the parser reads them in place.
    std::vector<zmq::message_t> parts;
    size_t oversized = 0;
    while (socket_.get(zmq::sockopt::rcvmore)) {
      zmq::message_t part;
      (void)socket_.recv(part, zmq::recv_flags::none);
      if (part.size() > options_.max_message_bytes) oversized = std::max(oversized, part.size());
      parts.push_back(std::move(part));
    }
    if (guard_ && source_fd >= 0) guard_->delivered(source_fd);
    bool shutdown = false;
    Envelope reply;
    if (oversized) {
      reply = oversize_error(oversized, options_.max_message_bytes);
    } else {
      std::vector<std::string_view> frames;
      frames.reserve(parts.size());
      for (const auto& p : parts) frames.emplace_back(static_cast<const char*>(p.data()), p.size());
      const bool may_stop = parts.empty() || peer_may_shut_down(parts.front());
      reply = answer_frame_views(frames, handler, options_, capabilities, &shutdown, may_stop);
    }
    parts.clear();
    socket_.send(identity, zmq::send_flags::sndmore);
    socket_.send(to_frame(reply), zmq::send_flags::none);
    if (shutdown) {
      // The reply is only queued: with linger 0 the close in ~Server could drop it before the
      // I/O thread wrote it, and the client that asked would wait for nothing.
      socket_.set(zmq::sockopt::linger, kShutdownReplyLingerMs);
      break;
    }
  }
}

}  // namespace capsim::protocol
