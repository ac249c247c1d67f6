#include "shell_solver/benchmarks/linear_benchmarks.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "shell_solver/benchmarks/benchmark_grid.hpp"
#include "shell_solver/benchmarks/sze_benchmarks.hpp"

namespace capsim::wall {
namespace {

using V3 = Eigen::Vector3d;

}  // namespace

namespace benchmark_detail {

ShellModel make_grid(const Grid& g, const std::function<V3(double, double)>& position,
                     const std::function<V3(double, double)>& normal, const std::function<V3(double, double)>& hint,
                     const Mitc3Material& m) {
  ShellModel model;
  model.material = m;
  const int nn = (g.n1 + 1) * (g.n2 + 1);
  model.X.resize(nn, 3);
  model.frames.resize(nn);
  for (int j = 0; j <= g.n2; ++j)
    for (int i = 0; i <= g.n1; ++i) {
      const double xi = double(i) / g.n1, eta = double(j) / g.n2;
      const int k = g.node(i, j);
      model.X.row(k) = position(xi, eta).transpose();
      model.frames[k] = make_director_frame(normal(xi, eta), hint(xi, eta));
    }
  model.triangles.resize(2 * g.n1 * g.n2, 3);
  int e = 0;
  for (int j = 0; j < g.n2; ++j)
    for (int i = 0; i < g.n1; ++i) {
      const int a = g.node(i, j), b = g.node(i + 1, j), c = g.node(i + 1, j + 1), d = g.node(i, j + 1);
      model.triangles.row(e++) << a, b, c;
      model.triangles.row(e++) << a, c, d;
    }
  return model;
}

}  // namespace benchmark_detail

namespace {
using benchmark_detail::Grid;
using benchmark_detail::make_grid;

// Fix the rotation of node k about the tangent direction d (d ⊥ director, along v1 or v2).
void fix_rotation_about(const ShellModel& m, DofConstraints& c, int k, const V3& d) {
  const V3 u = d.normalized();
  const double a1 = std::abs(u.dot(m.frames[k].v1)), a2 = std::abs(u.dot(m.frames[k].v2));
  if (a1 > 1.0 - 1e-9)
    c.fix(5 * k + 3);
  else if (a2 > 1.0 - 1e-9)
    c.fix(5 * k + 4);
  else
    throw std::logic_error("fix_rotation_about: direction not along the node's v1 or v2");
}

// Symmetry plane with unit normal e_axis: zero normal displacement, zero rotation about the
// in-plane tangent (the director lies in the plane).
void fix_symmetry(const ShellModel& m, DofConstraints& c, int k, int axis) {
  c.fix(5 * k + axis);
  const V3 n = V3::Unit(axis);
  fix_rotation_about(m, c, k, n.cross(m.frames[k].vn));
}

double thickness_or(const BenchmarkOptions& o, double t_ref) { return o.thickness > 0.0 ? o.thickness : t_ref; }

}  // namespace

void BenchmarkOptions::validate() const {
  if (n < 1) throw std::invalid_argument("benchmark --n must be >= 1, got " + std::to_string(n));
  if (!std::isfinite(thickness)) throw std::invalid_argument("benchmark --thickness must be finite");
  if (steps < 1) throw std::invalid_argument("benchmark --steps must be >= 1, got " + std::to_string(steps));
}

BenchmarkProblem make_scordelis_lo(const BenchmarkOptions& o) {
  o.validate();
  const double R = 25.0, L = 50.0, phi0 = 40.0 * std::numbers::pi / 180.0, t_ref = 0.25;
  BenchmarkProblem p;
  p.thickness = thickness_or(o, t_ref);
  p.reference = 0.3024;  // MacNeal & Harder 1985, Table of test 3 (vertical, free-edge midside)
  Mitc3Material mat{4.32e8, 0.0, p.thickness};
  mat.variant = o.element;
  // x axial (x = 0 mid-length symmetry, x = L/2 diaphragm), φ from the crown (φ = 0) to the free edge.
  const Grid g{o.n, o.n};
  p.model = make_grid(
      g,
      [&](double a, double b) {
        const double f = b * phi0;
        return V3(a * L / 2, R * std::sin(f), R * std::cos(f));
      },
      [&](double, double b) {
        const double f = b * phi0;
        return V3(0, std::sin(f), std::cos(f));
      },
      [](double, double) { return V3::UnitX(); }, mat);
  const double scale = std::pow(p.thickness / t_ref, 3);
  p.load = assemble_surface_load(p.model, V3(0, 0, -90.0 * scale));
  p.constraints = DofConstraints(p.model.num_dofs());
  for (int j = 0; j <= g.n2; ++j) {
    fix_symmetry(p.model, p.constraints, g.node(0, j), 0);  // x = 0
    const int k = g.node(g.n1, j);                          // diaphragm: u_y = u_z = 0, θ·e_x = 0
    p.constraints.fix(5 * k + 1);
    p.constraints.fix(5 * k + 2);
    fix_rotation_about(p.model, p.constraints, k, V3::UnitX());
  }
  for (int i = 0; i <= g.n1; ++i) fix_symmetry(p.model, p.constraints, g.node(i, 0), 1);  // crown, y = 0
  p.output_dof = 5 * g.node(0, g.n2) + 2;
  p.output_sign = -1.0;
  return p;
}

BenchmarkProblem make_pinched_cylinder(const BenchmarkOptions& o) {
  o.validate();
  const double R = 300.0, L = 600.0, t_ref = 3.0;
  BenchmarkProblem p;
  p.thickness = thickness_or(o, t_ref);
  p.reference = 1.8248e-5;  // MacNeal & Harder 1985 (test 5, displacement under the load)
  Mitc3Material mat{3.0e6, 0.3, p.thickness};
  mat.variant = o.element;
  // Octant: x ∈ [0, L/2] (x = 0 loaded section), φ ∈ [0, 90°] from the loaded top (0,0,R) to (x,R,0).
  const Grid g{o.n, o.n};
  p.model = make_grid(
      g,
      [&](double a, double b) {
        const double f = b * std::numbers::pi / 2;
        return V3(a * L / 2, R * std::sin(f), R * std::cos(f));
      },
      [&](double, double b) {
        const double f = b * std::numbers::pi / 2;
        return V3(0, std::sin(f), std::cos(f));
      },
      [](double, double) { return V3::UnitX(); }, mat);
  p.load = Eigen::VectorXd::Zero(p.model.num_dofs());
  const int top = g.node(0, 0);
  p.load(5 * top + 2) = -0.25 * std::pow(p.thickness / t_ref, 3);  // P/4 on the octant, P = 1
  p.constraints = DofConstraints(p.model.num_dofs());
  for (int j = 0; j <= g.n2; ++j) {
    fix_symmetry(p.model, p.constraints, g.node(0, j), 0);
    const int k = g.node(g.n1, j);
    p.constraints.fix(5 * k + 1);
    p.constraints.fix(5 * k + 2);
    fix_rotation_about(p.model, p.constraints, k, V3::UnitX());
  }
  for (int i = 0; i <= g.n1; ++i) {
    fix_symmetry(p.model, p.constraints, g.node(i, 0), 1);     // φ = 0: plane y = 0
    fix_symmetry(p.model, p.constraints, g.node(i, g.n2), 2);  // φ = 90°: plane z = 0
  }
  p.output_dof = 5 * top + 2;
  p.output_sign = -1.0;
  return p;
}

BenchmarkProblem make_pinched_hemisphere(const BenchmarkOptions& o) {
  o.validate();
  const double R = 10.0, t_ref = 0.04, lat_max = 72.0 * std::numbers::pi / 180.0;
  BenchmarkProblem p;
  p.thickness = thickness_or(o, t_ref);
  p.reference = 0.094;  // MacNeal & Harder 1985 (test 6, radial displacement at the loads)
  Mitc3Material mat{6.825e7, 0.3, p.thickness};
  mat.variant = o.element;
  // Quarter: azimuth ψ ∈ [0, 90°] (ξ), latitude λ ∈ [0, 72°] from the equator to the hole (η).
  const Grid g{o.n, o.n};
  auto dir = [&](double a, double b) {
    const double psi = a * std::numbers::pi / 2, lam = b * lat_max;
    return V3(std::cos(lam) * std::cos(psi), std::cos(lam) * std::sin(psi), std::sin(lam));
  };
  p.model = make_grid(
      g, [&](double a, double b) { return V3(R * dir(a, b)); }, dir,
      [&](double a, double) {
        const double psi = a * std::numbers::pi / 2;
        return V3(-std::sin(psi), std::cos(psi), 0);
      },
      mat);
  const double F = std::pow(p.thickness / t_ref, 3);
  const int A = g.node(0, 0), B = g.node(g.n1, 0);
  p.load = Eigen::VectorXd::Zero(p.model.num_dofs());
  p.load(5 * A + 0) = F;   // outward at (R, 0, 0)
  p.load(5 * B + 1) = -F;  // inward at (0, R, 0)
  p.constraints = DofConstraints(p.model.num_dofs());
  for (int j = 0; j <= g.n2; ++j) {
    fix_symmetry(p.model, p.constraints, g.node(0, j), 1);     // ψ = 0: plane y = 0
    fix_symmetry(p.model, p.constraints, g.node(g.n1, j), 0);  // ψ = 90°: plane x = 0
  }
  p.constraints.fix(5 * A + 2);  // rigid translation along z
  p.output_dof = 5 * A + 0;
  p.output_sign = 1.0;
  return p;
}

BenchmarkProblem make_clamped_plate(const BenchmarkOptions& o) {
  o.validate();
  const double a = 1.0, t_ref = 0.01, E = 1.092e7, nu = 0.3;
  BenchmarkProblem p;
  p.thickness = thickness_or(o, t_ref);
  const double q = std::pow(p.thickness / t_ref, 3);
  const double D = E * std::pow(p.thickness, 3) / (12.0 * (1.0 - nu * nu));
  // Kirchhoff centre deflection of the clamped square plate, 0.00126532 q a⁴/D
  // (Timoshenko & Woinowsky-Krieger 1959, Table 35: 0.00126; series value 0.0012653).
  p.reference = 0.00126532 * q * std::pow(a, 4) / D;
  Mitc3Material mat{E, nu, p.thickness};
  mat.variant = o.element;
  // Quarter [0, a/2]²: x = 0, y = 0 symmetry, x = a/2, y = a/2 clamped.
  const Grid g{o.n, o.n};
  p.model = make_grid(
      g, [&](double x, double y) { return V3(x * a / 2, y * a / 2, 0); }, [](double, double) { return V3::UnitZ(); },
      [](double, double) { return V3::UnitX(); }, mat);
  p.load = assemble_surface_load(p.model, V3(0, 0, -q));
  p.constraints = DofConstraints(p.model.num_dofs());
  for (int j = 0; j <= g.n2; ++j) {
    fix_symmetry(p.model, p.constraints, g.node(0, j), 0);
    for (int k = 0; k < 5; ++k) p.constraints.fix(5 * g.node(g.n1, j) + k);
  }
  for (int i = 0; i <= g.n1; ++i) {
    fix_symmetry(p.model, p.constraints, g.node(i, 0), 1);
    for (int k = 0; k < 5; ++k) p.constraints.fix(5 * g.node(i, g.n2) + k);
  }
  p.output_dof = 5 * g.node(0, 0) + 2;
  p.output_sign = -1.0;
  return p;
}

BenchmarkResult solve_benchmark(const std::string& name, int n, const BenchmarkProblem& p) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::SparseMatrix<double> K = assemble_mitc3_stiffness(p.model);
  const LinearSolveResult s = solve_linear_static(K, p.load, p.constraints);
  const auto t1 = std::chrono::steady_clock::now();
  BenchmarkResult r;
  r.name = name;
  r.n = n;
  r.thickness = p.thickness;
  r.reference = p.reference;
  r.dofs = s.free_dofs;
  r.status = s.status.ok() ? "ok" : s.status.message;
  r.value = s.status.ok() ? p.output_sign * s.u(p.output_dof) : std::nan("");
  r.normalized = r.value / r.reference;
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  return r;
}

