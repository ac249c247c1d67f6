// Membrane wall on P1 or P2 triangles: per-element energy, exact gradient and tensions
// (elements/p1_membrane, p2_membrane), assembled in a fixed order, then M q = ∂W/∂x with the
// consistent mass of the current surface (mass_matrix, CHOLMOD with the analysis done once in
// the constructor) or, P1 only, a lumped one. Three right-hand sides, one scalar M.
#include "shell_solver/membrane_solver.hpp"

#include <cmath>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "geometry/quadrature/dunavant.hpp"
#include "shell_solver/elements/p1_membrane.hpp"
#include "shell_solver/elements/p2_membrane.hpp"
#include "shell_solver/mass_matrix.hpp"
#include "shell_solver/parallel_thresholds.hpp"
#include "shell_solver/sparse/cholmod_solver.hpp"

namespace capsim::wall {

void MembraneOptions::validate() const {
  auto bad = [](const char* field, double value, const char* allowed) {
    std::ostringstream os;
    os << "MembraneOptions." << field << " = " << value << ": must be " << allowed;
    throw std::invalid_argument(os.str());
  };
  if (!(std::isfinite(shear_modulus) && shear_modulus > 0.0)) bad("shear_modulus", shear_modulus, "finite and > 0");
  if (law == Law::kSkalak && !(std::isfinite(skalak_c) && skalak_c > -0.5)) bad("skalak_c", skalak_c, "> -1/2");
  if (law == Law::kHooke && !(poisson > -1.0 && poisson < 1.0)) bad("poisson", poisson, "in (-1, 1)");
  if (law != Law::kNeoHookean && law != Law::kSkalak && law != Law::kHooke) {
    throw std::invalid_argument("MembraneOptions.law: unknown law");
  }
  if (wrinkling != Wrinkling::kNone && wrinkling != Wrinkling::kTensionField) {
    throw std::invalid_argument("MembraneOptions.wrinkling: unknown choice");
  }
  if (quadrature_degree < 4 || quadrature_degree > 6) {  // degree 2 leaves the P2 mass singular
    std::ostringstream os;
    os << "MembraneOptions.quadrature_degree = " << quadrature_degree << ": must be 4, 5 or 6";
    throw std::invalid_argument(os.str());
  }
  if (mass != MassMatrix::kConsistent && mass != MassMatrix::kRowSum && mass != MassMatrix::kVoronoi) {
    throw std::invalid_argument("MembraneOptions.mass: unknown choice");
  }
}

struct MembraneSolver::Impl {
  MembraneOptions options;
  MembraneLaw law;
  geo::Triangles T;
  int n = 0;
  int order = 1;
  int k = 3;                       // nodes per element
  std::vector<P1Reference> refs;   // order 1
  std::vector<P2Reference> refs2;  // order 2
  const geo::TriangleRule* rule = nullptr;
  geo::NodeIncidence incidence;  // in element order: fixed-order gathers
  mutable std::mutex mutex;
  mutable std::optional<LoadSolver> load;  // M q = F, under `mutex`
};

MembraneSolver::MembraneSolver(const geo::Mesh& reference, const MembraneOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  const bool p1 = reference.order == 1 && reference.T.cols() == 3;
  const bool p2 = reference.order == 2 && reference.T.cols() == 6;
  if (!p1 && !p2) {
    throw std::invalid_argument("MembraneSolver: mesh must be P1 (order 1, 3 nodes) or P2 (order 2, 6 nodes)");
  }
  if (p2 && is_lumped(options.mass)) {
    throw std::invalid_argument(
        "MembraneOptions.mass: a diagonal mass is for P1 meshes only (P2 row sums vanish at vertices)");
  }
  if (reference.num_elements() == 0) throw std::invalid_argument("MembraneSolver: mesh has no element");
  Impl& m = *impl_;
  m.options = options;
  m.law = MembraneLaw{options.law, options.shear_modulus, options.skalak_c, options.poisson, options.wrinkling};
  m.T = reference.T;
  m.n = reference.num_nodes();
  m.order = reference.order;
  m.k = p1 ? 3 : 6;
  const int ne = reference.num_elements();
  for (int e = 0; e < ne; ++e) {
    for (int a = 0; a < m.k; ++a) {
      if (m.T(e, a) < 0 || m.T(e, a) >= m.n) throw std::invalid_argument("MembraneSolver: node index out of range");
    }
  }
  if (p1) {
    m.refs = make_p1_references(reference.X, m.T);
  } else {
    m.rule = &geo::dunavant(options.quadrature_degree);
    m.refs2 = make_p2_references(reference.X, m.T, *m.rule);
  }
  m.incidence = geo::NodeIncidence(m.T, m.n);
  for (int i = 0; i < m.n; ++i)  // a node no element uses has no mass
    if (m.incidence.count(i) == 0)
      throw std::invalid_argument("MembraneSolver: node " + std::to_string(i) + " belongs to no element");
  m.load.emplace(m.T, m.n, options.mass, m.rule, "MembraneSolver");
}

MembraneSolver::~MembraneSolver() = default;
MembraneSolver::MembraneSolver(MembraneSolver&&) noexcept = default;
MembraneSolver& MembraneSolver::operator=(MembraneSolver&&) noexcept = default;

const MembraneOptions& MembraneSolver::options() const { return impl_->options; }
int MembraneSolver::num_nodes() const { return impl_->n; }
int MembraneSolver::num_elements() const { return static_cast<int>(impl_->T.rows()); }

namespace {
/// The wall's compressed, wrinkled and slack area fractions and, under the relaxed energy, the
/// per-node fractions and crest directions (MembraneResult), in a fixed order.
template <class Impl, class Elements>
void compression_fields(const Impl& m, const Elements& el, MembraneResult& r) {
  double area = 0.0, compressed = 0.0, wrinkled = 0.0, slack = 0.0;
  for (const auto& x : el) {
    area += x.area;
    compressed += x.compression.compressed_area;
    wrinkled += x.compression.wrinkled_area;
    slack += x.compression.slack_area;
  }
  r.compressed_area_fraction = compressed / area;
  r.wrinkled_area_fraction = wrinkled / area;
  r.slack_area_fraction = slack / area;
  if (m.law.wrinkling == Wrinkling::kNone) return;
  r.node_wrinkled.setZero(m.n);
  r.node_slack.setZero(m.n);
  r.node_wrinkle_direction.setZero(m.n, 3);
  for (int i = 0; i < m.n; ++i) {
    double a = 0.0;
    Eigen::Matrix3d lines = Eigen::Matrix3d::Zero();  // Σ A_w d dᵀ: the mean of lines, not of signed vectors
    for (int s = m.incidence.offset[i]; s < m.incidence.offset[i + 1]; ++s) {
      const auto& x = el[m.incidence.element_local[s].first];
      a += x.area;
      r.node_wrinkled(i) += x.compression.wrinkled_area;
      r.node_slack(i) += x.compression.slack_area;
      lines += x.compression.wrinkled_area * x.compression.direction * x.compression.direction.transpose();
    }
    r.node_wrinkled(i) /= a;
    r.node_slack(i) /= a;
    if (lines.norm() > 0.0) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(lines);
      r.node_wrinkle_direction.row(i) = es.eigenvectors().col(2).transpose();
    }
  }
}
}  // namespace

