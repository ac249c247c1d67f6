// Verify that the fluid and wall services answer setup/evaluate as the contract says
// (stub physics exact, sessions required, every bad request a typed RequestError) without any
// socket between them and the caller.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "fluid_solver/service.hpp"
#include "protocol/convert.hpp"
#include "shell_solver/service.hpp"
#include "tests/support/request_error_code.hpp"
#include "tests/support/service_requests.hpp"

using namespace capsim;
using capsim::v1::Error;
using protocol::Envelope;

using testing_support::code_of;
using testing_support::fluid_eval;
using testing_support::fluid_setup;
using testing_support::mesh;
using testing_support::wall_eval;
using testing_support::wall_setup;

TEST(FluidService, FreeFlowReturnsTheBackgroundFlow) {
  fluid::FluidService svc;
  EXPECT_TRUE(svc.handle(fluid_setup("a", capsim::v1::FlowSpec::SHEAR)).has_ack());
  const Envelope r = svc.handle(fluid_eval("a", mesh().X));
  const geo::Points V = protocol::get_points(r.fluid_result().velocities(), mesh().num_nodes(), "v");
  for (int i = 0; i < mesh().num_nodes(); ++i) {
    EXPECT_DOUBLE_EQ(V(i, 0), mesh().X(i, 1));
    EXPECT_EQ(V(i, 1), 0.0);
  }
}

TEST(FluidService, EvaluateNeedsASession) {
  fluid::FluidService svc;
  EXPECT_EQ(code_of([&] { svc.handle(fluid_eval("nobody", mesh().X)); }), Error::NO_SESSION);
  svc.handle(fluid_setup("a", capsim::v1::FlowSpec::SHEAR));
  EXPECT_EQ(code_of([&] { svc.handle(fluid_eval("b", mesh().X)); }), Error::NO_SESSION);
}

TEST(FluidService, BadArraysAreRejected) {
  fluid::FluidService svc;
  svc.handle(fluid_setup("a", capsim::v1::FlowSpec::SHEAR));
  Envelope short_pos = fluid_eval("a", mesh().X);
  short_pos.mutable_fluid_evaluate()->mutable_positions()->RemoveLast();
  EXPECT_EQ(code_of([&] { svc.handle(short_pos); }), Error::BAD_ARGUMENT);
  Envelope nan_load = fluid_eval("a", mesh().X);
  nan_load.mutable_fluid_evaluate()->set_loads(10, NAN);
  EXPECT_EQ(code_of([&] { svc.handle(nan_load); }), Error::BAD_ARGUMENT);
  geo::Points collapsed = mesh().X;
  collapsed.row(mesh().T(3, 2)) = collapsed.row(mesh().T(3, 0));
  EXPECT_EQ(code_of([&] { svc.handle(fluid_eval("a", collapsed)); }), Error::BAD_ARGUMENT);
  Envelope bad_lambda = fluid_setup("c", capsim::v1::FlowSpec::SHEAR);
  bad_lambda.mutable_fluid_setup()->mutable_flow()->set_viscosity_ratio(-1);
  EXPECT_EQ(code_of([&] { svc.handle(bad_lambda); }), Error::BAD_ARGUMENT);
  Envelope wrong_kind = protocol::make_request("a", 3);
  wrong_kind.mutable_shell_setup();
  EXPECT_EQ(code_of([&] { svc.handle(wrong_kind); }), Error::BAD_MESSAGE);
}

TEST(WallService, SpringsGiveNoLoadAtRestAndUnderRigidMotion) {
  wall::WallService svc;
  svc.handle(wall_setup("w", capsim::v1::SPRINGS));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const geo::Points moved = (mesh().X * R.transpose()).rowwise() + Eigen::RowVector3d(0.3, -1, 2);
  for (const geo::Points* X : {&mesh().X, &moved}) {
    const Envelope r = svc.handle(wall_eval("w", *X));
    const geo::Points q = protocol::get_points(r.shell_result().loads(), mesh().num_nodes(), "q");
    EXPECT_LT(q.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(r.shell_result().energy(), 1e-24);
  }
}

TEST(WallService, SpringsPullAStretchedWallInwardAndStateTravels) {
  wall::WallService svc;
  svc.handle(wall_setup("w", capsim::v1::SPRINGS));
  const geo::Points X = 1.1 * mesh().X;
  const Envelope r = svc.handle(wall_eval("w", X, {1.0, 2.0, 3.0}));
  const geo::Points q = protocol::get_points(r.shell_result().loads(), mesh().num_nodes(), "q");
  // Stretched springs pull nodes inward; the fluid load balancing them points outward: q·x > 0.
  for (int i = 0; i < mesh().num_nodes(); ++i) EXPECT_GT(q.row(i).dot(X.row(i)), 0.0);
  EXPECT_GT(r.shell_result().energy(), 0.0);
  EXPECT_GT(r.shell_result().tension_min(), 0.0);
  ASSERT_EQ(r.shell_result().state_size(), 3);
  EXPECT_EQ(r.shell_result().state(2), 3.0);
}

TEST(WallService, BadRequestsAreRejected) {
  wall::WallService svc;
  EXPECT_EQ(code_of([&] { svc.handle(wall_eval("none", mesh().X)); }), Error::NO_SESSION);
  Envelope bad_ca = wall_setup("w", capsim::v1::SPRINGS);
  bad_ca.mutable_shell_setup()->mutable_wall()->set_capillary(0.0);
  EXPECT_EQ(code_of([&] { svc.handle(bad_ca); }), Error::BAD_ARGUMENT);
  Envelope bad_c = wall_setup("w", capsim::v1::FINITE_ELEMENT);
  bad_c.mutable_shell_setup()->mutable_wall()->set_law(capsim::v1::WallSpec::SKALAK);
  bad_c.mutable_shell_setup()->mutable_wall()->set_skalak_c(-0.7);
  EXPECT_EQ(code_of([&] { svc.handle(bad_c); }), Error::BAD_ARGUMENT);
  svc.handle(wall_setup("w", capsim::v1::ZERO_LOAD));
  EXPECT_EQ(code_of([&] { svc.handle(wall_eval("w", mesh().X, {NAN})); }), Error::BAD_ARGUMENT);
  Envelope nan_pos = wall_eval("w", mesh().X);
  nan_pos.mutable_shell_evaluate()->set_positions(0, NAN);
  EXPECT_EQ(code_of([&] { svc.handle(nan_pos); }), Error::BAD_ARGUMENT);
}

TEST(WallService, MembraneAtRestHasNoLoadAndNoEnergy) {
  for (auto law : {capsim::v1::WallSpec::NEO_HOOKEAN, capsim::v1::WallSpec::SKALAK, capsim::v1::WallSpec::HOOKE}) {
    wall::WallService svc;
    Envelope s = wall_setup("m", capsim::v1::FINITE_ELEMENT);
    s.mutable_shell_setup()->mutable_wall()->set_law(law);
    s.mutable_shell_setup()->mutable_wall()->set_skalak_c(1.0);
    s.mutable_shell_setup()->mutable_wall()->set_poisson(0.5);
    ASSERT_TRUE(svc.handle(s).has_ack());
    const Envelope r = svc.handle(wall_eval("m", mesh().X));
    const geo::Points q = protocol::get_points(r.shell_result().loads(), mesh().num_nodes(), "q");
    EXPECT_LT(q.cwiseAbs().maxCoeff(), 1e-10) << "law " << law;
    EXPECT_LT(std::abs(r.shell_result().energy()), 1e-12) << "law " << law;
    EXPECT_EQ(r.shell_result().node_tension_min_size(), mesh().num_nodes());
  }
}
