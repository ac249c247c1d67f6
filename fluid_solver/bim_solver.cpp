// Boundary integral solver (see bim_solver.hpp): assembles v∞ − S q/(8π) and, for λ ≠ 1,
// solves v = b + (1−λ)/(8π) D v (Eq. 2.74) by GMRES or by the seed's relaxation (Eq. 3.23).
#include "fluid_solver/bim_solver.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "fluid_solver/adaptive_quadrature.hpp"
#include "fluid_solver/double_layer.hpp"
#include "fluid_solver/gmres.hpp"
#include "fluid_solver/near_field.hpp"
#include "fluid_solver/relaxation.hpp"
#include "fluid_solver/single_layer.hpp"
#include "fluid_solver/surface_quadrature.hpp"
#include "fluid_solver/tree_quadrature.hpp"
#include "geometry/curved_geometry.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("BimOptions: " + what);
}

bool all_finite(const geo::Points& P) { return P.allFinite(); }

// Sets the OpenMP thread count of the calling thread for one scope.
class ThreadScope {
 public:
  explicit ThreadScope(int n) : saved_(omp_get_max_threads()), set_(n > 0) {
    if (set_) omp_set_num_threads(n);
  }
  ~ThreadScope() {
    if (set_) omp_set_num_threads(saved_);
  }

 private:
  int saved_;
  bool set_;
};

// Throws std::invalid_argument naming the first element whose vertex triangle has (relative to
// its longest edge) zero area: such an element has no normal and no finite integrals.
void check_elements(const geo::Points& X, const geo::Triangles& T) {
  for (Eigen::Index e = 0; e < T.rows(); ++e) {
    const Eigen::Vector3d a = X.row(T(e, 0)), b = X.row(T(e, 1)), c = X.row(T(e, 2));
    const double l2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double twice_area = (b - a).cross(c - a).norm();
    if (!(twice_area > 1e-12 * l2))
      throw std::invalid_argument("evaluate: degenerate element " + std::to_string(e) + " (zero area)");
  }
}

Eigen::Map<const Eigen::VectorXd> flat(const geo::Points& P) {
  return Eigen::Map<const Eigen::VectorXd>(P.data(), P.size());
}

}  // namespace

void BimOptions::validate() const {
  require(std::isfinite(viscosity_ratio) && viscosity_ratio > 0.0,
          "viscosity_ratio must be finite and > 0 (got " + std::to_string(viscosity_ratio) + ")");
  require(tolerance > 0.0 && tolerance < 1.0, "tolerance must be in (0, 1)");
  require(max_iterations >= 1, "max_iterations must be >= 1");
  require(threads >= 0, "threads must be >= 0 (0 = runtime default)");
  require(gmres_restart >= 1, "gmres_restart must be >= 1");
  require(relaxation_factor >= 0.0 && relaxation_factor < 2.0, "relaxation_factor must be in [0, 2) (0 = 1.8/(1+λ))");
  require(relaxation_tolerance > 0.0, "relaxation_tolerance must be > 0");
  require(singular_radial >= 1 && singular_radial <= 64, "singular_radial must be in [1, 64]");
  require(singular_angular >= 1 && singular_angular <= 64, "singular_angular must be in [1, 64]");
  require(near_ratio >= 0.0, "near_ratio must be >= 0");
  require(max_subdivision >= 0 && max_subdivision <= 10, "max_subdivision must be in [0, 10]");
  require(adaptive_tolerance > 0.0 && adaptive_tolerance < 1.0, "adaptive_tolerance must be in (0, 1)");
  require(tree_degree >= 1 && tree_degree <= 16, "tree_degree must be in [1, 16]");
  require(tree_theta > 0.0 && tree_theta < 1.0, "tree_theta must be in (0, 1)");
  require(tree_min_nodes >= 0, "tree_min_nodes must be >= 0 (0 = never)");
}

struct BoundaryIntegralSolver::Impl {
  geo::Triangles T;
  int order = 1;
  int num_nodes = 0;
  geo::BackgroundFlow flow;
  BimOptions options;
  geo::NodeIncidence incidence;
  geo::EdgeTopology edges;        ///< P1 walls with curved geometry
  PatchLayout patches;            ///< adaptive quadrature
  std::vector<int> target_order;  ///< kTree: Morton order of the reference nodes
  // Work arrays kept between evaluations (no allocation, no page faults after the first);
  // evaluate() is const and may be called from several threads: the mutex serialises it.
  mutable std::mutex work_mutex;
  mutable std::optional<SurfaceQuadrature> sq, sq_dl;
  mutable std::optional<AdaptiveQuadrature> aq, aq_dl;
  mutable std::optional<TreeQuadrature> tq;
  mutable NearField nf, nf_dl;
  geo::TriangleRule regular = geo::dunavant(6);
};

