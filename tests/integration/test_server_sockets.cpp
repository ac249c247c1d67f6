// Verify that the real server executables, reached over TCP, answer every malformed request
// (garbage, several frames, wrong version, oversized frame, evaluate before setup, wrong
// lengths, NaN, bad indices) with a typed Error and keep serving; that a frame above the hard
// cap is dropped without being buffered; that they report their endpoint only once bound; that
// a non-loopback bind needs --allow-remote with CURVE or --insecure; and that a CURVE server
// serves only the client keys it lists; that an authorised client is served during a flood of
// idle connections; that a whole multipart message, and the bytes all connections hold in
// flight, are bounded (not only each frame) while the server serves on; that both bounds and
// the flood test fail without the connection guard; and that endpoints are refused or served as
// docs/remote.md spells them.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <cmath>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "protocol/curve.hpp"

#include "geometry/icosphere.hpp"
#include "process_helpers.hpp"
#include "protocol/convert.hpp"
#include "protocol/envelope.hpp"

using namespace capsim;
using capsim::v1::Error;
using protocol::Envelope;

namespace {

// GCC announces AddressSanitizer with __SANITIZE_ADDRESS__, clang 14 only through __has_feature.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

/// A Ping over a fresh DEALER at `endpoint`: whether a Pong came within `timeout_ms`.
bool pings(const std::string& endpoint, int timeout_ms, bool ipv6 = false) {
  zmq::context_t ctx;
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::rcvtimeo, timeout_ms);
  s.set(zmq::sockopt::ipv6, ipv6);
  s.connect(endpoint);
  Envelope p = protocol::make_request("", 1);
  p.mutable_ping();
  s.send(zmq::buffer(p.SerializeAsString()), zmq::send_flags::none);
  zmq::message_t m;
  Envelope r;
  return s.recv(m, zmq::recv_flags::none).has_value() && r.ParseFromArray(m.data(), static_cast<int>(m.size())) &&
         r.has_pong();
}

/// An idle TCP connection to 127.0.0.1:PORT that sends nothing (non-blocking: a full accept
/// queue does not stall the test; -1 when refused).
int idle_connection(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// A peer that speaks ZMTP 3.0 (NULL mechanism, as a DEALER) over a plain TCP socket, so that a
/// test can send frames of any size and number, or stop inside one, without buffering them.
class RawZmtpPeer {
 public:
  explicit RawZmtpPeer(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const timeval limit{3, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &limit, sizeof limit);
    ok_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    std::string greeting(64, '\0');
    greeting[0] = '\xff', greeting[9] = '\x7f', greeting[10] = 3;
    greeting.replace(12, 4, "NULL");
    const std::string ready = std::string("\x04\x1c\x05READY\x0bSocket-Type\0\0\0\x06", 24) + "DEALER";
    ok_ = ok_ && write(greeting) && write(ready);
  }
  ~RawZmtpPeer() { ::close(fd_); }
  RawZmtpPeer(const RawZmtpPeer&) = delete;
  RawZmtpPeer& operator=(const RawZmtpPeer&) = delete;
  /// The header of a long frame of `size` bytes, followed by more frames when `more`.
  bool frame_header(uint64_t size, bool more) {
    std::string h(9, '\0');
    h[0] = static_cast<char>(more ? 0x03 : 0x02);
    for (int i = 0; i < 8; ++i) h[8 - i] = static_cast<char>((size >> (8 * i)) & 0xff);
    return write(h);
  }
  /// `n` bytes of frame data; false once the server has closed the connection.
  bool data(size_t n) {
    static const std::string chunk(1u << 20, 'x');
    for (size_t left = n; left > 0;) {
      const size_t k = std::min(left, chunk.size());
      if (!write(std::string_view(chunk.data(), k))) return false;
      left -= k;
    }
    return true;
  }
  /// Whether the server has closed this connection (its greeting read and discarded).
  bool closed_by_server() {
    char b[4096];
    for (;;) {
      const ssize_t r = ::recv(fd_, b, sizeof b, MSG_DONTWAIT);
      if (r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) return true;
      if (r < 0) return false;
    }
  }
  size_t sent() const { return sent_; }

 private:
  bool write(std::string_view bytes) {
    for (size_t off = 0; ok_ && off < bytes.size();) {
      const ssize_t w = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (w <= 0) return ok_ = false;
      off += static_cast<size_t>(w), sent_ += static_cast<size_t>(w);
    }
    return ok_;
  }
  int fd_;
  bool ok_ = false;
  size_t sent_ = 0;
};

/// A Ping with request id `id` over a fresh connection to `endpoint`: the reply's bytes, or
/// nothing when none came within 5 s.
std::optional<std::string> ping_over_a_fresh_connection(const std::string& endpoint, uint64_t id) {
  zmq::context_t ctx;
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::rcvtimeo, 5000);
  s.connect(endpoint);
  Envelope p = protocol::make_request("", id);
  p.mutable_ping();
  s.send(zmq::buffer(p.SerializeAsString()), zmq::send_flags::none);
  zmq::message_t m;
  if (!s.recv(m, zmq::recv_flags::none)) return std::nullopt;
  return m.to_string();
}