MembraneResult MembraneSolver::evaluate(const geo::Points& X) const {
  const Impl& m = *impl_;
  if (X.rows() != m.n) {
    throw std::invalid_argument("MembraneSolver::evaluate: X has " + std::to_string(X.rows()) + " rows, the mesh " +
                                std::to_string(m.n) + " nodes");
  }
  MembraneResult r;
  auto fail = [&r](std::string message) {
    r.status = WallStatus::kNumericalFailure;
    r.message = std::move(message);
    return r;
  };
  if (!X.allFinite()) return fail("non-finite node positions");

  const int ne = static_cast<int>(m.T.rows());
  struct ElementOut {
    double energy = 0.0, tension_min = 0.0, tension_max = 0.0, area = 0.0;
    Eigen::Matrix<double, 3, 6> gradient;  // first k columns used
    CompressionSummary compression;
  };
  std::vector<ElementOut> el(ne);
  if (m.order == 1) {
#pragma omp parallel for schedule(static) if (ne >= kParallelMinMembraneElements)
    for (int e = 0; e < ne; ++e) {
      const P1MembraneResponse r1 = evaluate_p1_membrane(m.refs[e], m.law, X.row(m.T(e, 0)).transpose(),
                                                         X.row(m.T(e, 1)).transpose(), X.row(m.T(e, 2)).transpose());
      el[e] = {r1.energy, r1.tension_min, r1.tension_max, r1.area, {}, r1.compression};
      el[e].gradient.leftCols<3>() = r1.gradient;
    }
  } else {
#pragma omp parallel for schedule(static) if (ne >= kParallelMinP2MembraneElements)
    for (int e = 0; e < ne; ++e) {
      Eigen::Matrix<double, 3, 6> xe;
      for (int a = 0; a < 6; ++a) xe.col(a) = X.row(m.T(e, a)).transpose();
      const P2MembraneResponse r2 = evaluate_p2_membrane(m.refs2[e], m.law, xe);
      el[e] = {r2.energy, r2.tension_min, r2.tension_max, r2.area, r2.gradient, r2.compression};
    }
  }

  r.element_tension_min.resize(ne);
  r.element_tension_max.resize(ne);
  r.energy = 0.0;
  for (int e = 0; e < ne; ++e) {  // fixed order: thread-count independent sums
    const auto& x = el[e];
    if (!(x.area > 0.0) || !std::isfinite(x.energy) || !x.gradient.leftCols(m.k).allFinite() ||
        !std::isfinite(x.tension_min) || !std::isfinite(x.tension_max)) {
      return fail("degenerate or non-finite element " + std::to_string(e) + " (current area " + std::to_string(x.area) +
                  ")");
    }
    r.energy += x.energy;
    r.element_tension_min(e) = x.tension_min;
    r.element_tension_max(e) = x.tension_max;
  }
  r.tension_min = r.element_tension_min.minCoeff();
  r.tension_max = r.element_tension_max.maxCoeff();
  compression_fields(m, el, r);

  r.internal_force.setZero(m.n, 3);
  r.node_tension_min.setZero(m.n);
  r.node_tension_max.setZero(m.n);
#pragma omp parallel for schedule(static) if (m.n >= kParallelMinMembraneElements)
  for (int i = 0; i < m.n; ++i) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    double a = 0.0, tmin = 0.0, tmax = 0.0;
    for (int s = m.incidence.offset[i]; s < m.incidence.offset[i + 1]; ++s) {
      const auto [e, local] = m.incidence.element_local[s];
      const auto& x = el[e];
      f += x.gradient.col(local);
      a += x.area;
      tmin += x.area * x.tension_min;
      tmax += x.area * x.tension_max;
    }
    r.internal_force.row(i) = f.transpose();
    if (a > 0.0) {
      r.node_tension_min(i) = tmin / a;
      r.node_tension_max(i) = tmax / a;
    }
  }

  std::lock_guard<std::mutex> lock(m.mutex);
  if (const std::string err = m.load->solve(X, r.internal_force, r.load); !err.empty()) return fail(err);
  return r;
}

}  // namespace capsim::wall
