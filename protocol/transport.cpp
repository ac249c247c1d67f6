#include "protocol/transport.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <csignal>
#include <stdexcept>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "protocol/endpoint.hpp"

namespace capsim::protocol {
namespace {

volatile std::sig_atomic_t g_stop = 0;

Envelope bare_error(ErrorCode code, const std::string& msg) {
  Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.mutable_error()->set_code(code);
  e.mutable_error()->set_message(msg);
  return e;
}

Envelope oversize_error(size_t size, size_t limit) {
  return bare_error(capsim::v1::Error::BAD_MESSAGE, "message of " + std::to_string(size) +
                                                        " bytes exceeds the limit of " +
                                                        std::to_string(limit) + " bytes");
}

}  // namespace

uint64_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;  // "VmHWM:  1234 kB"
  return 0;
}

zmq::message_t to_frame(const Envelope& envelope) {
  zmq::message_t frame(envelope.ByteSizeLong());
  // ByteSizeLong() above cached the sizes, as SerializeAsString() does before the same call.
  envelope.SerializeWithCachedSizesToArray(static_cast<uint8_t*>(frame.data()));
  return frame;
}

void keep_heap_between_messages() {
#if defined(__GLIBC__)
  // Why (docs/performance.md, "the cost of the split"): with glibc's default 128 KiB trim
  // threshold, freeing the arrays of one evaluation (2562 nodes: 61 KB per array, 123 KB per
  // request frame) hands the top of the heap back to the kernel, and the next request faults
  // every page in again: ~90-120 minor faults per exchange at 2562 nodes, 2.6-4.3 ms of
  // encoding + decoding on the virtualised build machine against 0.05 ms without them.
  // Keep up to 64 MiB free at the top of the heap and serve blocks below 32 MiB (glibc's own
  // dynamic maximum) from it; peak memory is unchanged within 1.5 MB (s = 5).
  static const bool done = [] {
    if (std::getenv("MALLOC_TRIM_THRESHOLD_") || std::getenv("MALLOC_MMAP_THRESHOLD_")) return false;
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    return true;
  }();
  (void)done;
#endif
}

void ServerOptions::validate() const {
  validate_endpoint(endpoint);
  if (max_message_bytes < 1024) throw std::invalid_argument("max_message_bytes must be >= 1024");
  const bool curve = !curve_secret_key.empty();
  if (curve && !is_z85_key(curve_secret_key)) throw std::invalid_argument("the CURVE secret key is not 40 Z85 characters");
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
    throw std::invalid_argument("refusing to serve '" + endpoint + "' to other hosts without CURVE: pass "
                                "--curve-secret FILE --curve-allow FILE (docs/remote.md), or --insecure to "
                                "serve anyone who reaches the port, unauthenticated and unencrypted");
}

bool shutdown_allowed_from(const std::string& peer_address, const std::string& endpoint) {
  if (!peer_address.empty()) return is_loopback_host(peer_address);
  return tcp_addresses(endpoint).empty();  // no peer IP: allowed only where nothing listens on tcp
}

Envelope answer_frames(const std::vector<std::string>& frames, const Handler& handler,
                       const ServerOptions& options, const std::vector<std::string>& capabilities,
                       bool* shutdown, bool peer_may_shut_down) {
  return answer_frame_views(std::vector<std::string_view>(frames.begin(), frames.end()), handler, options,
                            capabilities, shutdown, peer_may_shut_down);
}

Envelope answer_frame_views(const std::vector<std::string_view>& frames, const Handler& handler,
                            const ServerOptions& options, const std::vector<std::string>& capabilities,
                            bool* shutdown, bool peer_may_shut_down) {
  *shutdown = false;
  if (frames.size() != 1)
    return bare_error(capsim::v1::Error::BAD_MESSAGE,
                      "expected exactly one frame holding one Envelope, got " +
                          std::to_string(frames.size()) + " frames (no empty delimiter frame: use DEALER, not REQ)");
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
        pong->set_peak_rss_bytes(peak_rss_bytes());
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

Server::Server(const ServerOptions& options) : options_(options), context_(1) {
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
  if (curve) {
    socket_.set(zmq::sockopt::curve_server, true);
    socket_.set(zmq::sockopt::curve_secretkey, options_.curve_secret_key);
    socket_.set(zmq::sockopt::zap_domain, "capsim");
  }
  socket_.bind(options_.endpoint);
}

bool Server::peer_may_shut_down(const zmq::message_t& frame) const {
  if (zap_) return true;  // every peer of a CURVE server passed the ZAP allow-list
  const char* address = zmq_msg_gets(const_cast<zmq_msg_t*>(frame.handle()), "Peer-Address");
  return shutdown_allowed_from(address ? address : "", options_.endpoint);
}

Server::~Server() = default;

std::string Server::bound_endpoint() const { return socket_.get(zmq::sockopt::last_endpoint); }

void Server::request_stop() { g_stop = 1; }

void Server::serve(const Handler& handler, const std::vector<std::string>& capabilities) {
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
    // The payload frames stay in their messages; the parser reads them in place.
    std::vector<zmq::message_t> parts;
    size_t oversized = 0;
    while (socket_.get(zmq::sockopt::rcvmore)) {
      zmq::message_t part;
      (void)socket_.recv(part, zmq::recv_flags::none);
      if (part.size() > options_.max_message_bytes) oversized = std::max(oversized, part.size());
      parts.push_back(std::move(part));
    }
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
    if (shutdown) break;
  }
}

