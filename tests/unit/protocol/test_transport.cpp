// Verify that the server's frame handling turns every malformed request into a typed Error
// reply with the request's ids echoed, and answers Ping/Shutdown itself.
#include <gtest/gtest.h>

#include "protocol/transport.hpp"

using namespace capsim::protocol;
using capsim::v1::Error;

namespace {
Envelope echo_handler(const Envelope& r) {
  Envelope out = reply_to(r);
  out.mutable_ack();
  return out;
}
Envelope ask(const std::vector<std::string>& frames, const Handler& h = echo_handler, size_t max = 1 << 20) {
  ServerOptions o;
  o.max_message_bytes = max;
  o.name = "test-server";
  bool shutdown = false;
  return answer_frames(frames, h, o, {"cap-a"}, &shutdown);
}
std::string ping_bytes(unsigned version = kProtocolVersion) {
  Envelope e = make_request("s", 42);
  e.set_protocol_version(version);
  e.mutable_ping();
  return e.SerializeAsString();
}
}  // namespace

TEST(Transport, PingIsAnsweredWithPong) {
  const Envelope r = ask({ping_bytes()});
  ASSERT_TRUE(r.has_pong());
  EXPECT_EQ(r.pong().server(), "test-server");
  EXPECT_EQ(r.pong().protocol_version(), kProtocolVersion);
  EXPECT_EQ(r.request_id(), 42u);
  EXPECT_EQ(r.session_id(), "s");
  ASSERT_EQ(r.pong().capabilities_size(), 1);
}

TEST(Transport, GarbageBytesGiveBadMessage) {
  const Envelope r = ask({std::string("\xff\xff\xff\xff garbage", 13)});
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::BAD_MESSAGE);
}

TEST(Transport, EmptyFrameGivesBadMessage) {
  const Envelope r = ask({std::string()});
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::BAD_MESSAGE);
}

TEST(Transport, SeveralFramesGiveBadMessage) {
  const Envelope r = ask({std::string(), ping_bytes()});  // a REQ-style empty delimiter
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::BAD_MESSAGE);
  EXPECT_NE(r.error().message().find("frames"), std::string::npos);
}

TEST(Transport, WrongVersionGivesVersionMismatch) {
  const Envelope r = ask({ping_bytes(2)});
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::VERSION_MISMATCH);
  EXPECT_EQ(r.request_id(), 42u);
}

TEST(Transport, OversizedFrameGivesBadMessage) {
  const Envelope r = ask({std::string(4096, 'x')}, echo_handler, 1024);
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::BAD_MESSAGE);
  EXPECT_NE(r.error().message().find("exceeds"), std::string::npos);
}

TEST(Transport, MissingBodyGivesBadMessage) {
  Envelope e = make_request("s", 1);
  const Envelope r = ask({e.SerializeAsString()});
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::BAD_MESSAGE);
}

TEST(Transport, HandlerExceptionsBecomeTypedErrors) {
  Envelope e = make_request("s", 7);
  e.mutable_fluid_evaluate();
  const Envelope r1 = ask({e.SerializeAsString()}, [](const Envelope&) -> Envelope {
    throw RequestError(Error::NUMERICAL_FAILURE, "did not converge");
  });
  ASSERT_TRUE(r1.has_error());
  EXPECT_EQ(r1.error().code(), Error::NUMERICAL_FAILURE);
  EXPECT_EQ(r1.request_id(), 7u);
  const Envelope r2 =
      ask({e.SerializeAsString()}, [](const Envelope&) -> Envelope { throw std::runtime_error("boom"); });
  ASSERT_TRUE(r2.has_error());
  EXPECT_EQ(r2.error().code(), Error::INTERNAL);
}

TEST(Transport, ShutdownIsAcknowledged) {
  Envelope e = make_request("s", 3);
  e.mutable_shutdown();
  ServerOptions o;
  bool shutdown = false;
  const Envelope r = answer_frames({e.SerializeAsString()}, echo_handler, o, {}, &shutdown);
  EXPECT_TRUE(r.has_ack());
  EXPECT_TRUE(shutdown);
}

TEST(Transport, ShutdownFromAnUnauthorisedPeerIsRefusedAndServingGoesOn) {
  Envelope e = make_request("s", 3);
  e.mutable_shutdown();
  ServerOptions o;
  bool shutdown = true;
  const Envelope r = answer_frames({e.SerializeAsString()}, echo_handler, o, {}, &shutdown, false);
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), Error::UNAUTHORIZED);
  EXPECT_EQ(r.request_id(), 3u);
  EXPECT_FALSE(shutdown);
}

TEST(Transport, NonLoopbackBindNeedsExplicitPermission) {
  ServerOptions o;
  o.endpoint = "tcp://0.0.0.0:5555";
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.allow_remote = true;
  EXPECT_THROW(o.validate(), std::invalid_argument);  // neither CURVE nor --insecure
  o.insecure = true;
  EXPECT_NO_THROW(o.validate());
  o.insecure = false;
  o.endpoint = "tcp://127.0.0.1:*";
  o.allow_remote = false;
  EXPECT_NO_THROW(o.validate());
  o.endpoint = "ipc:///tmp/x.sock";
  EXPECT_NO_THROW(o.validate());
  o.endpoint = "udp://127.0.0.1:5";
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(Transport, ClientTimesOutAndReportsItApartFromErrors) {
  Context ctx;
  // Nobody listens here: the request must time out after every try, not hang.
  ClientOptions co;
  co.timeout = std::chrono::milliseconds(50);
  co.retries = 2;
  Client c(ctx, "tcp://127.0.0.1:1", co);
  Envelope e = make_request("s", 0);
  e.mutable_ping();
  const ClientReply r = c.request(e);
  EXPECT_EQ(r.status, ClientStatus::kTimeout);
  EXPECT_EQ(r.tries, 2);
}

TEST(Transport, ClientAndServerTalkOverInproc) {
  ServerOptions o;
  o.endpoint = "tcp://127.0.0.1:*";
  o.name = "inproc-test";
  Server server(o);
  const std::string ep = server.bound_endpoint();
  std::thread t([&] { server.serve(echo_handler, {}); });
  Context ctx;
  ClientOptions co;
  co.timeout = std::chrono::milliseconds(2000);
  co.retries = 1;
  Client c(ctx, ep, co);
  Envelope e = make_request("abc", 0);
  e.mutable_fluid_setup();
  const ClientReply r = c.request(e);
  ASSERT_EQ(r.status, ClientStatus::kOk);
  EXPECT_TRUE(r.envelope.has_ack());
  EXPECT_EQ(r.envelope.session_id(), "abc");
  Envelope bye = make_request("abc", 0);
  bye.mutable_shutdown();
  EXPECT_EQ(c.request(bye).status, ClientStatus::kOk);
  t.join();
}
