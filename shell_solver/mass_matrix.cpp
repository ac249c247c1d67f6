#include "shell_solver/mass_matrix.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>

#include "geometry/quadrature/dunavant.hpp"
#include "shell_solver/elements/p2_membrane.hpp"

namespace capsim::wall {

namespace {

double triangle_area(const geo::Points& X, int a, int b, int c) {
  const Eigen::Vector3d x0 = X.row(a).transpose();
  const Eigen::Vector3d x1 = X.row(b).transpose();
  const Eigen::Vector3d x2 = X.row(c).transpose();
  return 0.5 * (x1 - x0).cross(x2 - x0).norm();
}

std::vector<double> element_areas(const geo::Points& X, const geo::Triangles& T) {
  const int ne = static_cast<int>(T.rows());
  std::vector<double> area(ne);
#pragma omp parallel for schedule(static) if (ne >= 4096)
  for (int e = 0; e < ne; ++e) area[e] = triangle_area(X, T(e, 0), T(e, 1), T(e, 2));
  return area;
}

}  // namespace

MassPattern make_mass_pattern(const geo::Triangles& T, int num_nodes) {
  const int k = static_cast<int>(T.cols());
  if (k != 3 && k != 6) throw std::invalid_argument("make_mass_pattern: T needs 3 or 6 columns");
  MassPattern p;
  p.n = num_nodes;
  p.nodes_per_element = k;
  // Column j holds rows i ≤ j: collect, sort, unique.
  std::vector<std::vector<int>> cols(num_nodes);
  const int ne = static_cast<int>(T.rows());
  for (int e = 0; e < ne; ++e) {
    for (int a = 0; a < k; ++a) {
      if (T(e, a) < 0 || T(e, a) >= num_nodes) {
        throw std::invalid_argument("make_mass_pattern: node index out of range");
      }
    }
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) {
        if (T(e, a) <= T(e, b)) cols[T(e, b)].push_back(T(e, a));
      }
    }
  }
  p.col_ptr.assign(num_nodes + 1, 0);
  for (int j = 0; j < num_nodes; ++j) {
    auto& c = cols[j];
    c.push_back(j);  // the diagonal, also for a node no element uses
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    p.col_ptr[j + 1] = p.col_ptr[j] + static_cast<int>(c.size());
  }
  p.row_ind.reserve(p.col_ptr[num_nodes]);
  for (int j = 0; j < num_nodes; ++j) p.row_ind.insert(p.row_ind.end(), cols[j].begin(), cols[j].end());

  auto slot = [&p](int i, int j) {
    if (i > j) std::swap(i, j);
    const auto first = p.row_ind.begin() + p.col_ptr[j];
    const auto last = p.row_ind.begin() + p.col_ptr[j + 1];
    return static_cast<int>(std::lower_bound(first, last, i) - p.row_ind.begin());
  };
  p.slots.resize(static_cast<size_t>(ne) * k * k);
  for (int e = 0; e < ne; ++e) {
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) p.slots[static_cast<size_t>(e) * k * k + k * a + b] = slot(T(e, a), T(e, b));
    }
  }
  return p;
}

std::vector<double> assemble_consistent_mass(const MassPattern& pattern, const geo::Points& X,
                                             const geo::Triangles& T) {
  if (X.rows() != pattern.n || pattern.nodes_per_element != 3 || T.cols() != 3 ||
      static_cast<size_t>(T.rows()) * 9 != pattern.slots.size()) {
    throw std::invalid_argument("assemble_consistent_mass: sizes do not match the P1 pattern");
  }
  const std::vector<double> area = element_areas(X, T);
  std::vector<double> values(pattern.nnz(), 0.0);
  for (int e = 0; e < static_cast<int>(area.size()); ++e) {
    for (int a = 0; a < 3; ++a) {
      for (int b = a; b < 3; ++b) values[pattern.slot(e, a, b)] += area[e] * (a == b ? 2.0 : 1.0) / 12.0;
    }
  }
  return values;
}

std::vector<double> assemble_consistent_mass_p2(const MassPattern& pattern, const geo::Points& X,
                                                const geo::Triangles& T, const geo::TriangleRule& rule) {
  if (X.rows() != pattern.n || pattern.nodes_per_element != 6 || T.cols() != 6 ||
      static_cast<size_t>(T.rows()) * 36 != pattern.slots.size()) {
    throw std::invalid_argument("assemble_consistent_mass_p2: sizes do not match the P2 pattern");
  }
  const int ne = static_cast<int>(T.rows());
  std::vector<Eigen::Matrix<double, 6, 6>> Me(ne);
#pragma omp parallel for schedule(static) if (ne >= 1024)
  for (int e = 0; e < ne; ++e) {
    Eigen::Matrix<double, 3, 6> x;
    for (int a = 0; a < 6; ++a) x.col(a) = X.row(T(e, a)).transpose();
    Me[e] = p2_mass(rule, x);
  }
  std::vector<double> values(pattern.nnz(), 0.0);
  for (int e = 0; e < ne; ++e) {
    for (int a = 0; a < 6; ++a) {
      for (int b = a; b < 6; ++b) values[pattern.slot(e, a, b)] += Me[e](a, b);
    }
  }
  return values;
}

