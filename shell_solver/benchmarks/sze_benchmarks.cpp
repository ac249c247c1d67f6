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
constexpr double kPi = std::numbers::pi;

// A dead load: λ times a fixed vector (no load stiffness, as solve_newton assumes).
std::function<LoadFunction(double)> dead_load(const Eigen::VectorXd& f_max) {
  return [f_max](double lambda) -> LoadFunction {
    return [f = Eigen::VectorXd(lambda * f_max)](const ShellConfiguration&) { return f; };
  };
}

// Run the path and fill the common fields of the result; `record` gives the path values.
BenchmarkResult run_path(const std::string& name, const BenchmarkOptions& o, const ShellModel& model,
                         const DofConstraints& c, const Eigen::VectorXd& f_max,
                         const std::function<std::vector<double>(const ShellConfiguration&)>& record,
                         std::chrono::steady_clock::time_point t0) {
  BenchmarkResult r;
  r.name = name;
  r.n = o.n;
  r.thickness = model.material.thickness;
  r.element = "mitc3";
  r.dofs = c.num_free();
  ShellConfiguration cur = ShellConfiguration::reference(model);
  LoadSteppingOptions ls;
  ls.steps = o.steps;
  const LoadSteppingResult s = follow_load_path(
      model, cur, c, dead_load(f_max),
      [&](double lambda, const ShellConfiguration& conf, const NewtonResult&) {
        PathPoint p;
        p.load_fraction = lambda;
        p.values = record(conf);
        r.path.push_back(p);
      },
      ls);
  r.newton_iterations = s.newton_iterations;
  r.status = s.ok ? "ok" : s.message;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

BenchmarkResult run_slit_annular_plate(const BenchmarkOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const double Ri = 6.0, Ro = 10.0, t_ref = 0.03, q_max = 0.8;
  Mitc3Material mat{21.0e6, 0.0, o.thickness > 0.0 ? o.thickness : t_ref};
  mat.variant = Mitc3Variant::kMitc3;  // the nonlinear element is plain MITC3
  // ξ radial (R_i → R_o), η the angle θ/2π; the nodes at θ = 0 and θ = 2π are distinct (the slit).
  const Grid g{o.n, 8 * o.n};
  auto radial = [](double b) { const double th = 2.0 * kPi * b; return V3(std::cos(th), std::sin(th), 0.0); };
  const ShellModel model = make_grid(
      g, [&](double a, double b) { return V3((Ri + a * (Ro - Ri)) * radial(b)); },
      [](double, double) { return V3::UnitZ(); }, [&](double, double b) { return radial(b); }, mat);
  DofConstraints c(model.num_dofs());
  for (int i = 0; i <= g.n1; ++i)
    for (int k = 0; k < 5; ++k) c.fix(5 * g.node(i, 0) + k);
  // Vertical line force along the loaded edge θ = 2π, lumped by the trapezoidal rule (exact
  // consistent load of a uniform line force on linear edges). Scaled by (t/t_ref)³ under
  // --thickness, which keeps a bending-dominated response at the same displacements.
  const double q = q_max * std::pow(mat.thickness / t_ref, 3);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.num_dofs());
  const double dr = (Ro - Ri) / g.n1;
  for (int i = 0; i <= g.n1; ++i) f(5 * g.node(i, g.n2) + 2) = q * dr * (i == 0 || i == g.n1 ? 0.5 : 1.0);
  const int A = g.node(0, g.n2), B = g.node(g.n1, g.n2);
  BenchmarkResult r = run_path(
      "slit-annular-plate", o, model, c, f,
      [&](const ShellConfiguration& s) {
        return std::vector<double>{s.x(A, 2) - model.X(A, 2), s.x(B, 2) - model.X(B, 2)};
      },
      t0);
  r.path_names = {"W_A", "W_B"};
  r.reference = 17.528;  // Sze, Liu & Lo 2004, W_B at P = P_max (ABAQUS S4R, 6×30 mesh)
  r.value = r.status == "ok" ? r.path.back().values[1] : std::nan("");
  r.normalized = r.value / r.reference;
  return r;
}

BenchmarkResult run_hemisphere_nonlinear(const BenchmarkOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const double R = 10.0, t_ref = 0.04, lat_max = 72.0 * kPi / 180.0, P_max = 400.0;
  Mitc3Material mat{6.825e7, 0.3, o.thickness > 0.0 ? o.thickness : t_ref};
  mat.variant = Mitc3Variant::kMitc3;
  // Quarter as make_pinched_hemisphere: azimuth ψ ∈ [0, 90°] (ξ), latitude [0, 72°] (η).
  const Grid g{o.n, o.n};
  auto dir = [&](double a, double b) {
    const double psi = a * kPi / 2, lam = b * lat_max;
    return V3(std::cos(lam) * std::cos(psi), std::cos(lam) * std::sin(psi), std::sin(lam));
  };
  const ShellModel model = make_grid(
      g, [&](double a, double b) { return V3(R * dir(a, b)); }, dir,
      [&](double a, double) { const double psi = a * kPi / 2; return V3(-std::sin(psi), std::cos(psi), 0); }, mat);
  DofConstraints c(model.num_dofs());
  // Symmetry planes y = 0 (ψ = 0) and x = 0 (ψ = 90°): zero normal displacement and zero
  // rotation about the in-plane tangent; the meridian tangent there is along v2 (hint ⊥ plane).
  for (int j = 0; j <= g.n2; ++j) {
    const int k0 = g.node(0, j), k1 = g.node(g.n1, j);
    c.fix(5 * k0 + 1);
    c.fix(5 * k0 + 4);
    c.fix(5 * k1 + 0);
    c.fix(5 * k1 + 4);
  }
  const int A = g.node(0, 0), B = g.node(g.n1, 0);
  c.fix(5 * A + 2);  // rigid translation along z
  const double P = P_max * std::pow(mat.thickness / t_ref, 3);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.num_dofs());
  f(5 * A + 0) = P;   // outward at A
  f(5 * B + 1) = -P;  // inward at B
  BenchmarkResult r = run_path(
      "hemisphere-nonlinear", o, model, c, f,
      [&](const ShellConfiguration& s) {
        return std::vector<double>{s.x(A, 0) - model.X(A, 0), -(s.x(B, 1) - model.X(B, 1))};
      },
      t0);
  r.path_names = {"u_A", "minus_v_B"};
  r.reference = std::nan("");  // set in docs; see the header
  r.value = r.status == "ok" ? r.path.back().values[0] : std::nan("");
  r.normalized = r.value / r.reference;
  return r;
}

}  // namespace capsim::wall
