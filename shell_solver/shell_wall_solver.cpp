// Shell wall: membrane-law forces from the MembraneSolver elements (its lumped mode, used only
// for ∂W_m/∂x and the tensions), bending + transverse shear from mitc3_rotation_response (the
// closed form of mitc3_bending_shear: energy, force, rotation tangent), Newton
// on the 2 rotations per node (rotation_tangent.hpp: pattern once per mesh, CG increments,
// Cholesky fallback), then M q = R_s with the options' mass (LoadSolver: lumped divides, the
// consistent mass by CHOLMOD on a pattern analysed once, as in MembraneSolver).
#include "shell_solver/shell_wall_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "geometry/curved_geometry.hpp"
#include "shell_solver/elements/mitc3.hpp"
#include "shell_solver/elements/mitc3_rotations.hpp"
#include "shell_solver/mass_matrix.hpp"
#include "shell_solver/parallel_thresholds.hpp"
#include "shell_solver/rotation_tangent.hpp"
#include "shell_solver/sparse/cholmod_solver.hpp"

namespace capsim::wall {

namespace {
// Largest rotation increment per Newton step (radians): keeps a poor first guess (reference
// directors against a strongly deformed surface) inside the basin of quadratic convergence.
constexpr double kMaxStep = 0.5;
// A full step this small leaves an error ~C·kProbeStep² (C ≈ 0.01 rad⁻¹ measured at s = 5,
// α = 0.01: increments 2.9e-4 → 9.1e-10, 2.0e-3 → 2.0e-8), at round-off.
constexpr double kProbeStep = 1e-6;
}  // namespace

void ShellWallOptions::validate() const {
  auto bad = [](const char* field, double value, const char* allowed) {
    std::ostringstream os;
    os << "ShellWallOptions." << field << " = " << value << ": must be " << allowed;
    throw std::invalid_argument(os.str());
  };
  if (!(std::isfinite(shear_modulus) && shear_modulus > 0.0)) bad("shear_modulus", shear_modulus, "finite and > 0");
  if (law == Law::kSkalak && !(std::isfinite(skalak_c) && skalak_c > -0.5)) bad("skalak_c", skalak_c, "> -1/2");
  if (!(poisson >= 0.0 && poisson <= 0.5)) bad("poisson", poisson, "in [0, 0.5]");
  if (!(std::isfinite(thickness) && thickness > 0.0)) bad("thickness", thickness, "finite and > 0");
  if (!(std::isfinite(shear_factor) && shear_factor > 0.0)) bad("shear_factor", shear_factor, "finite and > 0");
  if (!(tolerance > 0.0)) bad("tolerance", tolerance, "> 0");
  if (max_iterations < 1) bad("max_iterations", max_iterations, ">= 1");
}

// How an evaluation failed: the status and message of its ShellWallResult.
struct Failure {
  WallStatus status = WallStatus::kNumericalFailure;
  std::string message;
};

// The rotation Newton's state between iterations (Eq. 3.19–3.22).
struct RotationNewton {
  double last_increment = INFINITY;  // the last full step's ‖Δθ‖∞ (INFINITY after a partial one)
  double energy_prev = INFINITY;     // W_bs before the last step
  double step = 1.0;                 // fraction of dth taken
  std::vector<DirectorFrame> frames_prev;
  Eigen::MatrixXd dth;  // the last increment, 2 per node about v1, v2
  int halvings = 0;
  bool backtrack_allowed = false;
  // frames = frames_prev turned by step · dth
  void turn(std::vector<DirectorFrame>& frames) const {
    for (size_t i = 0; i < frames.size(); ++i)
      frames[i] = rotate_frame(frames_prev[i],
                               step * (dth(2 * i, 0) * frames_prev[i].v1 + dth(2 * i + 1, 0) * frames_prev[i].v2));
  }
};

struct ShellWallSolver::Impl {
  ShellWallOptions options;
  geo::Triangles T;
  int n = 0;
  geo::Points X;                           // reference positions
  geo::Points V0;                          // reference directors
  std::vector<Mitc3BendingReference> ref;  // per element reference quantities
  Mitc3Material material;
  std::optional<MembraneSolver> membrane;
  mutable std::mutex mutex;
  mutable std::optional<LoadSolver> load;  // M q = R_s, under `mutex`
  mutable std::optional<RotationTangent> rotations;
  mutable std::vector<Mitc3RotationResponse> responses;  // per element, reused by every call

