// Verify that the real server executables, reached over TCP, answer every malformed request
// (garbage, several frames, wrong version, oversized frame, evaluate before setup, wrong
// lengths, NaN, bad indices) with a typed Error and keep serving.
#include <gtest/gtest.h>

#include <cmath>
#include <zmq.hpp>

#include "geometry/icosphere.hpp"
#include "process_helpers.hpp"
#include "protocol/convert.hpp"
#include "protocol/envelope.hpp"

using namespace capsim;
using capsim::v1::Error;
using protocol::Envelope;

namespace {

class ServerFixture : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    child_ = proc::spawn({proc::bin(GetParam()), "--bind", "tcp://127.0.0.1:*", "--max-message-mb", "1",
                             "--log-level", "error"},
                            true);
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
  if (nan.has_fluid_evaluate()) nan.mutable_fluid_evaluate()->set_positions(7, NAN);
  else nan.mutable_shell_evaluate()->set_positions(7, NAN);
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
}

INSTANTIATE_TEST_SUITE_P(Servers, ServerFixture, ::testing::Values("capsim-fluid", "capsim-shell"));