Client::Client(zmq::context_t& context, std::string endpoint, ClientOptions options)
    : context_(context), endpoint_(std::move(endpoint)), options_(options) {
  validate_endpoint(endpoint_);
  if (options_.curve_server_key.empty() != options_.curve_secret_key.empty())
    throw std::invalid_argument("CURVE needs both the server's public key and this client's secret key");
  if (!options_.curve_server_key.empty() &&
      (!is_z85_key(options_.curve_server_key) || !is_z85_key(options_.curve_secret_key)))
    throw std::invalid_argument("CURVE keys must be 40 Z85 characters");
  keep_heap_between_messages();
  if (options_.retries < 1) options_.retries = 1;
  reconnect();
}

Client::~Client() { close_link(); }

void Client::close_link() {
  // Order matters. libzmq's I/O thread writes socket_'s events to the monitor's own PAIR with a
  // blocking send; once our reading end is closed that send waits for a reader forever, and the
  // I/O thread it blocks serves every socket of the context (the other server's link, and the
  // socket that replaces this one after a restart: no reply to anything). So: stop the monitor
  // first (synchronous, under libzmq's monitor lock: no event is sent after it returns), then
  // close the reading end, then the socket.
  if (socket_ && monitor_) (void)zmq_socket_monitor(socket_->handle(), nullptr, 0);
  if (monitor_) monitor_->close();
  if (socket_) socket_->close();
  monitor_.reset();
  socket_.reset();
}

void Client::reconnect() {
  close_link();
  link_up_ = false;
  socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::dealer);
  socket_->set(zmq::sockopt::linger, 0);
  socket_->set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(options_.max_message_bytes));
  if (!options_.curve_server_key.empty()) {
    socket_->set(zmq::sockopt::curve_serverkey, options_.curve_server_key);
    socket_->set(zmq::sockopt::curve_publickey, public_key_of(options_.curve_secret_key));
    socket_->set(zmq::sockopt::curve_secretkey, options_.curve_secret_key);
  }
  if (options_.heartbeat.count() > 0) {
    const int timeout_ms = static_cast<int>(options_.link_timeout.count());
    socket_->set(zmq::sockopt::heartbeat_ivl, static_cast<int>(options_.heartbeat.count()));
    socket_->set(zmq::sockopt::heartbeat_timeout, timeout_ms);
    socket_->set(zmq::sockopt::heartbeat_ttl, 2 * timeout_ms);  // the server drops us if we vanish
    socket_->set(zmq::sockopt::handshake_ivl, timeout_ms);
    // Events of this socket arrive on a PAIR (zmq_socket_monitor), read in attempt().
    static std::atomic<uint64_t> monitors{0};  // inproc names are per context; never reuse one
    const std::string mon = "inproc://capsim-client-monitor-" + std::to_string(monitors++);
    const int events = ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_DISCONNECTED | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH |
                       ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL;
    if (zmq_socket_monitor(socket_->handle(), mon.c_str(), events) != 0) throw zmq::error_t();
    monitor_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::pair);
    monitor_->set(zmq::sockopt::linger, 0);
    // No high-water mark towards us: events are read only while a request waits, and a full
    // pipe would block the I/O thread as above (a refused key retried every 100 ms for as long
    // as the link stays idle). Each event is two small frames.
    monitor_->set(zmq::sockopt::rcvhwm, 0);
    monitor_->connect(mon);
  } else {
    monitor_.reset();
  }
  socket_->connect(endpoint_);
}

