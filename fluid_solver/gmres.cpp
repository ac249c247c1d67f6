// Restarted GMRES (see gmres.hpp).
#include "fluid_solver/gmres.hpp"

#include <cmath>
#include <vector>

namespace capsim::fluid {

GmresReport gmres(const LinearOperator& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, const GmresOptions& o) {
  GmresReport rep;
  const Eigen::Index n = b.size();
  const double bnorm = b.norm();
  if (x.size() != n) x = Eigen::VectorXd::Zero(n);
  if (bnorm == 0.0) {
    x.setZero();
    rep.converged = true;
    return rep;
  }
  const int m = std::max(1, o.restart);
  Eigen::VectorXd r(n), w(n);
  std::vector<Eigen::VectorXd> V(m + 1, Eigen::VectorXd(n));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
  Eigen::VectorXd cs(m), sn(m), g(m + 1);

  A(x, w);
  r = b - w;
  double beta = r.norm();
  rep.residual = beta / bnorm;
  while (rep.iterations < o.max_iterations) {
    if (beta <= o.tolerance * bnorm) {
      rep.converged = true;
      break;
    }
    V[0] = r / beta;
    g.setZero();
    g(0) = beta;
    H.setZero();
    int k = 0;
    for (; k < m && rep.iterations < o.max_iterations; ++k) {
      if (o.deadline.expired()) {
        rep.deadline_exceeded = true;
        break;
      }
      A(V[k], w);
      ++rep.iterations;
      for (int j = 0; j <= k; ++j) {
        H(j, k) = w.dot(V[j]);
        w -= H(j, k) * V[j];
      }
      H(k + 1, k) = w.norm();
      if (H(k + 1, k) > 0) V[k + 1] = w / H(k + 1, k);
      for (int j = 0; j < k; ++j) {
        const double t = cs(j) * H(j, k) + sn(j) * H(j + 1, k);
        H(j + 1, k) = -sn(j) * H(j, k) + cs(j) * H(j + 1, k);
        H(j, k) = t;
      }
      const double den = std::hypot(H(k, k), H(k + 1, k));
      cs(k) = den > 0 ? H(k, k) / den : 1.0;
      sn(k) = den > 0 ? H(k + 1, k) / den : 0.0;
      H(k, k) = den;
      H(k + 1, k) = 0.0;
      g(k + 1) = -sn(k) * g(k);
      g(k) = cs(k) * g(k);
      if (std::abs(g(k + 1)) <= o.tolerance * bnorm || den == 0.0) {
        ++k;
        break;
      }
    }
    // x += V_k y with H(0:k, 0:k) y = g(0:k).
    if (rep.deadline_exceeded && k == 0) break;
    Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
    for (int j = 0; j < k; ++j) x += y(j) * V[j];
    if (std::abs(g(k)) <= o.tolerance * bnorm) {
      // Converged on the recurrence's residual (exact in exact arithmetic): skip one operator
      // application, the most expensive step of a boundary integral iteration.
      rep.residual = std::abs(g(k)) / bnorm;
      rep.converged = true;
      return rep;
    }
    if (rep.deadline_exceeded) {
      rep.residual = std::abs(g(k)) / bnorm;
      break;
    }
    A(x, w);
    r = b - w;
    beta = r.norm();
    rep.residual = beta / bnorm;
    if (!std::isfinite(beta)) {
      rep.message = "GMRES: non-finite residual";
      return rep;
    }
  }
  if (rep.deadline_exceeded) {
    rep.message = "GMRES: deadline passed after " + std::to_string(rep.iterations) + " iterations (relative residual " +
                  std::to_string(rep.residual) + ")";
    return rep;
  }
  if (beta <= o.tolerance * bnorm) rep.converged = true;
  if (!rep.converged)
    rep.message = "GMRES: relative residual " + std::to_string(rep.residual) + " after " +
                  std::to_string(rep.iterations) + " iterations";
  return rep;
}

}  // namespace capsim::fluid
