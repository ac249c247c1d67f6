#include "fluid_solver/service.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "protocol/convert.hpp"

namespace capsim::fluid {

using protocol::Envelope;
using protocol::RequestError;
using E = capsim::v1::Error;

struct FluidService::Session {
  geo::Mesh mesh;
  geo::BackgroundFlow flow;
  double viscosity_ratio = 1.0;
  capsim::v1::FluidModel model = capsim::v1::BOUNDARY_INTEGRAL;
  std::unique_ptr<BoundaryIntegralSolver> bim;
};

FluidService::FluidService(FluidServiceOptions options)
    : options_(options), sessions_(options.max_sessions) {}
FluidService::~FluidService() = default;

std::vector<std::string> FluidService::capabilities() const {
  return {"boundary-integral", "free-flow", "double-layer", "gmres", "relaxation"};
}

Envelope FluidService::handle(const Envelope& request) {
  switch (request.body_case()) {
    case Envelope::kFluidSetup: return setup(request);
    case Envelope::kFluidEvaluate: return evaluate(request);
    default:
      throw RequestError(E::BAD_MESSAGE, "the fluid server does not handle '" +
                                             protocol::body_name(request) + "' requests");
  }
}

Envelope FluidService::setup(const Envelope& request) {
  const auto& s = request.fluid_setup();
  auto session = std::make_unique<Session>();
  session->mesh = protocol::from_wire(s.mesh());
  session->flow = protocol::from_wire(s.flow());
  double lambda = s.flow().viscosity_ratio();
  if (lambda == 0.0) lambda = 1.0;  // proto3 default: unset means λ = 1
  if (!(lambda > 0.0) || !std::isfinite(lambda))
    throw RequestError(E::BAD_ARGUMENT, "flow.viscosity_ratio must be > 0, got " + std::to_string(lambda));
  session->viscosity_ratio = lambda;
  session->model = s.model();
  if (session->model == capsim::v1::BOUNDARY_INTEGRAL) {
    BimOptions o;
    o.viscosity_ratio = lambda;
    o.threads = options_.threads;
    const auto& opt = s.options();
    if (opt.method() == capsim::v1::FluidOptions::GMRES) o.method = IterativeMethod::kGmres;
    if (opt.method() == capsim::v1::FluidOptions::RELAXATION) o.method = IterativeMethod::kRelaxation;
    if (opt.quadrature() == capsim::v1::FluidOptions::FULL) o.quadrature = QuadratureMode::kFull;
    if (opt.quadrature() == capsim::v1::FluidOptions::ADAPTIVE) o.quadrature = QuadratureMode::kAdaptive;
    if (opt.geometry() == capsim::v1::FluidOptions::FLAT) o.geometry = WallGeometry::kFlat;
    if (opt.geometry() == capsim::v1::FluidOptions::CURVED) o.geometry = WallGeometry::kCurved;
    if (opt.tolerance() != 0.0) o.tolerance = opt.tolerance();
    if (opt.max_iterations() != 0) o.max_iterations = static_cast<int>(opt.max_iterations());
    try {
      o.validate();
      session->bim = std::make_unique<BoundaryIntegralSolver>(session->mesh, session->flow, o);
    } catch (const std::invalid_argument& e) {
      throw RequestError(E::BAD_ARGUMENT, e.what());
    }
  } else if (session->model != capsim::v1::FREE_FLOW) {
    throw RequestError(E::BAD_ARGUMENT, "unknown fluid model " + std::to_string(session->model));
  }
  sessions_.put(request.session_id(), std::move(session));
  Envelope r = protocol::reply_to(request);
  r.mutable_ack();
  return r;
}

Envelope FluidService::evaluate(const Envelope& request) {
  const Session& s = sessions_.get(request.session_id(), "FluidSetup");
  const auto& ev = request.fluid_evaluate();
  if (!std::isfinite(ev.time())) throw RequestError(E::BAD_ARGUMENT, "time is not finite");
  const int n = s.mesh.num_nodes();
  const geo::Points X = protocol::get_points(ev.positions(), n, "positions");
  const geo::Points q = protocol::get_points(ev.loads(), n, "loads");
  geo::Points warm;
  if (ev.warm_start_size() > 0) warm = protocol::get_points(ev.warm_start(), n, "warm_start");
  protocol::require_nondegenerate(X, s.mesh.T, "positions");
  const auto t0 = std::chrono::steady_clock::now();
  Envelope r = protocol::reply_to(request);
  auto* out = r.mutable_fluid_result();
  if (s.model == capsim::v1::FREE_FLOW) {
    protocol::set_points(out->mutable_velocities(), s.flow.velocity(X));
  } else {
    const BimResult res = s.bim->evaluate(ev.time(), X, q, warm);
    if (res.status != BimStatus::kOk)
      throw RequestError(E::NUMERICAL_FAILURE, "boundary integral solve failed: " + res.message);
    for (Eigen::Index i = 0; i < res.velocity.size(); ++i)
      if (!std::isfinite(res.velocity.data()[i]))
        throw RequestError(E::NUMERICAL_FAILURE, "boundary integral solve produced non-finite velocities");
    protocol::set_points(out->mutable_velocities(), res.velocity);
    out->set_iterations(static_cast<uint32_t>(res.iterations));
    out->set_residual(res.residual);
  }
  out->set_compute_seconds(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return r;
}

}  // namespace capsim::fluid
