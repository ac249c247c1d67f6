#include "orchestrator/stepping/sparse_lu.hpp"

#include <umfpack.h>

namespace capsim::orch {

namespace {
void controls(LuOrdering ordering, double* control) {
  umfpack_di_defaults(control);
  control[UMFPACK_ORDERING] = ordering == LuOrdering::kMetis     ? UMFPACK_ORDERING_METIS
                              : ordering == LuOrdering::kCholmod ? UMFPACK_ORDERING_CHOLMOD
                                                                 : UMFPACK_ORDERING_AMD;
}
}  // namespace

SparseLu::~SparseLu() { release(); }

void SparseLu::release() {
  if (numeric_) umfpack_di_free_numeric(&numeric_);
  if (symbolic_) umfpack_di_free_symbolic(&symbolic_);
  numeric_ = symbolic_ = nullptr;
}

Status SparseLu::analyse(const Eigen::SparseMatrix<double>& K) {
  release();
  K_ = K;
  K_.makeCompressed();
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  controls(ordering_, control);
  const int n = static_cast<int>(K_.rows());
  // Ax = nullptr: the analysis sees the pattern only (header: why).
  const int rc = umfpack_di_symbolic(n, n, K_.outerIndexPtr(), K_.innerIndexPtr(), nullptr, &symbolic_, control, info);
  if (rc != UMFPACK_OK) {
    symbolic_ = nullptr;
    return Status::failure("UMFPACK's symbolic analysis failed (status " + std::to_string(rc) + ")");
  }
  return Status::success();
}

Status SparseLu::factor(const Eigen::SparseMatrix<double>& K) {
  if (!symbolic_) return Status::failure("SparseLu::factor before analyse");
  K_ = K;
  K_.makeCompressed();
  if (numeric_) umfpack_di_free_numeric(&numeric_);
  numeric_ = nullptr;
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  controls(ordering_, control);
  const int rc =
      umfpack_di_numeric(K_.outerIndexPtr(), K_.innerIndexPtr(), K_.valuePtr(), symbolic_, &numeric_, control, info);
  if (rc != UMFPACK_OK) {
    if (numeric_) umfpack_di_free_numeric(&numeric_);
    numeric_ = nullptr;
    return Status::failure(rc == UMFPACK_WARNING_singular_matrix
                               ? "the stage matrix is singular"
                               : "UMFPACK's factorisation failed (status " + std::to_string(rc) + ")");
  }
  lu_nonzeros_ = static_cast<long>(info[UMFPACK_LNZ] + info[UMFPACK_UNZ]);
  factor_bytes_ = info[UMFPACK_NUMERIC_SIZE] * info[UMFPACK_SIZE_OF_UNIT];
  return Status::success();
}

Eigen::VectorXd SparseLu::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x(b.size());
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  controls(ordering_, control);
  umfpack_di_solve(UMFPACK_A, K_.outerIndexPtr(), K_.innerIndexPtr(), K_.valuePtr(), x.data(), b.data(), numeric_,
                   control, info);
  return x;
}

}  // namespace capsim::orch
