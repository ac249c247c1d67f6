// One sparse LU of a square matrix through UMFPACK's C interface (SuiteSparse), for the
// W-methods' stage systems (stage_system.hpp). Why not Eigen's UmfPackLU: the analysis is kept
// apart from the numeric factorisation here, so that a refactorisation for a new step h (same
// pattern, new values) costs only the numeric part, and the analysis reads the PATTERN only, so
// that the factors depend on the matrix's values alone and not on which values an earlier
// factorisation saw (a resumed run, which analyses anew, takes bit-identical steps). It also
// reports what the factors cost (their nonzeros and bytes: bench/orchestrator/stage_cost.cpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

#include "orchestrator/outputs/status.hpp"

namespace capsim::orch {

/// UMFPACK's fill-reducing column orderings (Control[UMFPACK_ORDERING]).
enum class LuOrdering { kAmd, kMetis, kCholmod };

class SparseLu {
 public:
  explicit SparseLu(LuOrdering ordering = LuOrdering::kAmd) : ordering_(ordering) {}
  ~SparseLu();
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  /// Symbolic analysis of K's pattern (column-major, compressed): success or why it failed.
  [[nodiscard]] Status analyse(const Eigen::SparseMatrix<double>& K);
  /// Numeric LU of K, whose pattern is the one analysed. Success or why it failed (singular).
  [[nodiscard]] Status factor(const Eigen::SparseMatrix<double>& K);
  /// x of K x = b with the last factorisation.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  bool analysed() const { return symbolic_ != nullptr; }
  /// Nonzeros of L + U and the bytes of UMFPACK's numeric object (the factors' memory).
  long lu_nonzeros() const { return lu_nonzeros_; }
  double factor_bytes() const { return factor_bytes_; }

 private:
  void release();
  LuOrdering ordering_;
  void* symbolic_ = nullptr;
  void* numeric_ = nullptr;
  Eigen::SparseMatrix<double> K_;  // the factorised matrix (UMFPACK's solve reads it)
  long lu_nonzeros_ = 0;
  double factor_bytes_ = 0.0;
};

}  // namespace capsim::orch
