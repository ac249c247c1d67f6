#include "shell_solver/service.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "geometry/orientation.hpp"
#include "protocol/choices.hpp"
#include "protocol/convert.hpp"
#include "protocol/node_blocks.hpp"
#include "protocol/request_limits.hpp"
#include "shell_solver/membrane_solver.hpp"
#include "shell_solver/membrane_tangent.hpp"
#include "shell_solver/shell_wall_solver.hpp"
#include "shell_solver/stub_springs.hpp"

namespace capsim::wall {

using protocol::Envelope;
using protocol::RequestError;
using E = capsim::v1::Error;
using W = capsim::v1::WallSpec;

struct WallService::Session {
  geo::Mesh mesh;
  std::vector<std::array<int, 3>> neighbours;  // geo::edge_neighbours(mesh.T), for the fold test
  capsim::v1::WallPhysics physics = capsim::v1::FINITE_ELEMENT;
  std::optional<EdgeSprings> springs;
  std::optional<MembraneSolver> membrane;
  std::optional<ShellWallSolver> shell;    // wall.model = shell (MITC3, seed Eq. 2.53–2.54)
  std::optional<MembraneTangent> tangent;  // finite-element walls: H and M on want_tangent
};

WallService::WallService(WallServiceOptions options)
    : options_(options), sessions_(options.max_sessions, options.max_session_bytes) {}
WallService::~WallService() = default;

std::vector<std::string> WallService::capabilities() const {
  return {"membrane", "shell", "neo-hookean", "skalak", "hooke", "tension-field", "springs", "zero-load", "tangent"};
}

Envelope WallService::handle(const Envelope& request) {
  protocol::require_session_id(request);
  switch (request.body_case()) {
    case Envelope::kShellSetup:
      return setup(request);
    case Envelope::kShellEvaluate:
      return evaluate(request);
    default:
      throw RequestError(E::BAD_MESSAGE,
                         "the shell server does not handle '" + protocol::body_name(request) + "' requests");
  }
}

namespace {
void check_wall(const W& w) {
  auto bad = [](const std::string& m) { throw RequestError(E::BAD_ARGUMENT, m); };
  if (!(w.capillary() > 0) || !std::isfinite(w.capillary()))
    bad("wall.capillary must be > 0, got " + std::to_string(w.capillary()));
  if (w.law() == W::SKALAK && !(w.skalak_c() > -0.5))
    bad("wall.skalak_c must be > -1/2, got " + std::to_string(w.skalak_c()));
  if (w.model() == W::MEMBRANE && w.law() == W::HOOKE && !(w.poisson() > -1 && w.poisson() < 1))
    bad("wall.poisson must be in (-1, 1) for the membrane Hooke law, got " + std::to_string(w.poisson()));
  if (w.model() == W::SHELL && !(w.thickness() > 0 && std::isfinite(w.thickness())))
    bad("wall.thickness must be > 0 for a shell, got " + std::to_string(w.thickness()));
  if (w.model() == W::SHELL && w.wrinkling() != W::NO_WRINKLING)
    bad("wall.wrinkling = tension-field is for membranes; a shell carries compression by bending");
  if (w.model() == W::SHELL && !(w.poisson() >= 0 && w.poisson() <= 0.5))
    bad("wall.poisson must be in [0, 0.5] for a shell, got " + std::to_string(w.poisson()));
}
/// The options of the membrane of a finite-element wall: a membrane wall's, or a shell's mid-surface.
MembraneOptions membrane_options(const capsim::v1::ShellSetup& s) {
  MembraneOptions o;
  o.law = protocol::require_choice(protocol::kWallLaws, s.wall().law());  // the table is the one mapping
  o.shear_modulus = 1.0 / s.wall().capillary();                           // G_s = 1/Ca_s
  o.skalak_c = s.wall().skalak_c();
  o.poisson = s.wall().poisson();
  o.wrinkling = protocol::require_choice(protocol::kWallWrinkling, s.wall().wrinkling());
  // Every wire value has a row; "default" is resolved by the scene and never sent.
  o.mass = protocol::require_choice(protocol::kMassMatrices, s.mass()).value_or(o.mass);
  return o;
}

/// The membrane's compressed, wrinkled and slack areas and, under the relaxed energy, their nodes.
void set_compression(const MembraneResult& res, capsim::v1::ShellResult& out) {
  out.set_compressed_area_fraction(res.compressed_area_fraction);
  out.set_wrinkled_area_fraction(res.wrinkled_area_fraction);
  out.set_slack_area_fraction(res.slack_area_fraction);
  out.mutable_node_wrinkled()->Add(res.node_wrinkled.data(), res.node_wrinkled.data() + res.node_wrinkled.size());
  out.mutable_node_slack()->Add(res.node_slack.data(), res.node_slack.data() + res.node_slack.size());
  if (res.node_wrinkle_direction.rows() > 0)
    protocol::set_points(out.mutable_node_wrinkle_direction(), res.node_wrinkle_direction);
}

// Bytes a cached session is accounted for in the session cache: its setup's wire size times
// kSessionBytesPerSetupByte, the largest heap a session was seen to hold per setup byte after
// its first evaluation (icosphere s = 3, 4, mallinfo2: 23 (membrane) to 139 (MITC3 shell)).
constexpr size_t kSessionBytesPerSetupByte = 140;
size_t session_bytes(const capsim::v1::ShellSetup& s) { return kSessionBytesPerSetupByte * s.ByteSizeLong(); }
// The fields a membrane and a shell result share (MembraneResult, ShellWallResult): load,
// energy, extreme tensions and the node tensions.
template <class Result>
void set_wall_fields(const Result& res, capsim::v1::ShellResult* out) {
  protocol::set_points(out->mutable_loads(), res.load);
  out->set_energy(res.energy);
  out->set_tension_min(res.tension_min);
  out->set_tension_max(res.tension_max);
  for (Eigen::Index i = 0; i < res.node_tension_min.size(); ++i) out->add_node_tension_min(res.node_tension_min(i));
  for (Eigen::Index i = 0; i < res.node_tension_max.size(); ++i) out->add_node_tension_max(res.node_tension_max(i));
}
}  // namespace

Envelope WallService::setup(const Envelope& request) {
  const auto& s = request.shell_setup();
  protocol::require_known_enums(s, "shell_setup");
  auto session = std::make_unique<Session>();
  session->mesh = protocol::from_wire(s.mesh());
  session->neighbours = geo::edge_neighbours(session->mesh.T);
  check_wall(s.wall());
  session->physics = s.physics();
  const double Gs = 1.0 / s.wall().capillary();
  switch (s.physics()) {
    case capsim::v1::SPRINGS:
      session->springs.emplace(session->mesh, Gs);
      break;
    case capsim::v1::ZERO_LOAD:
      break;
    case capsim::v1::FINITE_ELEMENT:
      try {
        if (s.wall().model() == W::SHELL) {
          ShellWallOptions o;
          static_cast<MembraneOptions&>(o) = membrane_options(s);  // the mid-surface's
          o.thickness = s.wall().thickness();
          session->shell.emplace(session->mesh, o);
        } else {
          const MembraneOptions o = membrane_options(s);
          o.validate();
          session->membrane.emplace(session->mesh, o);
        }
        session->tangent.emplace(session->mesh, membrane_options(s));  // the shell's: its mid-surface
      } catch (const std::invalid_argument& e) {
        throw RequestError(E::BAD_ARGUMENT, e.what());
      }
      break;
    default:
      throw RequestError(E::BAD_ARGUMENT, "unknown wall physics " + std::to_string(s.physics()));
  }
  sessions_.put(request.session_id(), std::move(session), session_bytes(s));
  Envelope r = protocol::reply_to(request);
  r.mutable_ack();
  return r;
}

Envelope WallService::evaluate(const Envelope& request) {
  const common::Deadline deadline = common::Deadline::in_seconds(options_.deadline_s);
  const Session& s = sessions_.get(request.session_id(), "ShellSetup");
  const auto& ev = request.shell_evaluate();
  const int n = s.mesh.num_nodes();
  const geo::Points X = protocol::evaluate_positions(ev.time(), ev.positions(), s.mesh, s.neighbours);
  protocol::require_finite(ev.state(), "state");
  const auto t0 = std::chrono::steady_clock::now();
  Envelope r = protocol::reply_to(request);
  auto* out = r.mutable_shell_result();
  switch (s.physics) {
    case capsim::v1::ZERO_LOAD:
      protocol::set_points(out->mutable_loads(), geo::Points::Zero(n, 3));
      break;
    case capsim::v1::SPRINGS: {
      const SpringResult res = s.springs->evaluate(X);
      protocol::set_points(out->mutable_loads(), res.load);
      out->set_energy(res.energy);
      out->set_tension_min(res.tension_min);
      out->set_tension_max(res.tension_max);
      break;
    }
    default: {
      if (s.shell) {
        // State: the current director of every node (3 × #nodes), empty at the start; the
        // rotation Newton starts from it (Eq. 3.19–3.22 warm start) or from the vertex normals.
        const geo::Points D = ev.state().empty() ? geo::Points() : protocol::get_points(ev.state(), n, "state");
        const ShellWallResult res = s.shell->evaluate(X, D, deadline);
        if (res.status == WallStatus::kDeadlineExceeded)
          throw RequestError(E::DEADLINE_EXCEEDED, "shell solve ran past the server's deadline of " +
                                                       std::to_string(options_.deadline_s) + " s: " + res.message);
        if (res.status != WallStatus::kOk)
          throw RequestError(E::NUMERICAL_FAILURE, "shell solve failed: " + res.message);
        set_wall_fields(res, out);
        protocol::set_points(out->mutable_state(), res.directors);
        out->set_newton_iterations(static_cast<uint32_t>(res.newton_iterations));
        break;
      }
      const MembraneResult res = s.membrane->evaluate(X);
      if (res.status != WallStatus::kOk)
        throw RequestError(E::NUMERICAL_FAILURE, "membrane solve failed: " + res.message);
      set_wall_fields(res, out);
      set_compression(res, *out);
      break;
    }
  }
  if (ev.want_tangent()) {
    if (!s.tangent)
      throw RequestError(E::BAD_ARGUMENT,
                         "want_tangent: the stub wall physics has no tangent (finite-element walls only)");
    const NodeBlocks H = s.tangent->tangent(X, ev.tangent_stable_part()), M = s.tangent->mass(X);
    protocol::set_node_blocks(out->mutable_tangent(), 9, H.row, H.col, H.values);
    protocol::set_node_blocks(out->mutable_mass(), 1, M.row, M.col, M.values);
  }
  // Membranes and stubs carry no state: echo what was sent so the orchestrator's bookkeeping
  // is exercised end to end (the MITC3 shell returns its directors instead).
  if (!s.shell) *out->mutable_state() = ev.state();
  out->set_compute_seconds(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  protocol::require_finite_reply(r);  // every physics, the stubs included
  return r;
}

}  // namespace capsim::wall
