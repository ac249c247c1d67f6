// CHOLMOD wrapper. The factorisation is simplicial: the P1 mass matrices (≤ 7 entries a row)
// gain nothing from supernodes, and a simplicial factor uses no BLAS threads, so results do
// not depend on the thread count. A simplicial LDLᵀ accepts negative pivots, so positivity of
// D is checked here in addition to CHOLMOD's own NOT_POSDEF status.
#include "shell_solver/sparse/cholmod_solver.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace capsim::wall {

const char* to_string(SparseStatus::Code code) {
  using C = SparseStatus::Code;
  switch (code) {
    case C::kOk:
      return "ok";
    case C::kNotPositiveDefinite:
      return "not-positive-definite";
    case C::kSmallDiagonal:
      return "small-diagonal";
    case C::kOutOfMemory:
      return "out-of-memory";
    case C::kTooLarge:
      return "too-large";
    case C::kInvalid:
      return "invalid";
    case C::kNotInstalled:
      return "not-installed";
    case C::kGpuProblem:
      return "gpu-problem";
    case C::kNotAnalysed:
      return "not-analysed";
    case C::kUnknown:
      return "unknown";
  }
  return "unknown";
}

SparseStatus map_cholmod_status(int status, const char* where) {
  using C = SparseStatus::Code;
  SparseStatus s;
  s.cholmod_status = status;
  const char* what = nullptr;
  switch (status) {
    case CHOLMOD_OK:
      s.code = C::kOk;
      return s;
    case CHOLMOD_NOT_POSDEF:
      s.code = C::kNotPositiveDefinite;
      what = "matrix not positive definite";
      break;
    case CHOLMOD_DSMALL:
      s.code = C::kSmallDiagonal;
      what = "pivot below the bound";
      break;
    case CHOLMOD_OUT_OF_MEMORY:
      s.code = C::kOutOfMemory;
      what = "out of memory";
      break;
    case CHOLMOD_TOO_LARGE:
      s.code = C::kTooLarge;
      what = "integer overflow (problem too large)";
      break;
    case CHOLMOD_INVALID:
      s.code = C::kInvalid;
      what = "invalid input";
      break;
    case CHOLMOD_NOT_INSTALLED:
      s.code = C::kNotInstalled;
      what = "method not installed";
      break;
    case CHOLMOD_GPU_PROBLEM:
      s.code = C::kGpuProblem;
      what = "GPU failure";
      break;
    default:
      s.code = C::kUnknown;
      what = "unknown CHOLMOD status";
      break;
  }
  s.message = std::string(where) + ": " + what + " (CHOLMOD status " + std::to_string(status) + ")";
  return s;
}

struct CholmodSolver::Impl {
  cholmod_common c;
  cholmod_factor* L = nullptr;
  int n = 0;
  std::vector<int> col_ptr, row_ind;
  bool factorized = false;

  Impl() {
    cholmod_start(&c);
    c.print = 0;  // statuses are reported through SparseStatus, never printed
    c.error_handler = nullptr;
    c.supernodal = CHOLMOD_SIMPLICIAL;
  }
  ~Impl() {
    if (L) cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
  }

  cholmod_sparse view(const double* x) {
    cholmod_sparse A;
    std::memset(&A, 0, sizeof(A));
    A.nrow = A.ncol = static_cast<size_t>(n);
    A.nzmax = row_ind.size();
    A.p = col_ptr.data();
    A.i = row_ind.data();
    A.x = const_cast<double*>(x);
    A.stype = 1;
    A.itype = CHOLMOD_INT;
    A.xtype = x ? CHOLMOD_REAL : CHOLMOD_PATTERN;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = 1;
    A.packed = 1;
    return A;
  }
};

CholmodSolver::CholmodSolver() : impl_(std::make_unique<Impl>()) {}
CholmodSolver::~CholmodSolver() = default;

int CholmodSolver::size() const { return impl_->n; }
bool CholmodSolver::analysed() const { return impl_->L != nullptr; }
bool CholmodSolver::factorized() const { return impl_->factorized; }