BoundaryIntegralSolver::BoundaryIntegralSolver(const geo::Mesh& reference, const geo::BackgroundFlow& flow,
                                               const BimOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  if (reference.order != 1 && reference.order != 2)
    throw std::invalid_argument("BoundaryIntegralSolver: mesh order must be 1 or 2");
  if (reference.T.cols() != reference.nodes_per_element())
    throw std::invalid_argument("BoundaryIntegralSolver: triangles must have " +
                                std::to_string(reference.nodes_per_element()) + " columns");
  if (reference.num_elements() == 0 || reference.num_nodes() == 0)
    throw std::invalid_argument("BoundaryIntegralSolver: empty mesh");
  if (reference.T.size() && (reference.T.minCoeff() < 0 || reference.T.maxCoeff() >= reference.num_nodes()))
    throw std::invalid_argument("BoundaryIntegralSolver: node index out of range");
  impl_->T = reference.T;
  impl_->order = reference.order;
  impl_->num_nodes = reference.num_nodes();
  impl_->flow = flow;
  impl_->options = options;
  if (options.quadrature == QuadratureMode::kAdaptive && options.tree_min_nodes > 0 &&
      reference.num_nodes() >= options.tree_min_nodes)
    impl_->options.quadrature = QuadratureMode::kTree;
  impl_->incidence = geo::NodeIncidence(reference.T, reference.num_nodes());
  if (reference.order == 1 && options.geometry == WallGeometry::kCurved) impl_->edges = geo::EdgeTopology(reference.T);
  if (options.quadrature != QuadratureMode::kFull) impl_->patches = PatchLayout(reference.X, reference.T);
  if (impl_->options.quadrature == QuadratureMode::kTree) {
    std::vector<Eigen::Vector3d> nodes(reference.num_nodes());
    for (int i = 0; i < reference.num_nodes(); ++i) nodes[i] = reference.X.row(i).transpose();
    impl_->target_order = morton_order(nodes);
  }
}

BoundaryIntegralSolver::~BoundaryIntegralSolver() = default;
BoundaryIntegralSolver::BoundaryIntegralSolver(BoundaryIntegralSolver&&) noexcept = default;
BoundaryIntegralSolver& BoundaryIntegralSolver::operator=(BoundaryIntegralSolver&&) noexcept = default;

