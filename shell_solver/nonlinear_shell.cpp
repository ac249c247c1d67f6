#include "shell_solver/nonlinear_shell.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace capsim::wall {

ShellConfiguration ShellConfiguration::reference(const ShellModel& model) {
  return ShellConfiguration{model.X, model.frames};
}

NonlinearAssembly assemble_mitc3_nonlinear(const ShellModel& model, const ShellConfiguration& cur) {
  model.validate();
  if (cur.x.rows() != model.X.rows() || cur.frames.size() != model.frames.size())
    throw std::logic_error("assemble_mitc3_nonlinear: configuration does not match the model");
  NonlinearAssembly out;
  out.internal_force = Eigen::VectorXd::Zero(model.num_dofs());
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(model.triangles.rows()) * 225);
  for (int e = 0; e < model.triangles.rows(); ++e) {
    Mitc3Geometry g;
    for (int a = 0; a < 3; ++a) {
      const int n = model.triangles(e, a);
      g.X[a] = cur.x.row(n).transpose();
      g.frame[a] = cur.frames[n];
    }
    const Mitc3NonlinearResponse r = mitc3_nonlinear(model.element(e), g, model.material);
    out.energy += r.energy;
    for (int a = 0; a < 3; ++a) {
      const int na = model.triangles(e, a);
      out.internal_force.segment<5>(5 * na) += r.gradient.segment<5>(5 * a);
      for (int b = 0; b < 3; ++b)
        for (int i = 0; i < 5; ++i)
          for (int j = 0; j < 5; ++j)
            trip.emplace_back(5 * na + i, 5 * model.triangles(e, b) + j, r.hessian(5 * a + i, 5 * b + j));
    }
  }
  out.tangent.resize(model.num_dofs(), model.num_dofs());
  out.tangent.setFromTriplets(trip.begin(), trip.end());
  out.tangent.makeCompressed();
  return out;
}

void apply_increment(ShellConfiguration& cur, const Eigen::VectorXd& dq) {
  if (dq.size() != 5 * cur.x.rows()) throw std::logic_error("apply_increment: size mismatch");
  for (int a = 0; a < cur.x.rows(); ++a) {
    cur.x.row(a) += dq.segment<3>(5 * a).transpose();
    DirectorFrame& f = cur.frames[a];
    f = rotate_frame(f, dq(5 * a + 3) * f.v1 + dq(5 * a + 4) * f.v2);
  }
}

void NewtonOptions::validate() const {
  if (!(tolerance > 0.0)) throw std::invalid_argument("NewtonOptions.tolerance must be > 0");
  if (max_iterations < 1) throw std::invalid_argument("NewtonOptions.max_iterations must be >= 1");
}

NewtonResult solve_newton(const ShellModel& model, ShellConfiguration& cur, const LoadFunction& load,
                          const DofConstraints& c, const NewtonOptions& o, CholmodSolver& solver) {
  o.validate();
  std::vector<int> map;
  const int nf = number_free_dofs(c, map);
  NewtonResult res;
  const double size = std::max(1.0, model.X.cwiseAbs().maxCoeff());
  double last_increment = 0.0;
  for (int it = 0; it <= o.max_iterations; ++it) {
    const NonlinearAssembly A = assemble_mitc3_nonlinear(model, cur);
    const Eigen::VectorXd f = load(cur);
    Eigen::VectorXd r(nf);
    double scale = 1e-300;
    for (size_t d = 0; d < map.size(); ++d)
      if (map[d] >= 0) r(map[d]) = A.internal_force(d) - f(d);
    for (size_t d = 0; d < map.size(); ++d)
      if (map[d] >= 0) scale = std::max({scale, std::abs(f(d)), std::abs(A.internal_force(d))});
    res.residual = r.lpNorm<Eigen::Infinity>() / scale;
    res.iterations = it;
    if (res.residual <= o.tolerance ||
        (it > 0 && last_increment <= o.increment_tolerance && res.residual <= 1e3 * o.tolerance)) {
      res.converged = true;
      return res;
    }
    if (it == o.max_iterations) break;
    const Eigen::SparseMatrix<double> Kf = restrict_upper(A.tangent, map, nf);
    if (!solver.analysed() || solver.size() != nf) {
      res.status = solver.analyse(Kf);
      if (!res.status.ok()) break;
    }
    res.status = solver.factorize(Kf);
    Eigen::MatrixXd X;
    if (res.status.code == SparseStatus::Code::kNotPositiveDefinite) {
      // Past a bifurcation the equilibrium path can be unstable (the rollup under a fixed-axis
      // moment loses stability out of its plane): the tangent is then indefinite but regular,
      // and Newton still converges on the symmetric path. CHOLMOD's simplicial LDLᵀ handles it.
      Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> ldlt(Kf);
      if (ldlt.info() != Eigen::Success) break;
      X = ldlt.solve(Eigen::VectorXd(-r));
      if (ldlt.info() != Eigen::Success || !X.allFinite()) break;
      res.status = SparseStatus{};
      ++res.indefinite_factorizations;
    } else {
      if (!res.status.ok()) break;
      res.status = solver.solve(-r, X);
      if (!res.status.ok()) break;
    }
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(model.num_dofs());
    for (size_t d = 0; d < map.size(); ++d)
      if (map[d] >= 0) dq(d) = X(map[d], 0);
    last_increment = 0.0;
    for (int a = 0; a < model.num_nodes(); ++a)
      last_increment = std::max({last_increment, dq.segment<3>(5 * a).lpNorm<Eigen::Infinity>() / size,
                                 dq.segment<2>(5 * a + 3).lpNorm<Eigen::Infinity>()});
    apply_increment(cur, dq);
  }
  res.message = res.status.ok() ? "Newton did not converge in " + std::to_string(o.max_iterations) + " iterations"
                                : "sparse solve failed: " + res.status.message;
  return res;
}

}  // namespace capsim::wall