SparseStatus CholmodSolver::analyse(int n, const int* col_ptr, const int* row_ind) {
  Impl& m = *impl_;
  if (m.L) cholmod_free_factor(&m.L, &m.c);
  m.factorized = false;
  if (n < 0 || !col_ptr || (n > 0 && !row_ind)) {
    return map_cholmod_status(CHOLMOD_INVALID, "CholmodSolver::analyse");
  }
  m.n = n;
  m.col_ptr.assign(col_ptr, col_ptr + n + 1);
  m.row_ind.assign(row_ind, row_ind + col_ptr[n]);
  for (int j = 0; j < n; ++j) {  // CHOLMOD wants sorted columns; reject anything else
    for (int k = m.col_ptr[j]; k < m.col_ptr[j + 1]; ++k) {
      if (m.row_ind[k] < 0 || m.row_ind[k] >= n || (k > m.col_ptr[j] && m.row_ind[k] <= m.row_ind[k - 1])) {
        SparseStatus s = map_cholmod_status(CHOLMOD_INVALID, "CholmodSolver::analyse");
        s.message += ": row indices must be in range and strictly increasing in each column";
        return s;
      }
    }
  }
  cholmod_sparse A = m.view(nullptr);
  m.c.status = CHOLMOD_OK;
  m.L = cholmod_analyze(&A, &m.c);
  SparseStatus s = map_cholmod_status(m.c.status, "cholmod_analyze");
  if (!m.L && s.ok()) s = map_cholmod_status(CHOLMOD_INVALID, "cholmod_analyze");
  if (!s.ok() && m.L) cholmod_free_factor(&m.L, &m.c);
  return s;
}

SparseStatus CholmodSolver::analyse(const Eigen::SparseMatrix<double>& A) {
  if (!A.isCompressed() || A.rows() != A.cols()) {
    return map_cholmod_status(CHOLMOD_INVALID, "CholmodSolver::analyse (square compressed matrix needed)");
  }
  return analyse(static_cast<int>(A.rows()), A.outerIndexPtr(), A.innerIndexPtr());
}

SparseStatus CholmodSolver::factorize(const double* x) {
  Impl& m = *impl_;
  m.factorized = false;
  if (!m.L) {
    SparseStatus s;
    s.code = SparseStatus::Code::kNotAnalysed;
    s.message = "CholmodSolver::factorize: analyse() first";
    return s;
  }
  cholmod_sparse A = m.view(x);
  m.c.status = CHOLMOD_OK;
  cholmod_factorize(&A, m.L, &m.c);
  SparseStatus s = map_cholmod_status(m.c.status, "cholmod_factorize");
  if (s.code == SparseStatus::Code::kNotPositiveDefinite) {
    s.message += ", leading minor of order " + std::to_string(m.L->minor + 1) + " is not positive";
    return s;
  }
  if (!s.ok()) return s;
  // Simplicial LDLᵀ: D(j) is the first entry of column j; LLᵀ: the diagonal of L.
  if (!m.L->is_super) {
    const int* Lp = static_cast<const int*>(m.L->p);
    const double* Lx = static_cast<const double*>(m.L->x);
    for (int j = 0; j < m.n; ++j) {
      const double d = Lx[Lp[j]];
      if (!(d > 0.0)) {  // also catches NaN
        s = map_cholmod_status(CHOLMOD_NOT_POSDEF, "cholmod_factorize");
        s.message += ", pivot " + std::to_string(j) + " = " + std::to_string(d);
        return s;
      }
    }
  }
  m.factorized = true;
  return s;
}

SparseStatus CholmodSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  const Impl& m = *impl_;
  const bool same = m.L && A.isCompressed() && A.rows() == m.n && A.cols() == m.n &&
                    static_cast<size_t>(A.nonZeros()) == m.row_ind.size() &&
                    std::equal(m.col_ptr.begin(), m.col_ptr.end(), A.outerIndexPtr()) &&
                    std::equal(m.row_ind.begin(), m.row_ind.end(), A.innerIndexPtr());
  if (!same) {
    impl_->factorized = false;
    SparseStatus s;
    s.code = SparseStatus::Code::kNotAnalysed;
    s.message = "CholmodSolver::factorize: matrix pattern differs from the analysed one";
    return s;
  }
  return factorize(A.valuePtr());
}

SparseStatus CholmodSolver::solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) {
  Impl& m = *impl_;
  if (!m.factorized) {
    SparseStatus s;
    s.code = SparseStatus::Code::kNotAnalysed;
    s.message = "CholmodSolver::solve: no valid factorisation";
    return s;
  }
  if (B.rows() != m.n) return map_cholmod_status(CHOLMOD_INVALID, "CholmodSolver::solve (B has wrong rows)");
  cholmod_dense b;
  std::memset(&b, 0, sizeof(b));
  b.nrow = static_cast<size_t>(B.rows());
  b.ncol = static_cast<size_t>(B.cols());
  b.nzmax = b.nrow * b.ncol;
  b.d = b.nrow;
  b.x = const_cast<double*>(B.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  m.c.status = CHOLMOD_OK;
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, m.L, &b, &m.c);
  SparseStatus s = map_cholmod_status(m.c.status, "cholmod_solve");
  if (x && s.ok()) {
    X = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), B.rows(), B.cols());
  } else if (s.ok()) {
    s = map_cholmod_status(CHOLMOD_INVALID, "cholmod_solve");
  }
  if (x) cholmod_free_dense(&x, &m.c);
  return s;
}

}  // namespace capsim::wall