/// A server of `name` at --max-message-mb 1 on a free loopback port, with or without its
/// connection guard (CAPSIM_TEST_NO_CONNECTION_GUARD, docs/testing.md), under `ulimit -n` of
/// `fd_limit` (0: as inherited).
struct TestServer {
  TestServer(const std::string& name, bool guard, int fd_limit = 0) {
    const std::string prefix = (fd_limit > 0 ? "ulimit -n " + std::to_string(fd_limit) + " && " : std::string()) +
                               (guard ? "" : "export CAPSIM_TEST_NO_CONNECTION_GUARD=1 && ");
    child = proc::spawn({"/bin/bash", "-c", prefix + "exec \"$0\" \"$@\"", proc::bin(name), "--bind",
                         "tcp://127.0.0.1:*", "--max-message-mb", "1", "--log-level", "error"},
                        true);
    const std::string line = proc::read_line(child.out_fd);
    if (line.rfind("listening on ", 0) != 0) return;
    endpoint = line.substr(13);
    port = std::stoi(endpoint.substr(endpoint.rfind(':') + 1));
  }
  ~TestServer() {
    ::kill(child.pid, SIGKILL);
    proc::wait_for(child.pid, std::chrono::seconds(5));
  }
  /// The server's peak memory from a Pong over a fresh connection; 0 when unanswered.
  size_t peak_rss() const {
    const std::optional<std::string> reply = ping_over_a_fresh_connection(endpoint, 1);
    Envelope r;
    if (!reply || !r.ParseFromString(*reply) || !r.has_pong()) return 0;
    return r.pong().peak_rss_bytes();
  }
  proc::Child child;
  std::string endpoint;
  int port = -1;
};

/// 200 idle TCP connections against `server` (of 128 descriptors), then whether a Ping is
/// answered within 2 s, before libzmq's handshake timeout (5 s) could free descriptors.
bool ping_during_idle_flood(const TestServer& server, std::vector<int>& flood) {
  for (int i = 0; i < 200; ++i)
    if (const int fd = idle_connection(server.port); fd >= 0) flood.push_back(fd);
  EXPECT_GT(flood.size(), 128u);  // more than the server has descriptors
  // Time for the flood to reach the server: the kernel's accept queue holds about 100 and
  // retries the other connections' SYN after 1 s. Without the bound libzmq has run out of
  // descriptors by now and spins on its listening socket.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  return pings(server.endpoint, 2000);
}

/// Descriptors the process `pid` holds.
size_t descriptors_of(pid_t pid) {
  const std::filesystem::path fds = "/proc/" + std::to_string(pid) + "/fd";
  return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(fds), {}));
}

