// Verify that the real server executables, reached over TCP, refuse hostile requests at once
// and stay responsive: the GMRES request that used to wedge capsim-fluid (tolerance
// 1e-300, max_iterations 2^31 − 1) is BAD_ARGUMENT and a Ping right after is answered; an
// iteration past --deadline-s is DEADLINE_EXCEEDED and the next request is served; a 257-byte
// session id and an unknown enum value are BAD_ARGUMENT.
#include <gtest/gtest.h>

#include <chrono>
#include <zmq.hpp>

#include "geometry/icosphere.hpp"
#include "process_helpers.hpp"
#include "protocol/convert.hpp"
#include "protocol/envelope.hpp"

using namespace capsim;
using capsim::v1::Error;
using protocol::Envelope;

namespace {

class Server {
 public:
  explicit Server(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {proc::bin(args[0]), "--bind", "tcp://127.0.0.1:*", "--log-level", "error",
                                     "--threads",        "1"};
    argv.insert(argv.end(), args.begin() + 1, args.end());
    child_ = proc::spawn(argv, true);
    const std::string line = proc::read_line(child_.out_fd);
    EXPECT_EQ(line.rfind("listening on ", 0), 0u) << line;
    sock_ = zmq::socket_t(ctx_, zmq::socket_type::dealer);
    sock_.set(zmq::sockopt::linger, 0);
    sock_.set(zmq::sockopt::rcvtimeo, 5000);  // "at once": a refused request is answered well within this
    sock_.connect(line.substr(13));
  }
  ~Server() {
    ::kill(child_.pid, SIGKILL);
    proc::wait_for(child_.pid, std::chrono::seconds(5));
  }
  Envelope exchange(const Envelope& e) {
    const std::string bytes = e.SerializeAsString();
    sock_.send(zmq::buffer(bytes), zmq::send_flags::none);
    zmq::message_t m;
    Envelope r;
    if (!sock_.recv(m, zmq::recv_flags::none)) {
      ADD_FAILURE() << "no reply within 5 s to '" << protocol::body_name(e) << "'";
      return r;
    }
    EXPECT_TRUE(r.ParseFromArray(m.data(), static_cast<int>(m.size())));
    return r;
  }
  bool answers_ping() {
    Envelope p = protocol::make_request("", 99);
    p.mutable_ping();
    return exchange(p).has_pong();
  }

 private:
  proc::Child child_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
};

const geo::Mesh& mesh() {
  static const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  return m;
}

Envelope bim_setup(const std::string& sid, double lambda, double tolerance, uint32_t max_iterations) {
  Envelope e = protocol::make_request(sid, 1);
  auto* s = e.mutable_fluid_setup();
  *s->mutable_mesh() = protocol::to_wire(mesh());
  s->mutable_flow()->set_viscosity_ratio(lambda);
  s->mutable_options()->set_method(capsim::v1::FluidOptions::GMRES);
  s->mutable_options()->set_tolerance(tolerance);
  s->mutable_options()->set_max_iterations(max_iterations);
  return e;
}

Envelope fluid_eval(const std::string& sid) {
  Envelope e = protocol::make_request(sid, 2);
  protocol::set_points(e.mutable_fluid_evaluate()->mutable_positions(), mesh().X);
  protocol::set_points(e.mutable_fluid_evaluate()->mutable_loads(), 0.1 * mesh().X);
  return e;
}

}  // namespace

TEST(HostileRequestsOverTcp, TheWedgingGmresRequestIsRefusedAtOnceAndPingIsAnswered) {
  Server fluid({"capsim-fluid"});
  const auto t0 = std::chrono::steady_clock::now();
  const Envelope r = fluid.exchange(bim_setup("g", 5.0, 1e-300, 2147483647u));
  ASSERT_TRUE(r.has_error()) << protocol::body_name(r);
  EXPECT_EQ(r.error().code(), Error::BAD_ARGUMENT) << r.error().message();
  EXPECT_TRUE(fluid.answers_ping());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  // Nothing was cached under "g".
  const Envelope ev = fluid.exchange(fluid_eval("g"));
  EXPECT_EQ(ev.error().code(), Error::NO_SESSION) << ev.error().message();
  // A 257-byte session id is refused the same way.
  const Envelope long_id = fluid.exchange(bim_setup(std::string(257, 's'), 1.0, 0, 0));
  EXPECT_EQ(long_id.error().code(), Error::BAD_ARGUMENT) << long_id.error().message();
  EXPECT_TRUE(fluid.answers_ping());
}

TEST(HostileRequestsOverTcp, AnIterationPastTheDeadlineIsDeadlineExceededAndTheNextRequestIsServed) {
  Server fluid({"capsim-fluid", "--deadline-s", "1e-6"});
  ASSERT_TRUE(fluid.exchange(bim_setup("l5", 5.0, 0, 0)).has_ack());
  const Envelope r = fluid.exchange(fluid_eval("l5"));
  ASSERT_TRUE(r.has_error()) << protocol::body_name(r);
  EXPECT_EQ(r.error().code(), Error::DEADLINE_EXCEEDED) << r.error().message();
  EXPECT_TRUE(fluid.answers_ping());
  ASSERT_TRUE(fluid.exchange(bim_setup("l1", 1.0, 0, 0)).has_ack());  // λ = 1: no iteration
  EXPECT_TRUE(fluid.exchange(fluid_eval("l1")).has_fluid_result());
}

TEST(HostileRequestsOverTcp, TheShellServerRefusesAnUnknownLawAndStopsItsNewtonAtTheDeadline) {
  Server shell({"capsim-shell", "--deadline-s", "1e-6"});
  Envelope e = protocol::make_request("w", 1);
  auto* s = e.mutable_shell_setup();
  *s->mutable_mesh() = protocol::to_wire(mesh());
  s->mutable_wall()->set_capillary(0.5);
  s->mutable_wall()->set_law(static_cast<capsim::v1::WallSpec::Law>(42));
  const Envelope law = shell.exchange(e);
  EXPECT_EQ(law.error().code(), Error::BAD_ARGUMENT) << law.error().message();
  EXPECT_TRUE(shell.answers_ping());
  s->mutable_wall()->set_law(capsim::v1::WallSpec::NEO_HOOKEAN);
  s->mutable_wall()->set_model(capsim::v1::WallSpec::SHELL);
  s->mutable_wall()->set_thickness(0.05);
  s->mutable_wall()->set_poisson(0.4);
  ASSERT_TRUE(shell.exchange(e).has_ack());
  Envelope ev = protocol::make_request("w", 2);
  protocol::set_points(ev.mutable_shell_evaluate()->mutable_positions(), 1.02 * mesh().X);
  const Envelope r = shell.exchange(ev);
  EXPECT_EQ(r.error().code(), Error::DEADLINE_EXCEEDED) << r.error().message();
  EXPECT_TRUE(shell.answers_ping());
}
