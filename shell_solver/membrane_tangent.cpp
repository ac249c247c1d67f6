#include "shell_solver/membrane_tangent.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>
#include <string>

#include "geometry/quadrature/dunavant.hpp"
#include "shell_solver/elements/p1_membrane.hpp"
#include "shell_solver/elements/p2_membrane.hpp"
#include "shell_solver/mass_matrix.hpp"

namespace capsim::wall {

struct MembraneTangent::Impl {
  MembraneOptions options;
  MembraneLaw law;
  geo::Triangles T;
  int n = 0, k = 3;
  std::vector<P1Reference> refs;
  std::vector<P2Reference> refs2;
  const geo::TriangleRule* rule = nullptr;
  // Node-pair pattern (CSR over rows, columns sorted) and per element the pair slot of (a, b).
  std::vector<int> row_ptr, col;
  std::vector<int> slots;  // #elements × k × k
  MassPattern mass_pattern;
};

namespace {
// The node pairs that share an element, CSR with sorted columns; slot of every (e, a, b).
void make_pattern(MembraneTangent::Impl& m) {
  const int ne = static_cast<int>(m.T.rows()), k = m.k;
  std::vector<std::vector<int>> nb(m.n);
  for (int e = 0; e < ne; ++e)
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) nb[m.T(e, a)].push_back(m.T(e, b));
  m.row_ptr.assign(m.n + 1, 0);
  for (int i = 0; i < m.n; ++i) {
    std::sort(nb[i].begin(), nb[i].end());
    nb[i].erase(std::unique(nb[i].begin(), nb[i].end()), nb[i].end());
    m.row_ptr[i + 1] = m.row_ptr[i] + static_cast<int>(nb[i].size());
    m.col.insert(m.col.end(), nb[i].begin(), nb[i].end());
  }
  m.slots.resize(static_cast<size_t>(ne) * k * k);
  for (int e = 0; e < ne; ++e)
    for (int a = 0; a < k; ++a) {
      const int i = m.T(e, a);
      for (int b = 0; b < k; ++b) {
        const auto first = m.col.begin() + m.row_ptr[i], last = m.col.begin() + m.row_ptr[i + 1];
        m.slots[(static_cast<size_t>(e) * k + a) * k + b] =
            static_cast<int>(std::lower_bound(first, last, m.T(e, b)) - m.col.begin());
      }
    }
}

// Element-level central differences of the exact element gradient, for the relaxed
// (tension-field) energy, whose Hessian the elements do not give: 2 × 3k gradients per element,
// step 1e-6 of the element's size (the gradient is C¹-smooth away from the taut/wrinkled limits).
template <int K, class Gradient>
Eigen::MatrixXd difference_tangent(Eigen::Matrix<double, 3, K> x, const Gradient& gradient) {
  double size = 0;
  for (int a = 1; a < K; ++a) size = std::max(size, (x.col(a) - x.col(0)).norm());
  const double eps = 1e-6 * size;
  Eigen::MatrixXd H(3 * K, 3 * K);
  for (int b = 0; b < K; ++b)
    for (int j = 0; j < 3; ++j) {
      const double keep = x(j, b);
      x(j, b) = keep + eps;
      const Eigen::Matrix<double, 3, K> gp = gradient(x);
      x(j, b) = keep - eps;
      const Eigen::Matrix<double, 3, K> gm = gradient(x);
      x(j, b) = keep;
      const Eigen::Matrix<double, 3, K> d = (gp - gm) / (2 * eps);
      for (int a = 0; a < K; ++a) H.block<3, 1>(3 * a, 3 * b + j) = d.col(a);
    }
  return 0.5 * (H + H.transpose());
}

NodeBlocks empty_blocks(const MembraneTangent::Impl& m, int block_size) {
  NodeBlocks out;
  out.block_size = block_size;
  out.col = m.col;
  out.row.resize(m.col.size());
  for (int i = 0; i < m.n; ++i) std::fill(out.row.begin() + m.row_ptr[i], out.row.begin() + m.row_ptr[i + 1], i);
  out.values.assign(m.col.size() * block_size, 0.0);
  return out;
}
}  // namespace

MembraneTangent::MembraneTangent(const geo::Mesh& reference, const MembraneOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  Impl& m = *impl_;
  m.options = options;
  m.law = MembraneLaw{options.law, options.shear_modulus, options.skalak_c, options.poisson, options.wrinkling};
  m.T = reference.T;
  m.n = reference.num_nodes();
  m.k = static_cast<int>(reference.T.cols());
  if (!((reference.order == 1 && m.k == 3) || (reference.order == 2 && m.k == 6)))
    throw std::invalid_argument("MembraneTangent: mesh must be P1 (3 nodes) or P2 (6 nodes)");
  const int ne = reference.num_elements();
  for (int e = 0; e < ne; ++e)
    for (int a = 0; a < m.k; ++a)
      if (m.T(e, a) < 0 || m.T(e, a) >= m.n) throw std::invalid_argument("MembraneTangent: node index out of range");
  if (m.k == 3) {
    m.refs = make_p1_references(reference.X, m.T);
  } else {
    m.rule = &geo::dunavant(options.quadrature_degree);
    m.refs2 = make_p2_references(reference.X, m.T, *m.rule);
  }
  make_pattern(m);
  m.mass_pattern = make_mass_pattern(m.T, m.n);
}

