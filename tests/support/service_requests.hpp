// Test helpers: the unit icosphere (s = 2, 162 nodes) and the setup / evaluate envelopes of the
// fluid and wall services built on it, for service-level tests without sockets.
#pragma once

#include <string>
#include <vector>

#include "geometry/icosphere.hpp"
#include "protocol/convert.hpp"
#include "protocol/envelope.hpp"

namespace capsim::testing_support {

inline const geo::Mesh& mesh() {
  static const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  return m;
}

inline protocol::Envelope fluid_setup(const std::string& sid, capsim::v1::FlowSpec::Kind kind) {
  protocol::Envelope e = protocol::make_request(sid, 1);
  auto* s = e.mutable_fluid_setup();
  *s->mutable_mesh() = protocol::to_wire(mesh());
  s->mutable_flow()->set_kind(kind);
  s->set_model(capsim::v1::FREE_FLOW);
  return e;
}

inline protocol::Envelope fluid_eval(const std::string& sid, const geo::Points& X) {
  protocol::Envelope e = protocol::make_request(sid, 2);
  auto* ev = e.mutable_fluid_evaluate();
  protocol::set_points(ev->mutable_positions(), X);
  protocol::set_points(ev->mutable_loads(), geo::Points::Zero(X.rows(), 3));
  return e;
}

inline protocol::Envelope wall_setup(const std::string& sid, capsim::v1::WallPhysics physics) {
  protocol::Envelope e = protocol::make_request(sid, 1);
  auto* s = e.mutable_shell_setup();
  *s->mutable_mesh() = protocol::to_wire(mesh());
  s->mutable_wall()->set_capillary(0.5);
  s->set_physics(physics);
  return e;
}

inline protocol::Envelope wall_eval(const std::string& sid, const geo::Points& X, std::vector<double> state = {}) {
  protocol::Envelope e = protocol::make_request(sid, 2);
  auto* ev = e.mutable_shell_evaluate();
  protocol::set_points(ev->mutable_positions(), X);
  ev->mutable_state()->Add(state.begin(), state.end());
  return e;
}

}  // namespace capsim::testing_support
