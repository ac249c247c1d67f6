// Writes the seed corpus of the two server targets (tests/fuzz/corpus/fuzz_fluid, fuzz_shell):
// valid request sequences on the 12-node icosahedron (ping, shutdown, setup + evaluate for
// every physics) and a few typed errors, in the frame format of fuzz_frames.hpp.
//   make_corpus OUT_DIR      (the committed files were made by scripts/fuzz.sh --corpus)
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "geometry/icosphere.hpp"
#include "protocol/convert.hpp"
#include "protocol/envelope.hpp"
#include "tests/fuzz/fuzz_frames.hpp"

namespace {
using namespace capsim;
using protocol::Envelope;
namespace fs = std::filesystem;

const geo::Mesh& mesh(int order) {
  static const geo::Mesh p1 = geo::make_sphere(geo::BaseSolid::kIcosahedron, 0, 1);
  static const geo::Mesh p2 = geo::make_sphere(geo::BaseSolid::kIcosahedron, 0, 2);
  return order == 1 ? p1 : p2;
}

/// The reference sphere stretched 10 % along x: a deformed state with nonzero loads.
geo::Points deformed(int order) {
  geo::Points X = mesh(order).X;
  X.col(0) *= 1.1;
  return X;
}

std::string bytes(const Envelope& e) { return e.SerializeAsString(); }

Envelope ping() {
  Envelope e = protocol::make_request("", 1);
  e.mutable_ping();
  return e;
}

Envelope shutdown() {
  Envelope e = protocol::make_request("", 9);
  e.mutable_shutdown();
  return e;
}

Envelope fluid_setup(capsim::v1::FluidModel model, double lambda, int order) {
  Envelope e = protocol::make_request("s", 1);
  auto* s = e.mutable_fluid_setup();
  *s->mutable_mesh() = protocol::to_wire(mesh(order));
  s->mutable_flow()->set_kind(capsim::v1::FlowSpec::SHEAR);
  s->mutable_flow()->set_viscosity_ratio(lambda);
  s->set_model(model);
  return e;
}

Envelope fluid_evaluate(int order) {
  Envelope e = protocol::make_request("s", 2);
  auto* ev = e.mutable_fluid_evaluate();
  const geo::Points X = deformed(order);
  protocol::set_points(ev->mutable_positions(), X);
  protocol::set_points(ev->mutable_loads(), 0.1 * X);
  return e;
}

Envelope shell_setup(capsim::v1::WallPhysics physics, capsim::v1::WallSpec::Model model, capsim::v1::WallSpec::Law law,
                     int order) {
  Envelope e = protocol::make_request("s", 1);
  auto* s = e.mutable_shell_setup();
  *s->mutable_mesh() = protocol::to_wire(mesh(order));
  s->set_physics(physics);
  s->mutable_wall()->set_model(model);
  s->mutable_wall()->set_law(law);
  s->mutable_wall()->set_capillary(0.5);
  s->mutable_wall()->set_skalak_c(1.0);
  s->mutable_wall()->set_poisson(model == capsim::v1::WallSpec::SHELL ? 0.3 : 0.5);
  s->mutable_wall()->set_thickness(0.05);
  s->set_mass(order == 1 ? capsim::v1::ROW_SUM : capsim::v1::CONSISTENT);
  return e;
}

Envelope shell_evaluate(int order) {
  Envelope e = protocol::make_request("s", 2);
  protocol::set_points(e.mutable_shell_evaluate()->mutable_positions(), deformed(order));
  return e;
}

void write(const fs::path& dir, const std::string& name, const std::vector<Envelope>& requests) {
  std::vector<std::string> frames;
  for (const auto& r : requests) frames.push_back(bytes(r));
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << capsim::fuzz::join_frames(frames);
}

void fluid_corpus(const fs::path& dir) {
  using capsim::v1::BOUNDARY_INTEGRAL;
  write(dir, "ping", {ping()});
  write(dir, "shutdown", {ping(), shutdown(), ping()});
  write(dir, "free_flow", {fluid_setup(capsim::v1::FREE_FLOW, 1, 1), fluid_evaluate(1)});
  write(dir, "bim_lambda1", {fluid_setup(BOUNDARY_INTEGRAL, 1, 1), fluid_evaluate(1)});
  write(dir, "bim_lambda5", {fluid_setup(BOUNDARY_INTEGRAL, 5, 1), fluid_evaluate(1), fluid_evaluate(1)});
  write(dir, "bim_p2", {fluid_setup(BOUNDARY_INTEGRAL, 1, 2), fluid_evaluate(2)});
  write(dir, "no_session", {fluid_evaluate(1)});
  Envelope old = ping();
  old.set_protocol_version(7);
  write(dir, "version_mismatch", {old});
  write(dir, "wrong_server", {shell_setup(capsim::v1::ZERO_LOAD, {}, {}, 1)});
}

void shell_corpus(const fs::path& dir) {
  using W = capsim::v1::WallSpec;
  using capsim::v1::FINITE_ELEMENT;
  write(dir, "ping", {ping()});
  write(dir, "zero_load", {shell_setup(capsim::v1::ZERO_LOAD, W::MEMBRANE, W::NEO_HOOKEAN, 1), shell_evaluate(1)});
  write(dir, "springs", {shell_setup(capsim::v1::SPRINGS, W::MEMBRANE, W::NEO_HOOKEAN, 1), shell_evaluate(1)});
  write(dir, "neo_hookean", {shell_setup(FINITE_ELEMENT, W::MEMBRANE, W::NEO_HOOKEAN, 1), shell_evaluate(1)});
  write(dir, "skalak_p2", {shell_setup(FINITE_ELEMENT, W::MEMBRANE, W::SKALAK, 2), shell_evaluate(2)});
  write(dir, "hooke", {shell_setup(FINITE_ELEMENT, W::MEMBRANE, W::HOOKE, 1), shell_evaluate(1)});
  // Shell: the second evaluate sends back no state, the fuzzer learns to splice one in.
  write(dir, "mitc3_shell",
        {shell_setup(FINITE_ELEMENT, W::SHELL, W::NEO_HOOKEAN, 1), shell_evaluate(1), shell_evaluate(1)});
  write(dir, "no_session", {shell_evaluate(1)});
  write(dir, "wrong_server", {fluid_setup(capsim::v1::FREE_FLOW, 1, 1)});
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_corpus OUT_DIR\n";
    return 2;
  }
  fluid_corpus(fs::path(argv[1]) / "fuzz_fluid");
  shell_corpus(fs::path(argv[1]) / "fuzz_shell");
  return 0;
}