BimResult BoundaryIntegralSolver::evaluate(double /*t: the flows are steady*/, const geo::Points& X,
                                           const geo::Points& q, const geo::Points& warm_start,
                                           const geo::Deadline& deadline) const {
  const Impl& m = *impl_;
  const BimOptions& o = m.options;
  const int nn = m.num_nodes;
  if (X.rows() != nn)
    throw std::invalid_argument("evaluate: positions have " + std::to_string(X.rows()) + " rows, the mesh has " +
                                std::to_string(nn) + " nodes");
  if (q.rows() != nn)
    throw std::invalid_argument("evaluate: loads have " + std::to_string(q.rows()) + " rows, the mesh has " +
                                std::to_string(nn) + " nodes");
  if (warm_start.rows() != 0 && warm_start.rows() != nn)
    throw std::invalid_argument("evaluate: warm start must be empty or #nodes×3");
  if (!all_finite(X)) throw std::invalid_argument("evaluate: non-finite position");
  if (!all_finite(q)) throw std::invalid_argument("evaluate: non-finite load");
  check_elements(X, m.T);

  ThreadScope threads(o.threads);
  const double lambda = o.viscosity_ratio;
  const bool double_layer = lambda != 1.0;

  geo::Points Xg;
  geo::Triangles Tg;
  const bool lift = m.order == 1 && o.geometry == WallGeometry::kCurved;
  if (lift) Xg = geo::lift_to_p2(X, m.T, m.edges, Tg);
  const Discretization d = lift ? Discretization{Xg, Tg, 2, m.T, 1} : Discretization{X, m.T, m.order, m.T, m.order};
  const bool tree = o.quadrature == QuadratureMode::kTree;
  const bool adaptive = o.quadrature != QuadratureMode::kFull;
  NearFieldOptions nfo;
  nfo.near_ratio = o.near_ratio;
  nfo.max_depth = o.max_subdivision;
  nfo.duffy_radial = o.singular_radial;
  nfo.duffy_angular = o.singular_angular;
  nfo.double_layer = double_layer && !lift;
  std::lock_guard<std::mutex> lock(m.work_mutex);
  NearField& nf = m.nf;
  build_near_field(d, X, m.incidence, m.regular, nfo, nf);
  // The double layer integrates on the flat facets even when the single layer is curved: on
  // flat facets a P1-interpolated rigid motion is exactly rigid, so (v(y) − v(x))·r = 0 and
  // the subtracted double layer annihilates rigid motions exactly (O(h²) on lifted geometry).
  const Discretization dflat{X, m.T, m.order, m.T, m.order};
  const Discretization& ddl = lift ? dflat : d;
  NearField& nf_dl = m.nf_dl;
  const bool separate_dl = double_layer && lift;
  if (separate_dl) {
    NearFieldOptions dlo = nfo;
    dlo.single_layer = false;
    dlo.double_layer = true;
    build_near_field(dflat, X, m.incidence, m.regular, dlo, nf_dl);
  }
  const NearField& nfd = separate_dl ? nf_dl : nf;

  auto prepare = [&](auto& slot, const Discretization& dz, auto&&... args) {
    if (slot)
      slot->update(dz);
    else
      slot.emplace(dz, args...);
  };
  geo::Points S;
  if (tree) {
    prepare(m.tq, d, m.patches, o.adaptive_tolerance, ProxyOptions{o.tree_degree, o.tree_theta}, m.target_order,
            o.single_precision_far);
    if (double_layer && !separate_dl) m.tq->adaptive().cache_runs(X);
    S = apply_single_layer(*m.tq, nf, X, q);
  } else if (adaptive) {
    prepare(m.aq, d, m.patches, o.adaptive_tolerance, o.single_precision_far);
    // λ ≠ 1: the double layer's runs serve every iteration; computed once per evaluation.
    if (double_layer && !separate_dl) m.aq->cache_runs(X);
    S = apply_single_layer(*m.aq, nf, X, q);
  }
  if (adaptive) {
    if (separate_dl) {
      prepare(m.aq_dl, ddl, m.patches, o.adaptive_tolerance);
      m.aq_dl->cache_runs(X);
    }
  } else {
    prepare(m.sq, d, m.regular);
    S = apply_single_layer(*m.sq, nf, X, q);
    if (separate_dl) prepare(m.sq_dl, ddl, m.regular);
  }
  auto double_layer_of = [&](const geo::Points& v) {
    if (adaptive) {
      AdaptiveQuadrature& a = separate_dl ? *m.aq_dl : tree ? m.tq->adaptive() : *m.aq;
      return apply_double_layer(a, nfd, X, v);
    }
    return apply_double_layer(separate_dl ? *m.sq_dl : *m.sq, nfd, X, v);
  };
  BimResult res;
  geo::Points b = m.flow.velocity(X) - S / (8.0 * std::numbers::pi);
  if (!double_layer) {
    res.velocity = std::move(b);
    if (!all_finite(res.velocity)) {
      res.status = BimStatus::kNumericalFailure;
      res.message = "non-finite velocity";
    }
    return res;
  }

  const double c = (1.0 - lambda) / (8.0 * std::numbers::pi);
  geo::Points vin(nn, 3);
  auto apply_D = [&](const Eigen::VectorXd& v, geo::Points& Dv) {
    vin = Eigen::Map<const geo::Points>(v.data(), nn, 3);
    Dv = double_layer_of(vin);
  };
  const Eigen::VectorXd bv = flat(b);
  Eigen::VectorXd v = warm_start.rows() == nn ? Eigen::VectorXd(flat(warm_start)) : bv;
  geo::Points Dv;
  if (o.method == IterativeMethod::kGmres) {
    GmresOptions go;
    go.restart = o.gmres_restart;
    go.max_iterations = o.max_iterations;
    go.tolerance = o.tolerance;
    go.deadline = deadline;
    const LinearOperator A = [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) {
      apply_D(x, Dv);
      y = x - c * flat(Dv);
    };
    const GmresReport r = gmres(A, bv, v, go);
    res.iterations = r.iterations;
    res.residual = r.residual;
    if (!r.converged) {
      res.status = r.deadline_exceeded ? BimStatus::kDeadlineExceeded : BimStatus::kNotConverged;
      res.message = r.message;
    }
  } else {
    RelaxationOptions ro;
    ro.omega = o.relaxation_factor > 0.0 ? o.relaxation_factor : 1.8 / (1.0 + lambda);
    ro.tolerance = o.relaxation_tolerance;
    ro.max_iterations = o.max_iterations;
    ro.deadline = deadline;
    const FixedPointMap F = [&](const Eigen::VectorXd& x, Eigen::VectorXd& Fx) {
      apply_D(x, Dv);
      Fx = bv + c * flat(Dv);
    };
    const RelaxationReport r = relax(F, v, ro);
    res.iterations = r.iterations;
    const double bn = bv.norm();
    res.residual = bn > 0 ? r.residual_norm / bn : r.residual_norm;
    if (!r.converged) {
      res.status = r.deadline_exceeded ? BimStatus::kDeadlineExceeded : BimStatus::kNotConverged;
      res.message = r.message;
    }
  }
  res.velocity = Eigen::Map<const geo::Points>(v.data(), nn, 3);
  if (!all_finite(res.velocity)) {
    res.status = BimStatus::kNumericalFailure;
    res.message = "non-finite velocity";
  }
  return res;
}

}  // namespace capsim::fluid
