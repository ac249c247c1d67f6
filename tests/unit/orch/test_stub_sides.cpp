// Verify that the orchestrator's in-process stub sides never hand back NaN or Inf: an output
// that would carry one is SideError{kNumerical}, as a server's NUMERICAL_FAILURE would be.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/icosphere.hpp"
#include "orchestrator/sides/stub_sides.hpp"

using namespace capsim;

TEST(StubSides, NonFiniteOutputsAreNumericalFailures) {
  const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 1);
  orch::FreeFlowFluid fluid;
  orch::FluidSetupData d;
  d.mesh = m;
  d.flow.kind = physics::FlowKind::kPoiseuille;
  d.flow.tube_radius = 1e-160;  // R² = 1e-320: (y² + z²)/R² overflows
  fluid.setup(d);
  try {
    fluid.evaluate(0.0, m.X, geo::Points::Zero(m.num_nodes(), 3), geo::Points());
    ADD_FAILURE() << "no SideError";
  } catch (const orch::SideError& e) {
    EXPECT_EQ(e.kind(), orch::FailureKind::kNumerical) << e.what();
  }
  d.flow.tube_radius = 10.0;
  fluid.setup(d);
  EXPECT_TRUE(fluid.evaluate(0.0, m.X, geo::Points::Zero(m.num_nodes(), 3), geo::Points()).velocity.allFinite());

  orch::ZeroLoadWall wall;
  try {
    wall.evaluate(0.0, m.X, {1.0, NAN});
    ADD_FAILURE() << "no SideError";
  } catch (const orch::SideError& e) {
    EXPECT_EQ(e.kind(), orch::FailureKind::kNumerical) << e.what();
  }
  EXPECT_EQ(wall.evaluate(0.0, m.X, {1.0, 2.0}).state.size(), 2u);
}