std::vector<std::string> benchmark_names() {
  return {"scordelis-lo", "pinched-cylinder",   "pinched-hemisphere",  "clamped-plate",
          "rollup",       "slit-annular-plate", "hemisphere-nonlinear"};
}

BenchmarkResult run_benchmark(const std::string& name, const BenchmarkOptions& o) {
  if (name == "rollup") return run_rollup(o);
  if (name == "slit-annular-plate") return run_slit_annular_plate(o);
  if (name == "hemisphere-nonlinear") return run_hemisphere_nonlinear(o);
  const auto t0 = std::chrono::steady_clock::now();
  BenchmarkProblem p;
  if (name == "scordelis-lo")
    p = make_scordelis_lo(o);
  else if (name == "pinched-cylinder")
    p = make_pinched_cylinder(o);
  else if (name == "pinched-hemisphere")
    p = make_pinched_hemisphere(o);
  else if (name == "clamped-plate")
    p = make_clamped_plate(o);
  else {
    std::string list;
    for (const auto& s : benchmark_names()) list += (list.empty() ? "" : ", ") + s;
    throw std::invalid_argument("unknown benchmark '" + name + "'; available: " + list);
  }
  const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BenchmarkResult r = solve_benchmark(name, o.n, p);
  r.element = o.element == Mitc3Variant::kMitc3Plus ? "mitc3+" : "mitc3";
  r.seconds += build;
  return r;
}

}  // namespace capsim::wall
