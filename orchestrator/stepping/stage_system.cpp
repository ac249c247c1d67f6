#include "orchestrator/stepping/stage_system.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <vector>

namespace capsim::orch {

Status WallFluidJacobian::check() const {
  const long n3 = 3L * nodes();
  if (M.rows() != M.cols()) return Status::failure("the mass matrix is not square");
  if (A.rows() != n3 || A.cols() != n3) return Status::failure("the near-field operator is not 3N x 3N");
  if (H.rows() != n3 || H.cols() != n3) return Status::failure("the wall tangent is not 3N x 3N");
  return Status::success();
}

AugmentedStageSystem::AugmentedStageSystem(WallFluidJacobian jacobian, LuOrdering ordering)
    : jac_(std::move(jacobian)), lu_(ordering) {}

Eigen::SparseMatrix<double> AugmentedStageSystem::matrix(double gamma_h) const {
  const int n = jac_.nodes(), n3 = 3 * n;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(n3 + jac_.A.nonZeros() + jac_.H.nonZeros() + 3 * jac_.M.nonZeros());
  for (int i = 0; i < n3; ++i) t.emplace_back(i, i, 1.0);
  for (int c = 0; c < jac_.A.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(jac_.A, c); it; ++it)
      t.emplace_back(it.row(), n3 + it.col(), -gamma_h * it.value());
  for (int c = 0; c < jac_.H.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(jac_.H, c); it; ++it)
      t.emplace_back(n3 + it.row(), it.col(), -it.value());
  for (int c = 0; c < jac_.M.outerSize(); ++c)  // M ⊗ I3 in node-major order
    for (Eigen::SparseMatrix<double>::InnerIterator it(jac_.M, c); it; ++it)
      for (int d = 0; d < 3; ++d) t.emplace_back(n3 + 3 * it.row() + d, n3 + 3 * it.col() + d, it.value());
  Eigen::SparseMatrix<double> K(2 * n3, 2 * n3);
  K.setFromTriplets(t.begin(), t.end());  // explicit zeros stay: one pattern for every γh
  return K;
}

Status AugmentedStageSystem::factor(double gamma_h) {
  const Eigen::SparseMatrix<double> K = matrix(gamma_h);
  nnz_ = K.nonZeros();
  if (!lu_.analysed())
    if (Status analysed = lu_.analyse(K); !analysed.ok()) return analysed;
  return lu_.factor(K);
}

Eigen::VectorXd AugmentedStageSystem::solve(const Eigen::VectorXd& r) const {
  const int n3 = 3 * jac_.nodes();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n3);
  b.head(n3) = r;
  return lu_.solve(b).head(n3);
}

namespace {
Eigen::SparseMatrix<double> kron_i3(const Eigen::SparseMatrix<double>& M) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(3 * M.nonZeros());
  for (int c = 0; c < M.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, c); it; ++it)
      for (int d = 0; d < 3; ++d) t.emplace_back(3 * it.row() + d, 3 * it.col() + d, it.value());
  Eigen::SparseMatrix<double> M3(3 * M.rows(), 3 * M.cols());
  M3.setFromTriplets(t.begin(), t.end());
  return M3;
}
}  // namespace

CondensedStageSystem::CondensedStageSystem(const WallFluidJacobian& jacobian, LuOrdering ordering)
    : A_(jacobian.A), H_(jacobian.H), lu_(ordering) {
  const Eigen::SparseMatrix<double> HA = H_ * A_, M3 = kron_i3(jacobian.M);
  // Both on the union of their patterns, in the same order (a sum keeps explicit zeros), so
  // that M − γh H A is one array operation and its pattern the same for every γh.
  HA_ = HA + 0.0 * M3;
  M3_ = M3 + 0.0 * HA;
  HA_.makeCompressed();
  M3_.makeCompressed();
}