std::optional<ClientReply> Client::read_link_events(bool pending) {
  if (!monitor_) return std::nullopt;
  zmq::message_t head, address;
  while (monitor_->recv(head, zmq::recv_flags::dontwait)) {
    // Frame 1: uint16 event, uint32 value; frame 2: the endpoint.
    if (monitor_->get(zmq::sockopt::rcvmore)) (void)monitor_->recv(address, zmq::recv_flags::none);
    uint16_t event = 0;
    uint32_t value = 0;
    if (head.size() >= 6) {
      std::memcpy(&event, head.data(), 2);
      std::memcpy(&value, static_cast<const char*>(head.data()) + 2, 4);
    }
    ClientReply out;
    if (event == ZMQ_EVENT_HANDSHAKE_SUCCEEDED) {
      link_up_ = true;
      link_problem_.clear();
    } else if (event == ZMQ_EVENT_DISCONNECTED) {
      const bool was_up = link_up_;
      link_up_ = false;
      if (pending && was_up) {
        out.status = ClientStatus::kLinkLost;
        out.message = "link to " + endpoint_ + " lost while a request was pending (no heartbeat answered within " +
                      std::to_string(options_.link_timeout.count()) + " ms, or the connection dropped)";
        return out;
      }
    } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
      out.status = ClientStatus::kUnauthorized;
      out.message = "server at " + endpoint_ + " refused this client's CURVE key (ZAP status " + std::to_string(value) +
                    "); add its public key to the server's --curve-allow file";
      return out;
    } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL || event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) {
      link_problem_ = "; the handshake failed (wrong server key, or CURVE on one side only?)";
    }
  }
  return std::nullopt;
}

ClientReply Client::attempt(const Envelope& request, std::chrono::milliseconds timeout) {
  ClientReply out;
  (void)read_link_events(false);  // whatever happened between requests
  socket_->send(to_frame(request), zmq::send_flags::none);
  const auto sent = std::chrono::steady_clock::now();
  const auto deadline = sent + timeout;
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    if (left.count() <= 0) break;
    if (options_.peer_alive && !options_.peer_alive()) {
      out.status = ClientStatus::kPeerDied;
      out.message = "server at " + endpoint_ + " died while a request was pending";
      return out;
    }
    if (auto failed = read_link_events(true)) return *failed;
    if (monitor_ && !link_up_ && now - sent > options_.link_timeout) {
      out.status = ClientStatus::kLinkLost;
      out.message = "no connection to " + endpoint_ + " within " + std::to_string(options_.link_timeout.count()) +
                    " ms" + link_problem_;
      return out;
    }
    zmq::pollitem_t items[2] = {{socket_->handle(), 0, ZMQ_POLLIN, 0}, {monitor_ ? monitor_->handle() : nullptr, 0, ZMQ_POLLIN, 0}};
    const bool slice = options_.peer_alive || monitor_;
    try {
      zmq::poll(items, monitor_ ? 2 : 1, std::min(left, std::chrono::milliseconds(slice ? 100 : left.count())));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw;
    }
    if (!(items[0].revents & ZMQ_POLLIN)) continue;
    zmq::message_t msg;
    (void)socket_->recv(msg, zmq::recv_flags::none);
    bool multipart = socket_->get(zmq::sockopt::rcvmore);
    while (socket_->get(zmq::sockopt::rcvmore)) {
      zmq::message_t extra;
      (void)socket_->recv(extra, zmq::recv_flags::none);
    }
    Envelope reply;
    if (multipart || !reply.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) {
      out.status = ClientStatus::kBadReply;
      out.message = "reply from " + endpoint_ + " is not one serialized Envelope frame";
      return out;
    }
    if (reply.request_id() != request.request_id()) continue;  // stale reply of an earlier try
    out.envelope = std::move(reply);
    return out;
  }
  out.status = ClientStatus::kTimeout;
  out.message = "no reply from " + endpoint_ + " within " + std::to_string(timeout.count()) + " ms" +
                (monitor_ && link_up_ ? " (the link is alive: the server is busy or stuck)" : "");
  return out;
}

ClientReply Client::request_once(Envelope request, std::chrono::milliseconds timeout) {
  request.set_request_id(next_request_id_++);
  ClientReply r = attempt(request, timeout);
  r.tries = 1;
  if (r.status != ClientStatus::kOk) reconnect();
  return r;
}

ClientReply Client::request(Envelope request) {
  ClientReply r;
  for (int t = 1; t <= options_.retries; ++t) {
    request.set_request_id(next_request_id_++);
    r = attempt(request, options_.timeout);
    r.tries = t;
    if (r.status != ClientStatus::kTimeout && r.status != ClientStatus::kLinkLost) {
      if (r.status != ClientStatus::kOk) reconnect();
      return r;
    }
    reconnect();  // lazy pirate: a fresh socket drops whatever the old one had queued
  }
  r.message += " (after " + std::to_string(options_.retries) + " tries)";
  return r;
}

}  // namespace capsim::protocol