  // The methods below run under `mutex`.
  std::string assemble(const geo::Points& x, const std::vector<DirectorFrame>& frames, bool with_tangent) const;
  double bending_energy() const;
  std::optional<Failure> solve_rotations(const geo::Points& x, std::vector<DirectorFrame>& frames,
                                         const common::Deadline& deadline, ShellWallResult& r) const;
  std::optional<Failure> newton_step(const Eigen::VectorXd& R, double energy, std::vector<DirectorFrame>& frames,
                                     RotationNewton& s, ShellWallResult& r) const;
  std::string finish(const geo::Points& x, const std::vector<DirectorFrame>& frames, ShellWallResult& r) const;
};

ShellWallSolver::ShellWallSolver(const geo::Mesh& reference, const ShellWallOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  if (reference.order != 1 || reference.T.cols() != 3)
    throw std::invalid_argument("ShellWallSolver: the MITC3 shell needs a P1 mesh (order 1, 3 nodes per element)");
  if (reference.num_elements() == 0) throw std::invalid_argument("ShellWallSolver: mesh has no element");
  Impl& m = *impl_;
  m.options = options;
  m.T = reference.T;
  m.n = reference.num_nodes();
  m.X = reference.X;
  // The membrane elements give ∂W_m/∂x and the tensions; their (lumped) load is not used.
  MembraneOptions mo = options;
  mo.mass = MassMatrix::kRowSum;
  m.membrane.emplace(reference, mo);  // validates indices and node use
  // Bulk material of the wall (docs/architecture.md): h = α, G = G_s/α, E = 2G(1+ν).
  m.material.thickness = options.thickness;
  m.material.poisson = options.poisson;
  m.material.young = 2.0 * (options.shear_modulus / options.thickness) * (1.0 + options.poisson);
  m.material.shear_factor = options.shear_factor;
  m.material.variant = Mitc3Variant::kMitc3;
  m.material.validate();
  m.V0 = geo::vertex_normals(reference.X, reference.T);
  const int ne = reference.num_elements();
  m.ref.resize(ne);
  for (int e = 0; e < ne; ++e) {
    Mitc3Geometry g;
    for (int a = 0; a < 3; ++a) {
      const int i = m.T(e, a);
      g.X[a] = m.X.row(i).transpose();
      g.frame[a] = make_director_frame(m.V0.row(i).transpose());
    }
    m.ref[e] = mitc3_bending_reference(g, options.thickness);
  }
  m.rotations.emplace(m.T, m.n);
  m.responses.resize(ne);
  m.load.emplace(m.T, m.n, options.mass, nullptr, "ShellWallSolver");
}

ShellWallSolver::~ShellWallSolver() = default;
ShellWallSolver::ShellWallSolver(ShellWallSolver&&) noexcept = default;
ShellWallSolver& ShellWallSolver::operator=(ShellWallSolver&&) noexcept = default;

const geo::Points& ShellWallSolver::reference_directors() const { return impl_->V0; }
const ShellWallOptions& ShellWallSolver::options() const { return impl_->options; }
int ShellWallSolver::num_nodes() const { return impl_->n; }

namespace {

// The director frames an evaluation starts from: the given directors, else the current vertex
// normals (the thin-shell equilibrium directors are close to the normals, the Kirchhoff limit,
// far closer than the reference ones). Empty on success, else why not.
std::string initial_frames(const geo::Points& x, const geo::Points& directors, const geo::Triangles& T,
                           std::vector<DirectorFrame>& frames) {
  const geo::Points d0 = directors.size() == 0 ? geo::vertex_normals(x, T) : directors;
  if (!d0.allFinite()) return "non-finite directors";
  frames.resize(x.rows());
  for (int i = 0; i < x.rows(); ++i) {
    const Eigen::Vector3d d = d0.row(i).transpose();
    if (!(d.norm() > 0.5)) return "director of node " + std::to_string(i) + " is not a unit vector";
    frames[i] = make_director_frame(d);
  }
  return {};
}

}  // namespace

ShellWallResult ShellWallSolver::evaluate(const geo::Points& x, const geo::Points& directors,
                                          const common::Deadline& deadline) const {
  const Impl& m = *impl_;
  if (x.rows() != m.n)
    throw std::invalid_argument("ShellWallSolver::evaluate: x has " + std::to_string(x.rows()) + " rows, the mesh " +
                                std::to_string(m.n) + " nodes");
  if (directors.size() != 0 && directors.rows() != m.n)
    throw std::invalid_argument("ShellWallSolver::evaluate: directors have " + std::to_string(directors.rows()) +
                                " rows, the mesh " + std::to_string(m.n) + " nodes");
  ShellWallResult r;
  auto fail = [&r](Failure f) {
    r.status = f.status;
    r.message = std::move(f.message);
    return r;
  };
  if (!x.allFinite()) return fail({WallStatus::kNumericalFailure, "non-finite node positions"});
  std::vector<DirectorFrame> frames;
  if (std::string err = initial_frames(x, directors, m.T, frames); !err.empty())
    return fail({WallStatus::kNumericalFailure, std::move(err)});
  std::lock_guard<std::mutex> lock(m.mutex);
  if (std::optional<Failure> f = m.solve_rotations(x, frames, deadline, r)) return fail(std::move(*f));
  if (std::string err = m.finish(x, frames, r); !err.empty())
    return fail({WallStatus::kNumericalFailure, std::move(err)});
  return r;
}

std::string ShellWallSolver::Impl::assemble(const geo::Points& x, const std::vector<DirectorFrame>& frames,
                                            bool with_tangent) const {
  const int ne = static_cast<int>(T.rows());
  std::vector<Mitc3RotationResponse>& el = responses;
#pragma omp parallel for schedule(static) if (ne >= kParallelMinShellElements)
  for (int e = 0; e < ne; ++e) {
    Mitc3Geometry g;
    for (int a = 0; a < 3; ++a) {
      g.X[a] = x.row(T(e, a)).transpose();
      g.frame[a] = frames[T(e, a)];
    }
    mitc3_rotation_response(ref[e], g, material, with_tangent, el[e]);  // throws nothing
  }
  for (int e = 0; e < ne; ++e)
    if (!std::isfinite(el[e].energy) || !el[e].gradient.allFinite() || (with_tangent && !el[e].hessian.allFinite()))
      return "degenerate or non-finite shell element " + std::to_string(e);
  return {};
}

double ShellWallSolver::Impl::bending_energy() const {
  double energy = 0.0;
  for (const Mitc3RotationResponse& e : responses) energy += e.energy;
  return energy;
}

// Newton on the rotations (Eq. 3.19–3.22): 2 DOFs per node, increments about the current v1,
// v2. Globalised for poor first guesses (θ ↦ W_bs is not convex far from equilibrium): an
// indefinite tangent is shifted until positive definite (a descent direction), and a step
// that raises W_bs is halved. Near equilibrium the tangent is positive definite and full
// steps are taken: plain Newton, quadratic convergence. On return the responses hold the
// converged frames' energy and gradient.
std::optional<Failure> ShellWallSolver::Impl::solve_rotations(const geo::Points& x, std::vector<DirectorFrame>& frames,
                                                              const common::Deadline& deadline,
                                                              ShellWallResult& r) const {
  Eigen::VectorXd R(2 * n);
  RotationNewton s;
  for (;;) {
    if (deadline.expired())
      return Failure{WallStatus::kDeadlineExceeded, "rotation Newton stopped by the deadline after " +
                                                        std::to_string(r.newton_increments.size()) + " iterations"};
    // After a full step below the tolerance the loop ends here: that last assembly needs the
    // energy and gradient only (bitwise those of a tangent assembly).
    const bool converged = s.last_increment <= options.tolerance;
    // After a full step of at most kProbeStep (deep in the quadratic regime) the new state is
    // most likely at round-off: probe it without the tangent, which is added only if the
    // residual test below fails.
    const bool probe = !converged && s.last_increment <= kProbeStep;
    if (std::string err = assemble(x, frames, !converged && !probe); !err.empty()) return Failure{.message = err};
    const double energy = bending_energy();
    // The energy test guards large steps only: near the solution (‖Δθ‖∞ ≤ 1e-3, the quadratic
    // regime) the energy change is at round-off and says nothing.
    if (s.backtrack_allowed && energy > s.energy_prev + 1e-12 * std::abs(s.energy_prev) && s.halvings < 30) {
      // Backtrack: retry the last increment at half the step from the previous frames.
      s.step *= 0.5;
      ++s.halvings;
      s.last_increment = INFINITY;
      s.turn(frames);
      continue;
    }
    RotationTangent& tangent = *rotations;
    tangent.assemble(responses, R, !converged && !probe);
    r.rotation_residual = R.lpNorm<Eigen::Infinity>();
    r.newton_iterations = static_cast<int>(r.newton_increments.size());
    // Converged: the last full Newton step was below the tolerance (Eq. 3.22), or the residual
    // is at round-off (an increment of 1e-13 rad would cancel it; e.g. a wall at rest). A
    // probe measures against the previous tangent's diagonal, then against its own.
    if (converged || r.rotation_residual <= 1e-13 * tangent.max_diagonal()) return std::nullopt;
    if (probe) {
      if (std::string err = assemble(x, frames, true); !err.empty()) return Failure{.message = err};
      tangent.assemble(responses, R, true);  // R bitwise as before
      if (r.rotation_residual <= 1e-13 * tangent.max_diagonal()) return std::nullopt;
    }
    if (r.newton_iterations >= options.max_iterations) {
      std::ostringstream os;
      os << "rotation Newton did not converge in " << r.newton_iterations
         << " iterations (last |dtheta| = " << s.last_increment << ", |R_theta| = " << r.rotation_residual << ")";
      return Failure{.message = os.str()};
    }
    if (std::optional<Failure> f = newton_step(R, energy, frames, s, r)) return f;
  }
}

// One Newton increment from the tangent of the last assembly (shifted if indefinite), capped at
// kMaxStep radians.
std::optional<Failure> ShellWallSolver::Impl::newton_step(const Eigen::VectorXd& R, double energy,
                                                          std::vector<DirectorFrame>& frames, RotationNewton& s,
                                                          ShellWallResult& r) const {
  RotationTangent& tangent = *rotations;
  double shift = 0.0;
  if (std::string err = tangent.solve(R, options.direct_rotation_solve, s.dth, shift); !err.empty())
    return Failure{.message = err};
  r.cg_iterations += tangent.cg_iterations();
  if (!s.dth.allFinite()) return Failure{.message = "non-finite rotation increment"};
  const double size = s.dth.lpNorm<Eigen::Infinity>();
  r.newton_increments.push_back(size);
  s.step = size > kMaxStep ? kMaxStep / size : 1.0;
  s.last_increment = s.step == 1.0 && shift == 0.0 ? size : INFINITY;  // only a full Newton step tests convergence
  s.backtrack_allowed = s.step * size > 1e-3;
  s.frames_prev = frames;
  s.energy_prev = energy;
  s.halvings = 0;
  s.turn(frames);
  return std::nullopt;
}

// R_s = ∂W_m/∂x + ∂W_bs/∂x at R_θ = 0 (Eq. 3.18a), the energies and tensions, the directors,
// then the load M q = R_s.
std::string ShellWallSolver::Impl::finish(const geo::Points& x, const std::vector<DirectorFrame>& frames,
                                          ShellWallResult& r) const {
  const MembraneResult mem = membrane->evaluate(x);
  if (mem.status != WallStatus::kOk) return "membrane part: " + mem.message;
  r.internal_force = mem.internal_force;
  r.bending_energy = 0.0;
  for (int e = 0; e < T.rows(); ++e) {
    r.bending_energy += responses[e].energy;
    for (int a = 0; a < 3; ++a) r.internal_force.row(T(e, a)) += responses[e].gradient.segment<3>(5 * a).transpose();
  }
  r.membrane_energy = mem.energy;
  r.energy = mem.energy + r.bending_energy;
  r.tension_min = mem.tension_min;
  r.tension_max = mem.tension_max;
  r.node_tension_min = mem.node_tension_min;
  r.node_tension_max = mem.node_tension_max;
  r.directors.resize(n, 3);
  for (int i = 0; i < n; ++i) r.directors.row(i) = frames[i].vn.transpose();
  return load->solve(x, r.internal_force, r.load);
}

}  // namespace capsim::wall
