// Dense assembly of the wall's single layer (see dense_wall_operator.hpp).
#include "fluid_solver/walls/dense_wall_operator.hpp"

#include <numbers>
#include <vector>

#include "fluid_solver/element_map.hpp"

namespace capsim::fluid {

Eigen::MatrixXd dense_single_layer(const SurfaceQuadrature& pts, const geo::Triangles& T, const geo::TriangleRule& rule,
                                   const geo::Points& X, const NearField& nf) {
  const Eigen::Index nn = X.rows(), n3 = 3 * nn;
  const int G = pts.points_per_element();
  const PointArrays& p = pts.points();
  const std::vector<double>& w = pts.weights();
  std::vector<double> N(3 * G);
  for (int g = 0; g < G; ++g) shape_functions(1, rule.xi[g], rule.eta[g], &N[3 * g]);
  const double c = -1.0 / (8.0 * std::numbers::pi);
  // Column 3i + r of At is row 3i + r of A (contiguous per target in column-major storage).
  Eigen::MatrixXd At = Eigen::MatrixXd::Zero(n3, n3);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < nn; ++i) {
    double* row[3] = {At.col(3 * i).data(), At.col(3 * i + 1).data(), At.col(3 * i + 2).data()};
    const double x = X(i, 0), y = X(i, 1), z = X(i, 2);
    for (Eigen::Index e = 0; e < T.rows(); ++e)
      for (int g = 0; g < G; ++g) {
        const std::ptrdiff_t q = e * G + g;
        const double rx = p.x[q] - x, ry = p.y[q] - y, rz = p.z[q] - z;
        const double ri = 1.0 / std::sqrt(rx * rx + ry * ry + rz * rz), ri3 = ri * ri * ri;
        const double J[6] = {ri + rx * rx * ri3, ri + ry * ry * ri3, ri + rz * rz * ri3,
                             rx * ry * ri3,      ry * rz * ri3,      rx * rz * ri3};
        for (int l = 0; l < 3; ++l) {
          const double s = c * w[q] * N[3 * g + l];
          double* o0 = row[0] + 3 * T(e, l);
          double* o1 = row[1] + 3 * T(e, l);
          double* o2 = row[2] + 3 * T(e, l);
          o0[0] += s * J[0], o0[1] += s * J[3], o0[2] += s * J[5];
          o1[0] += s * J[3], o1[1] += s * J[1], o1[2] += s * J[4];
          o2[0] += s * J[5], o2[1] += s * J[4], o2[2] += s * J[2];
        }
      }
    for (const NearEntry& en : nf.target[i]) {  // accurate minus regular, symmetric blocks
      const auto& J = en.J;
      double* o0 = row[0] + 3 * en.node;
      double* o1 = row[1] + 3 * en.node;
      double* o2 = row[2] + 3 * en.node;
      o0[0] += c * J[0], o0[1] += c * J[3], o0[2] += c * J[5];
      o1[0] += c * J[3], o1[1] += c * J[1], o1[2] += c * J[4];
      o2[0] += c * J[5], o2[1] += c * J[4], o2[2] += c * J[2];
    }
  }
  At.transposeInPlace();
  return At;
}

}  // namespace capsim::fluid
