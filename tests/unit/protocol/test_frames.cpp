// Verify the copy-free framing of the transport: the frame to_frame() builds holds
// exactly the bytes of SerializeAsString() (the wire format outside clients rely on), the
// server answers a frame it parses in place with exactly those bytes, and freed message
// memory stays with the process (no page faults when the next message reuses it).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <thread>

#include "protocol/transport.hpp"
#include "protocol/zmq_transport.hpp"  // to_frame

using namespace capsim::protocol;

namespace {

Envelope evaluate_request(int nodes) {
  Envelope e = make_request("session-å", 77);
  auto* ev = e.mutable_fluid_evaluate();
  ev->set_time(0.125);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 3 * nodes; ++i) ev->add_positions(u(rng));
  for (int i = 0; i < 3 * nodes; ++i) ev->add_loads(u(rng) * 1e-300);
  if (nodes > 0) {
    ev->set_loads(0, -0.0);
    ev->set_loads(1, std::numeric_limits<double>::denorm_min());
  }
  return e;
}

std::string bytes_of(const zmq::message_t& m) { return std::string(static_cast<const char*>(m.data()), m.size()); }

// Echo the positions as velocities, with a string field and an integer.
Envelope echo_positions(const Envelope& r) {
  Envelope out = reply_to(r);
  auto* res = out.mutable_fluid_result();
  *res->mutable_velocities() = r.fluid_evaluate().positions();
  res->set_iterations(3);
  res->set_compute_seconds(1.5);
  return out;
}

[[maybe_unused]] long minor_faults() {  // unused under AddressSanitizer (below)
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

}  // namespace

TEST(Frames, ToFrameHoldsTheBytesOfSerializeAsString) {
  for (int nodes : {0, 1, 642, 2562}) {
    const Envelope e = evaluate_request(nodes);
    EXPECT_EQ(bytes_of(to_frame(e)), e.SerializeAsString()) << nodes << " nodes";
  }
  Envelope pong = make_request("s", 1);
  pong.mutable_pong()->set_server("capsim-fluid");
  pong.mutable_pong()->add_capabilities("gmres");
  pong.mutable_pong()->set_peak_rss_bytes(123456789);
  EXPECT_EQ(bytes_of(to_frame(pong)), pong.SerializeAsString());
  EXPECT_EQ(to_frame(Envelope()).size(), 0u);
}

TEST(Frames, ViewsAndStringsGetTheSameAnswer) {
  const std::string request = evaluate_request(642).SerializeAsString();
  const ServerOptions o;
  bool s1 = true, s2 = true;
  const Envelope a = answer_frames({request}, echo_positions, o, {}, &s1);
  const Envelope b = answer_frame_views({std::string_view(request)}, echo_positions, o, {}, &s2);
  EXPECT_FALSE(s1);
  EXPECT_FALSE(s2);
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  ASSERT_TRUE(b.has_fluid_result());
  EXPECT_EQ(b.fluid_result().velocities_size(), 3 * 642);
  // Framing errors on views as on strings.
  const Envelope two =
      answer_frame_views({std::string_view(request), std::string_view(request)}, echo_positions, o, {}, &s2);
  ASSERT_TRUE(two.has_error());
  EXPECT_EQ(two.error().code(), capsim::v1::Error::BAD_MESSAGE);
}

TEST(Frames, ServerRepliesWithTheCanonicalBytes) {
  ServerOptions o;
  o.endpoint = "tcp://127.0.0.1:*";
  Server server(o);
  const std::string ep = server.bound_endpoint();
  std::thread t([&] { server.serve(echo_positions, {}); });
  zmq::context_t raw(1);
  zmq::socket_t dealer(raw, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.set(zmq::sockopt::rcvtimeo, 5000);
  dealer.connect(ep);
  const Envelope request = evaluate_request(2562);
  dealer.send(zmq::buffer(request.SerializeAsString()), zmq::send_flags::none);
  zmq::message_t reply;
  ASSERT_TRUE(dealer.recv(reply, zmq::recv_flags::none));
  Envelope expected = echo_positions(request);
  expected.set_protocol_version(kProtocolVersion);
  EXPECT_EQ(bytes_of(reply), expected.SerializeAsString());
  // Bit-exact values through the Client as well (in-place parse, -0 and denormals kept).
  ClientOptions co;
  co.timeout = std::chrono::milliseconds(5000);
  co.retries = 1;
  Context ctx;
  Client client(ctx, ep, co);
  const ClientReply r = client.request(request);
  ASSERT_EQ(r.status, ClientStatus::kOk);
  ASSERT_EQ(r.envelope.fluid_result().velocities_size(), request.fluid_evaluate().positions_size());
  EXPECT_EQ(std::memcmp(r.envelope.fluid_result().velocities().data(), request.fluid_evaluate().positions().data(),
                        sizeof(double) * request.fluid_evaluate().positions_size()),
            0);
  Envelope bye = make_request("s", 0);
  bye.mutable_shutdown();
  EXPECT_EQ(client.request(bye).status, ClientStatus::kOk);
  t.join();
}

// glibc's allocator only: under AddressSanitizer malloc is the sanitizer's (freed blocks sit in
// its quarantine), which GCC announces with __SANITIZE_ADDRESS__ and clang 14 only through
// __has_feature(address_sanitizer).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CAPSIM_TEST_ASAN 1
#endif
#endif
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(CAPSIM_TEST_ASAN)
TEST(Frames, FreedMessageMemoryIsReusedWithoutPageFaults) {
  if (std::getenv("MALLOC_TRIM_THRESHOLD_") || std::getenv("MALLOC_MMAP_THRESHOLD_"))
    GTEST_SKIP() << "allocator thresholds chosen by the environment";
  keep_heap_between_messages();
  // An 8 MB message body: glibc's defaults would mmap it and unmap it on free, so touching a
  // second one faults in all 2048 pages again.
  constexpr size_t kBytes = 8u << 20;
  auto touch = [] {
    char* p = static_cast<char*>(std::malloc(kBytes));
    for (size_t i = 0; i < kBytes; i += 4096) p[i] = static_cast<char>(i);
    volatile char sink = p[kBytes / 2];
    (void)sink;
    std::free(p);
  };
  touch();
  const long before = minor_faults();
  touch();
  EXPECT_LT(minor_faults() - before, 64) << "the freed block went back to the kernel";
}
#endif