Status CondensedStageSystem::factor(double gamma_h) {
  Eigen::SparseMatrix<double> K = M3_;
  Eigen::Map<Eigen::VectorXd>(K.valuePtr(), K.nonZeros()) -=
      gamma_h * Eigen::Map<const Eigen::VectorXd>(HA_.valuePtr(), HA_.nonZeros());
  gamma_h_ = gamma_h;
  if (!lu_.analysed())
    if (Status analysed = lu_.analyse(K); !analysed.ok()) return analysed;
  return lu_.factor(K);
}

Eigen::VectorXd CondensedStageSystem::solve(const Eigen::VectorXd& r) const {
  const Eigen::VectorXd f = lu_.solve(H_ * r);
  return r + gamma_h_ * (A_ * f);
}

LocalStageSystem::LocalStageSystem(const WallFluidJacobian& jacobian, double scale)
    : H_(jacobian.H), ginv_(3 * jacobian.nodes()) {
  for (int i = 0; i < jacobian.nodes(); ++i) {
    const double d = jacobian.M.col(i).sum();  // the lumped (row-sum) mass; M is symmetric
    double a = 0.0;
    for (int c = 0; c < 3; ++c) a -= jacobian.A.coeff(3 * i + c, 3 * i + c) / 3.0;
    ginv_.segment<3>(3 * i).setConstant(a > 0.0 ? d / (scale * a) : -1.0);
  }
  // No self block (a fluid whose velocity does not depend on q, the free-flow stub): W_loc's
  // rows vanish there, to round-off, with a weight 1e16 times the largest of the others.
  const double big = 1e16 * std::max(1.0, ginv_.maxCoeff());
  for (double& v : ginv_)
    if (v < 0.0) v = big;
  H_ = H_ + Eigen::SparseMatrix<double>(Eigen::VectorXd::Zero(H_.rows()).asDiagonal());  // the diagonal in the pattern
  H_.makeCompressed();
}

Status LocalStageSystem::factor(double gamma_h) {
  Eigen::SparseMatrix<double> K = gamma_h * H_;
  K.diagonal() += ginv_;
  if (!analysed_) ldlt_.analyzePattern(K), analysed_ = true;
  ldlt_.factorize(K);
  if (ldlt_.info() != Eigen::Success)
    return Status::failure("the local stage matrix G⁻¹ + γh H could not be factorised (singular)");
  return Status::success();
}

Eigen::VectorXd LocalStageSystem::solve(const Eigen::VectorXd& r) const { return ldlt_.solve(ginv_.cwiseProduct(r)); }

Eigen::Matrix3d best_rotation(const geo::Points& X0, const geo::Points& X) {
  const Eigen::RowVector3d c0 = X0.colwise().mean(), c = X.colwise().mean();
  const Eigen::Matrix3d C = (X.rowwise() - c).transpose() * (X0.rowwise() - c0);  // Σ y x0ᵀ
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::VectorXd RotatedStageSystem::solve(const Eigen::VectorXd& r) const {
  const Eigen::Index n = r.size() / 3;
  // Node-major vectors as 3×N column blocks: R̂ᵀ r is Rᵀ times each node's triple.
  Eigen::VectorXd back(r.size());
  Eigen::Map<Eigen::Matrix3Xd>(back.data(), 3, n) = R_.transpose() * Eigen::Map<const Eigen::Matrix3Xd>(r.data(), 3, n);
  const Eigen::VectorXd k = base_.solve(back);
  Eigen::VectorXd out(r.size());
  Eigen::Map<Eigen::Matrix3Xd>(out.data(), 3, n) = R_ * Eigen::Map<const Eigen::Matrix3Xd>(k.data(), 3, n);
  return out;
}

Status DenseStageSystem::factor(double gamma_h) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(W_.rows(), W_.cols()) - gamma_h * W_;
  plu_.compute(A);
  return std::abs(plu_.determinant()) > 0 ? Status::success() : Status::failure("singular stage matrix");
}

Eigen::VectorXd DenseStageSystem::solve(const Eigen::VectorXd& r) const { return plu_.solve(r); }

}  // namespace capsim::orch