MembraneTangent::~MembraneTangent() = default;
MembraneTangent::MembraneTangent(MembraneTangent&&) noexcept = default;
MembraneTangent& MembraneTangent::operator=(MembraneTangent&&) noexcept = default;

namespace {
// The positive semi-definite part of a symmetric element Hessian: V max(Λ, 0) Vᵀ.
void keep_stable_part(Eigen::MatrixXd& He) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (He + He.transpose()));
  He = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
}
}  // namespace

NodeBlocks MembraneTangent::tangent(const geo::Points& X, bool stable_part) const {
  const Impl& m = *impl_;
  if (X.rows() != m.n)
    throw std::invalid_argument("MembraneTangent::tangent: X has " + std::to_string(X.rows()) + " rows");
  const int ne = static_cast<int>(m.T.rows()), k = m.k;
  std::vector<Eigen::MatrixXd> He(ne);
  const bool relaxed = m.law.wrinkling != Wrinkling::kNone;
#pragma omp parallel for schedule(static) if (ne >= 2048)
  for (int e = 0; e < ne; ++e) {
    if (!relaxed) continue;
    if (k == 3) {
      Eigen::Matrix3d xe;
      for (int a = 0; a < 3; ++a) xe.col(a) = X.row(m.T(e, a)).transpose();
      He[e] = difference_tangent<3>(xe, [&](const Eigen::Matrix3d& y) {
        return evaluate_p1_membrane(m.refs[e], m.law, y.col(0), y.col(1), y.col(2)).gradient;
      });
    } else {
      Eigen::Matrix<double, 3, 6> xe;
      for (int a = 0; a < 6; ++a) xe.col(a) = X.row(m.T(e, a)).transpose();
      He[e] = difference_tangent<6>(xe, [&](const Eigen::Matrix<double, 3, 6>& y) {
        return evaluate_p2_membrane(m.refs2[e], m.law, y).gradient;
      });
    }
  }
#pragma omp parallel for schedule(static) if (ne >= 2048)
  for (int e = 0; e < ne; ++e) {
    if (relaxed) continue;
    if (k == 3) {
      He[e] = p1_membrane_tangent(m.refs[e], m.law, X.row(m.T(e, 0)).transpose(), X.row(m.T(e, 1)).transpose(),
                                  X.row(m.T(e, 2)).transpose());
    } else {
      Eigen::Matrix<double, 3, 6> xe;
      for (int a = 0; a < 6; ++a) xe.col(a) = X.row(m.T(e, a)).transpose();
      He[e] = p2_membrane_tangent(m.refs2[e], m.law, xe);
    }
  }
  if (stable_part)
#pragma omp parallel for schedule(static) if (ne >= 2048)
    for (int e = 0; e < ne; ++e) keep_stable_part(He[e]);
  NodeBlocks out = empty_blocks(m, 9);
  for (int e = 0; e < ne; ++e)  // element order: thread-count independent sums
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) {
        double* B = &out.values[9 * static_cast<size_t>(m.slots[(static_cast<size_t>(e) * k + a) * k + b])];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) B[3 * i + j] += He[e](3 * a + i, 3 * b + j);
      }
  return out;
}

NodeBlocks MembraneTangent::mass(const geo::Points& X) const {
  const Impl& m = *impl_;
  if (X.rows() != m.n)
    throw std::invalid_argument("MembraneTangent::mass: X has " + std::to_string(X.rows()) + " rows");
  NodeBlocks out = empty_blocks(m, 1);
  if (is_lumped(m.options.mass)) {
    const Eigen::VectorXd d = assemble_diagonal_mass(m.options.mass, X, m.T);
    for (int i = 0; i < m.n; ++i) {
      const auto first = m.col.begin() + m.row_ptr[i], last = m.col.begin() + m.row_ptr[i + 1];
      out.values[std::lower_bound(first, last, i) - m.col.begin()] = d(i);
    }
    return out;
  }
  const MassPattern& p = m.mass_pattern;
  const std::vector<double> v =
      m.k == 3 ? assemble_consistent_mass(p, X, m.T) : assemble_consistent_mass_p2(p, X, m.T, *m.rule);
  // Upper-triangle CSC into the full symmetric node-pair storage.
  auto add = [&](int i, int j, double value) {
    const auto first = m.col.begin() + m.row_ptr[i], last = m.col.begin() + m.row_ptr[i + 1];
    out.values[std::lower_bound(first, last, j) - m.col.begin()] = value;
  };
  for (int j = 0; j < p.n; ++j)
    for (int q = p.col_ptr[j]; q < p.col_ptr[j + 1]; ++q) {
      const int i = p.row_ind[q];
      add(i, j, v[q]);
      if (i != j) add(j, i, v[q]);
    }
  return out;
}

}  // namespace capsim::wall