/// One connection sends a multipart message of 128 frames of 1 MiB, each under the frame cap
/// (3 MiB at --max-message-mb 1), whole 128 MiB that libzmq holds until its last frame is in.
/// Returns the bytes it got out before the server closed the connection.
size_t send_huge_multipart(const TestServer& server) {
  RawZmtpPeer peer(server.port);
  for (int i = 0; i < 128; ++i)
    if (!peer.frame_header(1u << 20, true) || !peer.data(1u << 20)) break;
  if (peer.frame_header(1, false)) (void)peer.data(1);
  return peer.sent();
}

/// 16 connections each stall inside a 2.5 MiB frame (under both the frame cap and the bound
/// per connection; 40 MiB in all against the server's total bound of 12.25 MiB). Returns how
/// many are still open after the guard has had time to act.
size_t open_after_stalled_frames(const TestServer& server) {
  std::vector<std::unique_ptr<RawZmtpPeer>> peers;
  for (int i = 0; i < 16; ++i) {
    peers.push_back(std::make_unique<RawZmtpPeer>(server.port));
    (void)(peers.back()->frame_header(5u << 19, false) && peers.back()->data((5u << 19) - 1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  return static_cast<size_t>(std::count_if(peers.begin(), peers.end(), [](auto& p) { return !p->closed_by_server(); }));
}

class ServerFixture : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    child_ = proc::spawn(
        {proc::bin(GetParam()), "--bind", "tcp://127.0.0.1:*", "--max-message-mb", "1", "--log-level", "error"}, true);
    ASSERT_GT(child_.pid, 0);
    const std::string line = proc::read_line(child_.out_fd);
    ASSERT_EQ(line.rfind("listening on ", 0), 0u) << line;
    endpoint_ = line.substr(13);
    sock_ = zmq::socket_t(ctx_, zmq::socket_type::dealer);
    sock_.set(zmq::sockopt::linger, 0);
    sock_.set(zmq::sockopt::rcvtimeo, 5000);
    sock_.connect(endpoint_);
  }
  void TearDown() override {
    if (child_.pid > 0) {
      ::kill(child_.pid, SIGKILL);
      proc::wait_for(child_.pid, std::chrono::seconds(5));
    }
  }
  Envelope exchange_frames(const std::vector<std::string>& frames) {
    for (size_t i = 0; i < frames.size(); ++i)
      sock_.send(zmq::buffer(frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    zmq::message_t m;
    EXPECT_TRUE(sock_.recv(m, zmq::recv_flags::none).has_value()) << "no reply";
    EXPECT_FALSE(sock_.get(zmq::sockopt::rcvmore)) << "reply must be one frame";
    Envelope e;
    EXPECT_TRUE(e.ParseFromArray(m.data(), static_cast<int>(m.size())));
    return e;
  }
  Envelope exchange(const Envelope& e) { return exchange_frames({e.SerializeAsString()}); }
  void expect_alive() {
    Envelope p = protocol::make_request("", 999);
    p.mutable_ping();
    const Envelope r = exchange(p);
    ASSERT_TRUE(r.has_pong()) << protocol::body_name(r);
    EXPECT_EQ(r.pong().server(), GetParam());
  }
  Envelope setup() {
    const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
    Envelope e = protocol::make_request("sess", 1);
    if (GetParam() == "capsim-fluid") {
      *e.mutable_fluid_setup()->mutable_mesh() = protocol::to_wire(m);
      e.mutable_fluid_setup()->set_model(capsim::v1::FREE_FLOW);
    } else {
      *e.mutable_shell_setup()->mutable_mesh() = protocol::to_wire(m);
      e.mutable_shell_setup()->mutable_wall()->set_capillary(1.0);
      e.mutable_shell_setup()->set_physics(capsim::v1::SPRINGS);
    }
    return e;
  }
  Envelope evaluate(const std::string& sid, int n_nodes) {
    Envelope e = protocol::make_request(sid, 2);
    const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
    geo::Points X = m.X.topRows(n_nodes);
    if (GetParam() == "capsim-fluid") {
      protocol::set_points(e.mutable_fluid_evaluate()->mutable_positions(), X);
      protocol::set_points(e.mutable_fluid_evaluate()->mutable_loads(), geo::Points::Zero(n_nodes, 3));
    } else {
      protocol::set_points(e.mutable_shell_evaluate()->mutable_positions(), X);
    }
    return e;
  }
  Error::Code error_code(const Envelope& r) { return r.has_error() ? r.error().code() : static_cast<Error::Code>(-1); }

  zmq::context_t ctx_{1};
  zmq::socket_t sock_;
  proc::Child child_;
  std::string endpoint_;
};

}  // namespace

TEST_P(ServerFixture, EveryBadRequestGetsATypedErrorAndTheServerServesOn) {
  expect_alive();
  EXPECT_EQ(error_code(exchange_frames({std::string("\x01\x02garbage\xff", 11)})), Error::BAD_MESSAGE);
  expect_alive();
  Envelope ping = protocol::make_request("", 5);
  ping.mutable_ping();
  EXPECT_EQ(error_code(exchange_frames({"", ping.SerializeAsString()})), Error::BAD_MESSAGE);  // REQ-style delimiter
  expect_alive();
  Envelope v2 = ping;
  v2.set_protocol_version(2);
  const Envelope rv = exchange(v2);
  EXPECT_EQ(error_code(rv), Error::VERSION_MISMATCH);
  EXPECT_EQ(rv.request_id(), 5u);
  expect_alive();
  EXPECT_EQ(error_code(exchange_frames({std::string(2 << 20, 'x')})), Error::BAD_MESSAGE);  // > 1 MiB
  expect_alive();
  EXPECT_EQ(error_code(exchange(evaluate("sess", 42))), Error::NO_SESSION);  // before setup
  expect_alive();
  ASSERT_TRUE(exchange(setup()).has_ack());
  EXPECT_EQ(error_code(exchange(evaluate("other", 42))), Error::NO_SESSION);
  EXPECT_EQ(error_code(exchange(evaluate("sess", 41))), Error::BAD_ARGUMENT);  // wrong length
  Envelope nan = evaluate("sess", 42);
  if (nan.has_fluid_evaluate())
    nan.mutable_fluid_evaluate()->set_positions(7, NAN);
  else
    nan.mutable_shell_evaluate()->set_positions(7, NAN);
  EXPECT_EQ(error_code(exchange(nan)), Error::BAD_ARGUMENT);
  Envelope bad_index = setup();
  auto* tri = bad_index.has_fluid_setup() ? bad_index.mutable_fluid_setup()->mutable_mesh()->mutable_triangles()
                                          : bad_index.mutable_shell_setup()->mutable_mesh()->mutable_triangles();
  tri->Set(4, 1000);
  EXPECT_EQ(error_code(exchange(bad_index)), Error::BAD_ARGUMENT);
  expect_alive();
  // The good session still works after all that.
  const Envelope ok = exchange(evaluate("sess", 42));
  EXPECT_FALSE(ok.has_error()) << ok.error().message();
  Envelope bye = protocol::make_request("", 9);
  bye.mutable_shutdown();
  EXPECT_TRUE(exchange(bye).has_ack());
  EXPECT_EQ(proc::wait_for(child_.pid, std::chrono::seconds(5)), 0);
  child_.pid = -1;
}

TEST_P(ServerFixture, RefusesNonLoopbackBindUnlessAllowed) {
  const proc::Child c = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://0.0.0.0:0"});
  EXPECT_EQ(proc::wait_for(c.pid, std::chrono::seconds(10)), 2);
  // Every address of the endpoint counts: libzmq listens on the one after ';'.
  const proc::Child s = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://127.0.0.1:0;0.0.0.0:0"});
  EXPECT_EQ(proc::wait_for(s.pid, std::chrono::seconds(10)), 2);
  // --allow-remote alone is not enough: CURVE, or --insecure said out loud.
  const proc::Child a = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://0.0.0.0:0", "--allow-remote"});
  EXPECT_EQ(proc::wait_for(a.pid, std::chrono::seconds(10)), 2);
  const proc::Child i = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://127.0.0.1:0", "--insecure"});
  EXPECT_EQ(proc::wait_for(i.pid, std::chrono::seconds(10)), 2);
  proc::Child ok =
      proc::spawn({proc::bin(GetParam()), "--bind", "tcp://0.0.0.0:0", "--allow-remote", "--insecure"}, true);
  EXPECT_EQ(proc::read_line(ok.out_fd).rfind("listening on tcp://0.0.0.0:", 0), 0u);
  ::kill(ok.pid, SIGTERM);
  EXPECT_EQ(proc::wait_for(ok.pid, std::chrono::seconds(10)), 0);
}

// A frame above the hard cap (2 x --max-message-mb + 1 MiB) drops the connection before it is
// buffered: no reply, and the server's peak memory stays far below the frame's 64 MiB. Frames
// between the limit and the cap still get BAD_MESSAGE (the test above).
TEST_P(ServerFixture, FrameAboveTheHardCapIsDroppedUnbuffered) {
  expect_alive();
  sock_.set(zmq::sockopt::rcvtimeo, 2000);
  sock_.send(zmq::buffer(std::string(64u << 20, 'x')), zmq::send_flags::none);
  zmq::message_t m;
  EXPECT_FALSE(sock_.recv(m, zmq::recv_flags::none).has_value()) << "a 64 MiB frame was answered: it was buffered";
  const std::optional<std::string> reply = ping_over_a_fresh_connection(endpoint_, 7);
  ASSERT_TRUE(reply.has_value()) << "server stopped serving";
  Envelope pong;
  ASSERT_TRUE(pong.ParseFromString(*reply));
  ASSERT_TRUE(pong.has_pong());
  EXPECT_LT(pong.pong().peak_rss_bytes(), 48u << 20) << "peak memory of the server";
}

// --ready-fd: the line comes after the bind (the socket file exists when it arrives), so a
// client that connects on reading it never talks to anything else.
TEST_P(ServerFixture, ReportsItsEndpointOnTheReadyDescriptorOnceBound) {
  const std::string dir = proc::temp_dir("ready-" + GetParam());
  const std::string path = dir + "/s.sock";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 3);
    ::close(fds[0]);
    ::close(fds[1]);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, STDOUT_FILENO);
    ::execl(proc::bin(GetParam()).c_str(), GetParam().c_str(), "--bind", ("ipc://" + path).c_str(), "--ready-fd", "3",
            "--log-level", "error", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  const std::string line = proc::read_line(fds[0]);
  struct stat st {};
  const bool bound = ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode);
  char extra;
  EXPECT_EQ(::read(fds[0], &extra, 1), 0) << "the server keeps the ready descriptor open";
  ::close(fds[0]);
  EXPECT_EQ(line, "listening on ipc://" + path);
  EXPECT_TRUE(bound) << "reported before the socket existed";
  ::kill(pid, SIGTERM);
  EXPECT_EQ(proc::wait_for(pid, std::chrono::seconds(10)), 0);
  std::filesystem::remove_all(dir);
}

