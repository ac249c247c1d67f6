#include "shell_solver/rotation_tangent.hpp"

#include <algorithm>

#include "shell_solver/sparse/block_jacobi_cg.hpp"

namespace capsim::wall {

namespace {
// CG's relative residual and iteration cap. 1e-10 keeps the inexact-Newton term (≤ 1e-10 of the
// increment) far below the quadratic one down to the 1e-8 increments of the Newton tolerance;
// the cap is ~10× the iterations measured at α = 0.01, s = 5 (21–27,
// bench/wall/bench_shell_wall.cpp), past which the Cholesky factor is the cheaper way.
constexpr double kCgTolerance = 1e-10;
constexpr int kCgMaxIterations = 300;
}  // namespace

RotationTangent::RotationTangent(const geo::Triangles& T, int n) : T_(T) {
  const Eigen::Index ne = T.rows();
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(ne) * 36);
  for (Eigen::Index e = 0; e < ne; ++e)
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 2; ++i)
        for (int b = 0; b < 3; ++b)
          for (int j = 0; j < 2; ++j) trip.emplace_back(2 * T(e, a) + i, 2 * T(e, b) + j, 0.0);
  K_.resize(2 * n, 2 * n);
  K_.setFromTriplets(trip.begin(), trip.end());
  K_.makeCompressed();
  const int* outer = K_.outerIndexPtr();
  const int* inner = K_.innerIndexPtr();
  slot_.resize(trip.size());
  for (size_t k = 0; k < trip.size(); ++k) {
    const int c = trip[k].col();
    slot_[k] = static_cast<int>(std::lower_bound(inner + outer[c], inner + outer[c + 1], trip[k].row()) - inner);
  }
}

void RotationTangent::assemble(const std::vector<Mitc3RotationResponse>& el, Eigen::VectorXd& R, bool with_tangent) {
  R.setZero(K_.rows());
  double* value = K_.valuePtr();
  if (with_tangent) std::fill(value, value + K_.nonZeros(), 0.0);
  for (size_t e = 0; e < el.size(); ++e) {
    const Mitc3RotationResponse& r = el[e];
    for (int a = 0; a < 3; ++a) R.segment<2>(2 * T_(e, a)) += r.gradient.segment<2>(5 * a + 3);
    if (!with_tangent) continue;
    const int* s = slot_.data() + 36 * e;
    for (int row = 0; row < 6; ++row)
      for (int col = 0; col < 6; ++col) value[*s++] += r.hessian(row, col);
  }
}

double RotationTangent::max_diagonal() const { return K_.diagonal().cwiseAbs().maxCoeff(); }

std::string RotationTangent::solve(const Eigen::VectorXd& R, bool direct, Eigen::MatrixXd& dth, double& shift) {
  shift = 0.0;
  cg_iterations_ = 0;
  if (!direct) {
    Eigen::VectorXd x;
    const BlockJacobiCgResult cg = solve_block_jacobi_cg(K_, -R, kCgTolerance, kCgMaxIterations, x);
    if (cg.status == BlockJacobiCgResult::Status::kConverged) {
      cg_iterations_ = cg.iterations;
      dth = x;
      return {};
    }
  }
  if (!cholesky_.analysed()) {
    const SparseStatus s = cholesky_.analyse(K_);
    if (!s.ok()) return "rotation tangent analysis failed: " + s.message;
  }
  SparseStatus s = cholesky_.factorize(K_);
  const double diag = max_diagonal();
  while (s.code == SparseStatus::Code::kNotPositiveDefinite && shift < 1e6 * diag) {
    shift = shift == 0.0 ? 1e-4 * diag : 10.0 * shift;
    Eigen::SparseMatrix<double> Ks = K_;
    for (int k = 0; k < Ks.cols(); ++k) Ks.coeffRef(k, k) += shift;  // the diagonal is in the pattern
    s = cholesky_.factorize(Ks);
  }
  if (s.ok()) s = cholesky_.solve(-R, dth);
  if (!s.ok()) return "rotation tangent solve failed: " + s.message;
  return {};
}

}  // namespace capsim::wall
