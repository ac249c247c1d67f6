#include "shell_solver/benchmarks/sze_benchmarks.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "shell_solver/benchmarks/benchmark_grid.hpp"
#include "shell_solver/benchmarks/load_stepping.hpp"

namespace capsim::wall {
namespace {

using V3 = Eigen::Vector3d;
using benchmark_detail::Grid;
using benchmark_detail::make_grid;

// The published values hold at the published thickness only: the (t/t_ref)³ load scaling of
// --thickness keeps a linear bending response, not these geometrically nonlinear paths.
void drop_references_off_reference_thickness(NonlinearBenchmarkProblem& p, double t_ref) {
  if (std::abs(p.problem.thickness - t_ref) <= 1e-12 * t_ref) return;
  p.problem.reference = std::nan("");
  p.reference_path.clear();
}

}  // namespace

BenchmarkResult run_nonlinear_benchmark(const std::string& name, const BenchmarkOptions& o,
                                        const NonlinearBenchmarkProblem& p) {
  const auto t0 = std::chrono::steady_clock::now();
  const ShellModel& model = p.problem.model;
  BenchmarkResult r;
  r.name = name;
  r.n = o.n;
  r.thickness = p.problem.thickness;
  r.reference = p.problem.reference;
  r.element = "mitc3";
  r.dofs = p.problem.constraints.num_free();
  r.path_names = p.path_names;
  ShellConfiguration cur = ShellConfiguration::reference(model);
  LoadSteppingOptions ls;
  ls.steps = o.steps;
  // Dead load: λ times the fixed vector (solve_newton adds no load stiffness, exact here).
  const auto load_at = [&](double lambda) -> LoadFunction {
    return [f = Eigen::VectorXd(lambda * p.problem.load)](const ShellConfiguration&) { return f; };
  };
  const LoadSteppingResult s = follow_load_path(
      model, cur, p.problem.constraints, load_at,
      [&](double lambda, const ShellConfiguration& conf, const NewtonResult&) {
        PathPoint pt;
        pt.load_fraction = lambda;
        for (size_t i = 0; i < p.path_dofs.size(); ++i) {
          const int node = p.path_dofs[i] / 5, comp = p.path_dofs[i] % 5;
          pt.values.push_back(p.path_signs[i] * (conf.x(node, comp) - model.X(node, comp)));
        }
        for (const auto& row : p.reference_path)
          if (std::abs(row[0] - lambda) < 1e-12) pt.reference.assign(row.begin() + 1, row.end());
        r.path.push_back(pt);
      },
      ls);
  r.newton_iterations = s.newton_iterations;
  r.status = s.ok ? "ok" : s.message;
  const int node = p.problem.output_dof / 5, comp = p.problem.output_dof % 5;
  r.value = s.ok ? p.problem.output_sign * (cur.x(node, comp) - model.X(node, comp)) : std::nan("");
  r.normalized = r.value / r.reference;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

NonlinearBenchmarkProblem make_slit_annular_plate(const BenchmarkOptions& o) {
  o.validate();
  const double Ri = 6.0, Ro = 10.0, t_ref = 0.03, q_max = 0.8;
  NonlinearBenchmarkProblem out;
  BenchmarkProblem& p = out.problem;
  p.thickness = o.thickness > 0.0 ? o.thickness : t_ref;
  p.reference = 17.528;  // Sze, Liu & Lo 2004, W_B at q = q_max (ABAQUS S4R, 10×80 mesh)
  Mitc3Material mat{21.0e6, 0.0, p.thickness};
  mat.variant = Mitc3Variant::kMitc3;  // the nonlinear element is plain MITC3
  // ξ radial (R_i → R_o), η the angle θ/2π; the nodes at θ = 0 and θ = 2π are distinct (the slit).
  const Grid g{o.n, 8 * o.n};
  auto radial = [](double b) {
    const double th = 2.0 * std::numbers::pi * b;
    return V3(std::cos(th), std::sin(th), 0.0);
  };
  p.model = make_grid(
      g, [&](double a, double b) { return V3((Ri + a * (Ro - Ri)) * radial(b)); },
      [](double, double) { return V3::UnitZ(); }, [&](double, double b) { return radial(b); }, mat);
  p.constraints = DofConstraints(p.model.num_dofs());
  for (int i = 0; i <= g.n1; ++i)
    for (int k = 0; k < 5; ++k) p.constraints.fix(5 * g.node(i, 0) + k);
  // Vertical line force along the loaded edge θ = 2π, lumped by the trapezoidal rule (the
  // consistent load of a uniform line force on linear edges). Scaled by (t/t_ref)³ under
  // --thickness, which keeps a bending-dominated response at the same displacements.
  const double q = q_max * std::pow(p.thickness / t_ref, 3);
  p.load = Eigen::VectorXd::Zero(p.model.num_dofs());
  const double dr = (Ro - Ri) / g.n1;
  for (int i = 0; i <= g.n1; ++i) p.load(5 * g.node(i, g.n2) + 2) = q * dr * (i == 0 || i == g.n1 ? 0.5 : 1.0);
  const int A = g.node(0, g.n2), B = g.node(g.n1, g.n2);
  p.output_dof = 5 * B + 2;
  out.path_names = {"W_A", "W_B"};
  out.path_dofs = {5 * A + 2, 5 * B + 2};
  out.path_signs = {1.0, 1.0};
  // Sze, Liu & Lo 2004, slit annular plate table (S4R 10×80 mesh): q/q_max, W_A, W_B.
  out.reference_path = {{0.025, 1.305, 1.789}, {0.05, 2.455, 3.370},   {0.075, 3.435, 4.720}, {0.1, 4.277, 5.876},
                        {0.125, 5.007, 6.872}, {0.15, 5.649, 7.736},   {0.2, 6.725, 9.160},   {0.25, 7.602, 10.288},
                        {0.3, 8.340, 11.213},  {0.35, 8.974, 11.992},  {0.4, 9.529, 12.661},  {0.45, 10.023, 13.247},
                        {0.5, 10.468, 13.768}, {0.55, 10.876, 14.240}, {0.6, 11.257, 14.674}, {0.65, 11.620, 15.081},
                        {0.7, 11.970, 15.469}, {0.75, 12.310, 15.842}, {0.8, 12.642, 16.202}, {0.85, 12.966, 16.550},
                        {0.9, 13.282, 16.886}, {0.95, 13.590, 17.212}, {1.0, 13.891, 17.528}};
  drop_references_off_reference_thickness(out, t_ref);
  return out;
}

NonlinearBenchmarkProblem make_hemisphere_nonlinear(const BenchmarkOptions& o) {
  // The quarter model, symmetry constraints and unit loads (outward at A, inward at B, scaled
  // by (t/t_ref)³) of make_pinched_hemisphere, with the plain MITC3 element; P_max is the full
  // shell's point load, and A and B lie on the symmetry planes, so the quarter carries P_max/2.
  const double t_ref = 0.04, P_max = 400.0;
  BenchmarkOptions quarter = o;
  quarter.element = Mitc3Variant::kMitc3;
  NonlinearBenchmarkProblem out;
  out.problem = make_pinched_hemisphere(quarter);
  BenchmarkProblem& p = out.problem;
  p.load *= 0.5 * P_max;
  p.reference = 4.067;  // Sze, Liu & Lo 2004, outward u_A at P = P_max (ABAQUS S4R, 16×16 quarter mesh)
  const Grid g{o.n, o.n};
  const int A = g.node(0, 0), B = g.node(g.n1, 0);
  out.path_names = {"u_A", "minus_v_B"};
  out.path_dofs = {5 * A + 0, 5 * B + 1};
  out.path_signs = {1.0, -1.0};
  // Sze, Liu & Lo 2004, hemisphere table (S4R 16×16 quarter mesh): P/P_max, outward and
  // inward radial displacements of the load points.
  out.reference_path = {{0.05, 0.855, 0.955}, {0.1, 1.499, 1.840}, {0.15, 1.969, 2.604}, {0.2, 2.321, 3.261},
                        {0.25, 2.596, 3.833}, {0.3, 2.819, 4.339}, {0.35, 3.002, 4.790}, {0.4, 3.158, 5.196},
                        {0.45, 3.291, 5.565}, {0.5, 3.406, 5.902}, {0.55, 3.508, 6.212}, {0.6, 3.598, 6.497},
                        {0.65, 3.678, 6.761}, {0.7, 3.750, 7.006}, {0.75, 3.816, 7.234}, {0.8, 3.875, 7.448},
                        {0.85, 3.929, 7.647}, {0.9, 3.979, 7.835}, {0.95, 4.025, 8.011}, {1.0, 4.067, 8.178}};
  drop_references_off_reference_thickness(out, t_ref);
  return out;
}

BenchmarkResult run_slit_annular_plate(const BenchmarkOptions& o) {
  return run_nonlinear_benchmark("slit-annular-plate", o, make_slit_annular_plate(o));
}

BenchmarkResult run_hemisphere_nonlinear(const BenchmarkOptions& o) {
  return run_nonlinear_benchmark("hemisphere-nonlinear", o, make_hemisphere_nonlinear(o));
}

}  // namespace capsim::wall