// CURVE through the real executable: keys from files, the allow-list enforced, a secret key
// file that others may read refused.
TEST_P(ServerFixture, CurveServerServesOnlyListedKeys) {
  const std::string dir = proc::temp_dir("curve-" + GetParam());
  const protocol::KeyPair server = protocol::generate_keypair(), client = protocol::generate_keypair();
  protocol::write_keypair(dir + "/server", server);
  std::ofstream(dir + "/allow") << client.public_key << "\n";
  std::filesystem::permissions(dir + "/server.secret", std::filesystem::perms(0640));
  const proc::Child loose = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://127.0.0.1:*", "--curve-secret",
                                         dir + "/server.secret", "--curve-allow", dir + "/allow"});
  EXPECT_EQ(proc::wait_for(loose.pid, std::chrono::seconds(10)), 2) << "used a secret key readable by its group";
  std::filesystem::permissions(dir + "/server.secret", std::filesystem::perms(0600));
  proc::Child c = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://127.0.0.1:*", "--curve-secret",
                               dir + "/server.secret", "--curve-allow", dir + "/allow", "--log-level", "error"},
                              true);
  const std::string line = proc::read_line(c.out_fd);
  ASSERT_EQ(line.rfind("listening on ", 0), 0u) << line;
  const std::string ep = line.substr(13);
  auto ask = [&](const std::string& secret) {
    zmq::socket_t s(ctx_, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::rcvtimeo, 1500);
    if (!secret.empty()) {
      s.set(zmq::sockopt::curve_serverkey, server.public_key);
      s.set(zmq::sockopt::curve_publickey, protocol::public_key_of(secret));
      s.set(zmq::sockopt::curve_secretkey, secret);
    }
    s.connect(ep);
    Envelope p = protocol::make_request("", 1);
    p.mutable_ping();
    s.send(zmq::buffer(p.SerializeAsString()), zmq::send_flags::none);
    zmq::message_t m;
    return s.recv(m, zmq::recv_flags::none).has_value();
  };
  EXPECT_FALSE(ask("")) << "anonymous client served";
  EXPECT_FALSE(ask(protocol::generate_keypair().secret_key)) << "unknown key served";
  EXPECT_TRUE(ask(client.secret_key)) << "authorised key refused";
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(proc::wait_for(c.pid, std::chrono::seconds(10)), 0);
  std::filesystem::remove_all(dir);
}

