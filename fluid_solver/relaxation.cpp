// Relaxed fixed-point iteration (see relaxation.hpp).
#include "fluid_solver/relaxation.hpp"

#include <cmath>

namespace capsim::fluid {

RelaxationReport relax(const FixedPointMap& F, Eigen::VectorXd& v, const RelaxationOptions& o) {
  RelaxationReport rep;
  Eigen::VectorXd Fv(v.size()), dv(v.size());
  while (rep.iterations < o.max_iterations) {
    if (o.deadline.expired()) {
      rep.deadline_exceeded = true;
      rep.message = "relaxation: deadline passed after " + std::to_string(rep.iterations) + " iterations";
      return rep;
    }
    F(v, Fv);
    ++rep.iterations;
    dv = o.omega * (Fv - v);
    v += dv;
    rep.last_step = dv.size() ? dv.cwiseAbs().maxCoeff() : 0.0;
    rep.residual_norm = dv.norm() / o.omega;
    if (!std::isfinite(rep.last_step)) {
      rep.message = "relaxation: non-finite iterate";
      return rep;
    }
    if (rep.last_step < o.omega * o.tolerance) {
      rep.converged = true;
      return rep;
    }
  }
  rep.message =
      "relaxation: step " + std::to_string(rep.last_step) + " after " + std::to_string(rep.iterations) + " iterations";
  return rep;
}

}  // namespace capsim::fluid