Eigen::VectorXd assemble_lumped_mass(const geo::Points& X, const geo::Triangles& T) {
  const std::vector<double> area = element_areas(X, T);
  Eigen::VectorXd m = Eigen::VectorXd::Zero(X.rows());
  for (size_t e = 0; e < area.size(); ++e) {
    for (int k = 0; k < 3; ++k) m(T(e, k)) += area[e] / 3.0;
  }
  return m;
}

Eigen::VectorXd assemble_voronoi_mass(const geo::Points& X, const geo::Triangles& T) {
  const int ne = static_cast<int>(T.rows());
  std::vector<Eigen::Vector3d> part(ne);
#pragma omp parallel for schedule(static) if (ne >= 4096)
  for (int e = 0; e < ne; ++e) {
    const Eigen::Vector3d x[3] = {X.row(T(e, 0)).transpose(), X.row(T(e, 1)).transpose(), X.row(T(e, 2)).transpose()};
    const double area = 0.5 * (x[1] - x[0]).cross(x[2] - x[0]).norm();
    Eigen::Vector3d d;  // d(k) = (x_{k+1} − x_k)·(x_{k+2} − x_k), > 0 iff angle k is acute
    for (int k = 0; k < 3; ++k) d(k) = (x[(k + 1) % 3] - x[k]).dot(x[(k + 2) % 3] - x[k]);
    Eigen::Vector3d a;
    if (d.minCoeff() >= 0.0) {
      // cot of the angle at vertex k = d(k) / (2A); part of P: (|PR|² cot Q + |PQ|² cot R)/8.
      for (int k = 0; k < 3; ++k) {
        const int q = (k + 1) % 3, r = (k + 2) % 3;
        a(k) = ((x[k] - x[r]).squaredNorm() * d(q) + (x[k] - x[q]).squaredNorm() * d(r)) / (16.0 * area);
      }
    } else {
      for (int k = 0; k < 3; ++k) a(k) = d(k) < 0.0 ? 0.5 * area : 0.25 * area;
    }
    part[e] = a;
  }
  Eigen::VectorXd m = Eigen::VectorXd::Zero(X.rows());
  for (int e = 0; e < ne; ++e) {
    for (int k = 0; k < 3; ++k) m(T(e, k)) += part[e](k);
  }
  return m;
}

Eigen::VectorXd assemble_diagonal_mass(MassMatrix mass, const geo::Points& X, const geo::Triangles& T) {
  if (mass == MassMatrix::kVoronoi) return assemble_voronoi_mass(X, T);
  if (mass == MassMatrix::kRowSum) return assemble_lumped_mass(X, T);
  throw std::invalid_argument("assemble_diagonal_mass: the consistent mass is not diagonal");
}

LoadSolver::LoadSolver(const geo::Triangles& T, int num_nodes, MassMatrix mass, const geo::TriangleRule* p2_rule,
                       const std::string& owner)
    : T_(T), mass_(mass), p2_rule_(p2_rule) {
  if (is_lumped(mass_)) return;
  pattern_ = make_mass_pattern(T_, num_nodes);
  const SparseStatus s = cholmod_.analyse(num_nodes, pattern_.col_ptr.data(), pattern_.row_ind.data());
  if (!s.ok()) throw std::runtime_error(owner + ": " + s.message);
}

std::string LoadSolver::solve(const geo::Points& X, const geo::Points& F, geo::Points& q) {
  if (is_lumped(mass_)) {
    const Eigen::VectorXd ml = assemble_diagonal_mass(mass_, X, T_);
    if (!(ml.minCoeff() > 0.0)) return "lumped mass has a non-positive node area";
    q = F.array().colwise() / ml.array();
  } else {
    const std::vector<double> values = T_.cols() == 3 ? assemble_consistent_mass(pattern_, X, T_)
                                                      : assemble_consistent_mass_p2(pattern_, X, T_, *p2_rule_);
    const Eigen::MatrixXd rhs = F;  // column-major n×3
    Eigen::MatrixXd solution;
    SparseStatus s = cholmod_.factorize(values.data());
    if (s.ok()) s = cholmod_.solve(rhs, solution);
    if (!s.ok()) return "mass matrix solve failed: " + s.message;
    q = solution;
  }
  if (!q.allFinite()) return "non-finite load";
  return "";
}

Eigen::SparseMatrix<double> consistent_mass_matrix(const geo::Points& X, const geo::Triangles& T) {
  if (T.cols() == 6) {
    std::vector<Eigen::Triplet<double>> trip;
    const geo::TriangleRule& rule = geo::dunavant(6);
    for (int e = 0; e < T.rows(); ++e) {
      Eigen::Matrix<double, 3, 6> x;
      for (int a = 0; a < 6; ++a) x.col(a) = X.row(T(e, a)).transpose();
      const Eigen::Matrix<double, 6, 6> Me = p2_mass(rule, x);
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) trip.emplace_back(T(e, a), T(e, b), Me(a, b));
    }
    Eigen::SparseMatrix<double> M(X.rows(), X.rows());
    M.setFromTriplets(trip.begin(), trip.end());
    return M;
  }
  const std::vector<double> area = element_areas(X, T);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(9 * area.size());
  for (size_t e = 0; e < area.size(); ++e) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        trip.emplace_back(T(e, a), T(e, b), area[e] * (a == b ? 2.0 : 1.0) / 12.0);
      }
    }
  }
  Eigen::SparseMatrix<double> M(X.rows(), X.rows());
  M.setFromTriplets(trip.begin(), trip.end());
  return M;
}

}  // namespace capsim::wall