// The audit: 200 idle TCP connections against a server of 128 descriptors left an authorised
// Ping unanswered (libzmq spun on EMFILE) for the 30 s of libzmq's default handshake timeout.
// With the connection bound (the oldest idle connection closed past it) the Ping is answered
// during the flood, and again while the flood keeps reconnecting.
TEST_P(ServerFixture, AClientIsServedDuringAFloodOfIdleConnections) {
  TestServer server(GetParam(), true, 128);
  ASSERT_GT(server.port, 0);
  std::vector<int> flood;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(ping_during_idle_flood(server, flood)) << "the authorised Ping went unanswered during the flood";
  for (int round = 0; round < 2; ++round) {  // the flood reconnects what was closed
    for (int& fd : flood) {
      char b;
      if (::recv(fd, &b, 1, MSG_DONTWAIT) == 0) ::close(fd), fd = idle_connection(server.port);
    }
    EXPECT_TRUE(pings(server.endpoint, 3000)) << "round " << round;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  for (const int fd : flood)
    if (fd >= 0) ::close(fd);
}

// The same flood against the same server without its connection guard: the Ping goes
// unanswered, so the test above fails without the guard (and guards it).
TEST_P(ServerFixture, WithoutTheGuardTheFloodSilencesTheServer) {
  TestServer server(GetParam(), false, 128);
  ASSERT_GT(server.port, 0);
  std::vector<int> flood;
  EXPECT_FALSE(ping_during_idle_flood(server, flood)) << "served without the guard: the flood test proves nothing";
  EXPECT_GE(descriptors_of(server.child.pid), 126u) << "the flood did not use up the server's descriptors";
  for (const int fd : flood)
    if (fd >= 0) ::close(fd);
}

// The audit: 512 frames of 1 MiB in one message at --max-message-mb 1 grew a server to 521 MB
// (libzmq caps each frame, not the message), and 40 stalled 8 MiB frames held 330 MB. The guard
// closes a connection past 3.06 MiB in flight beyond its last delivered message, and the
// largest while all of them hold more than 12.25 MiB: the server stays small and serves on.
TEST_P(ServerFixture, AWholeMessageAndTheBytesInFlightAreBounded) {
  TestServer server(GetParam(), true);
  ASSERT_GT(server.port, 0);
  EXPECT_LT(send_huge_multipart(server), 64u << 20) << "the connection was not closed";
  const size_t open = open_after_stalled_frames(server);
  EXPECT_GE(open, 1u) << "closed more than the total bound asks";
  EXPECT_LE(open, 4u) << "4 stalled frames of 2.5 MiB fit 12.25 MiB, a fifth does not";
  const size_t peak = server.peak_rss();
  EXPECT_GT(peak, 0u) << "the server stopped serving";
  // Under AddressSanitizer freed frames sit in its quarantine and count as peak memory; the
  // connections closed above are the bound there.
  if (!kAddressSanitizer) {
    EXPECT_LT(peak, 64u << 20) << "peak memory of the server";
  }
}

// The same two floods without the guard: the message is taken in whole, every stalled frame
// stays, and the server's memory grows with them; the test above fails without the guard.
TEST_P(ServerFixture, WithoutTheGuardTheBytesInFlightAreUnbounded) {
  TestServer server(GetParam(), false);
  ASSERT_GT(server.port, 0);
  EXPECT_GT(send_huge_multipart(server), 128u << 20);
  EXPECT_EQ(open_after_stalled_frames(server), 16u);
  EXPECT_GT(server.peak_rss(), 128u << 20);
}

// Endpoints as docs/remote.md spells them: a port above 65535 is refused (it wrapped: 99999
// listened on 34463); tcp://localhost:N and tcp://[::1]:N are loopback and served; an ipc path
// that exists and is not a socket is refused and left in place (libzmq unlinked it).
TEST_P(ServerFixture, EndpointsAreServedAsTheDocsSpellThem) {
  for (const char* ep : {"tcp://127.0.0.1:99999", "tcp://127.0.0.1:65536", "tcp://127.0.0.1:0000065536"}) {
    const proc::Child c = proc::spawn({proc::bin(GetParam()), "--bind", ep});
    EXPECT_EQ(proc::wait_for(c.pid, std::chrono::seconds(10)), 2) << ep;
  }
  const std::string dir = proc::temp_dir("ipc-file-" + GetParam()), file = dir + "/precious";
  std::ofstream(file) << "precious\n";
  const proc::Child f = proc::spawn({proc::bin(GetParam()), "--bind", "ipc://" + file});
  EXPECT_EQ(proc::wait_for(f.pid, std::chrono::seconds(10)), 2);
  EXPECT_EQ(proc::slurp(file), "precious\n");
  std::vector<std::pair<std::string, bool>> loopbacks = {{"localhost", false}};
  if (std::ifstream("/proc/net/if_inet6").peek() != EOF) loopbacks.emplace_back("[::1]", true);
  for (const auto& [host, v6] : loopbacks) {
    const int port = 20000 + (::getpid() % 20000);
    const std::string ep = "tcp://" + host + ":" + std::to_string(port);
    proc::Child c = proc::spawn({proc::bin(GetParam()), "--bind", ep, "--log-level", "error"}, true);
    const std::string line = proc::read_line(c.out_fd);
    EXPECT_EQ(line.rfind("listening on ", 0), 0u) << ep << ": " << line;
    EXPECT_TRUE(pings(ep, 5000, v6)) << ep;
    ::kill(c.pid, SIGTERM);
    EXPECT_EQ(proc::wait_for(c.pid, std::chrono::seconds(10)), 0) << ep;
  }
}

INSTANTIATE_TEST_SUITE_P(Servers, ServerFixture, ::testing::Values("capsim-fluid", "capsim-shell"));
