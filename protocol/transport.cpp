#include "protocol/transport.hpp"

#include <algorithm>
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
  if (!allow_remote && !is_local_endpoint(endpoint))
    throw std::invalid_argument("refusing to bind '" + endpoint +
                                "': not loopback or ipc; pass --allow-remote to serve other hosts");
  if (max_message_bytes < 1024) throw std::invalid_argument("max_message_bytes must be >= 1024");
}

Envelope answer_frames(const std::vector<std::string>& frames, const Handler& handler,
                       const ServerOptions& options, const std::vector<std::string>& capabilities,
                       bool* shutdown) {
  return answer_frame_views(std::vector<std::string_view>(frames.begin(), frames.end()), handler, options,
                            capabilities, shutdown);
}

Envelope answer_frame_views(const std::vector<std::string_view>& frames, const Handler& handler,
                            const ServerOptions& options, const std::vector<std::string>& capabilities,
                            bool* shutdown) {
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

Server::Server(const ServerOptions& options)
    : options_(options), context_(1), socket_(context_, zmq::socket_type::router) {
  options_.validate();
  keep_heap_between_messages();
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::router_mandatory, false);
  socket_.bind(options_.endpoint);
}

Server::~Server() = default;

std::string Server::bound_endpoint() const { return socket_.get(zmq::sockopt::last_endpoint); }

void Server::request_stop() { g_stop = 1; }

void Server::serve(const Handler& handler, const std::vector<std::string>& capabilities) {
  g_stop = 0;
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
      reply = answer_frame_views(frames, handler, options_, capabilities, &shutdown);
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
  keep_heap_between_messages();
  if (options_.retries < 1) options_.retries = 1;
  reconnect();
}

void Client::reconnect() {
  if (socket_) socket_->close();
  socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::dealer);
  socket_->set(zmq::sockopt::linger, 0);
  socket_->set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(options_.max_message_bytes));
  socket_->connect(endpoint_);
}

ClientReply Client::attempt(const Envelope& request, std::chrono::milliseconds timeout) {
  ClientReply out;
  socket_->send(to_frame(request), zmq::send_flags::none);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    if (options_.peer_alive && !options_.peer_alive()) {
      out.status = ClientStatus::kPeerDied;
      out.message = "server at " + endpoint_ + " died while a request was pending";
      return out;
    }
    zmq::pollitem_t item{socket_->handle(), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, std::min(left, std::chrono::milliseconds(options_.peer_alive ? 100 : left.count())));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw;
    }
    if (!(item.revents & ZMQ_POLLIN)) continue;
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
  out.message = "no reply from " + endpoint_ + " within " + std::to_string(timeout.count()) + " ms";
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
    if (r.status != ClientStatus::kTimeout) {
      if (r.status != ClientStatus::kOk) reconnect();
      return r;
    }
    reconnect();  // lazy pirate: a fresh socket drops whatever the old one had queued
  }
  r.message += " (after " + std::to_string(options_.retries) + " tries)";
  return r;
}

}  // namespace capsim::protocol
