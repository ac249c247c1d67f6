// Standard linear static shell benchmarks for the MITC3 element (MacNeal & Harder 1985,
// "A proposed standard set of problems to test finite element accuracy", Finite Elem. Anal.
// Des. 1, 3–20): Scordelis–Lo roof, pinched cylinder with rigid end diaphragms, pinched
// hemisphere with an 18° hole, and the clamped square plate under uniform pressure
// (Kirchhoff solution, Timoshenko & Woinowsky-Krieger Table 35). Each builds its symmetric
// quarter/octant model on a structured N×N grid (2N² triangles) with exact nodal normals as
// directors, solves K u = f and returns the displacement the benchmark is known by.
// Convention: `thickness` ≤ 0 means the benchmark's own; a thickness override scales the load
// by (t/t_ref)³ (plate: the reference itself uses D(t)), see each function.
#pragma once

#include <string>
#include <vector>

#include "shell_solver/linear_shell.hpp"

namespace capsim::wall {

struct BenchmarkOptions {
  int n = 16;              ///< elements per side of the structured (quarter/octant) grid, ≥ 1
  double thickness = 0.0;  ///< ≤ 0: the benchmark's published thickness
  Mitc3Variant element = Mitc3Variant::kMitc3Plus;  ///< MITC3+ (default) or MITC3
  int steps = 20;                                   ///< load steps of a nonlinear benchmark, ≥ 1
  void validate() const;                            ///< throws std::invalid_argument
};

/// One load step of a geometrically nonlinear benchmark.
struct PathPoint {
  double load_fraction = 0.0;
  std::vector<double> values;     ///< computed quantities (named by BenchmarkResult::path_names)
  std::vector<double> exact;      ///< exact values where known (same order), else empty
  std::vector<double> reference;  ///< published reference values where tabulated at this load fraction, else empty
};

struct BenchmarkResult {
  std::string name;
  int n = 0;
  double thickness = 0.0;
  double value = 0.0;                   ///< the benchmark quantity, published units
  double reference = 0.0;               ///< published reference value
  double normalized = 0.0;              ///< value / reference
  int dofs = 0;                         ///< free DOFs solved for
  double seconds = 0.0;                 ///< build + assembly + solve wall time
  std::string status;                   ///< "ok" or the sparse solver's message
  std::string element;                  ///< "mitc3" or "mitc3+"
  std::vector<std::string> path_names;  ///< names of PathPoint::values (nonlinear benchmarks)
  std::vector<PathPoint> path;          ///< load path (nonlinear benchmarks), else empty
  int newton_iterations = 0;            ///< total over the path (nonlinear benchmarks)
};

/// A benchmark problem: model, load vector, constraints and the DOF whose value is reported.
struct BenchmarkProblem {
  ShellModel model;
  Eigen::VectorXd load;
  DofConstraints constraints{0};
  int output_dof = 0;
  double output_sign = 1.0;  ///< value = sign · u[output_dof]
  double reference = 0.0;
  double thickness = 0.0;
};

/// Scordelis–Lo roof: R = 25, L = 50, 40° half-angle, t = 0.25, E = 4.32e8, ν = 0, self
/// weight 90 per unit area; rigid diaphragms at the curved ends; reference vertical
/// displacement 0.3024 at the midside of the free edge (MacNeal & Harder 1985). Load ∝ (t/0.25)³.
BenchmarkProblem make_scordelis_lo(const BenchmarkOptions& o);
/// Pinched cylinder with rigid end diaphragms: R = 300, L = 600, t = 3, E = 3e6, ν = 0.3, two
/// opposite unit loads at mid-length; reference 1.8248e-5 under the load. Load ∝ (t/3)³.
BenchmarkProblem make_pinched_cylinder(const BenchmarkOptions& o);
/// Pinched hemisphere with an 18° hole: R = 10, t = 0.04, E = 6.825e7, ν = 0.3, loads ±2 at
/// 90° on the equator (±1 on the quarter model); reference radial displacement 0.094. Load ∝ (t/0.04)³.
BenchmarkProblem make_pinched_hemisphere(const BenchmarkOptions& o);
/// Clamped square plate, side a = 1, t = 0.01, E = 1.092e7, ν = 0.3 (D = 1 at t = 0.01),
/// uniform pressure q = (t/0.01)³; reference Kirchhoff centre deflection 0.00126532 q a⁴/D.
BenchmarkProblem make_clamped_plate(const BenchmarkOptions& o);

/// Build and solve a problem, timing it.
BenchmarkResult solve_benchmark(const std::string& name, int n, const BenchmarkProblem& p);

/// Rollup (geometrically nonlinear, plain MITC3): cantilever strip L = 12, b = 1, t = 0.1,
/// E = 1.2e6, ν = 0, clamped at x = 0, end moment M = λ 2πEI/L in o.steps equal steps; the
/// exact solution is a circular arc of curvature λ 2π/L, closing into a circle at λ = 1.
/// value = tip rotation at λ = 1 (reference 2π); path values: tip u_x, u_z, rotation. A failed
/// increment is retried in halves (6 halvings in all), adding load fractions to the path.
BenchmarkResult run_rollup(const BenchmarkOptions& o);

/// Names accepted by run_benchmark: the linear problems above, then the nonlinear ones.
std::vector<std::string> benchmark_names();
/// Run a benchmark by name; throws std::invalid_argument for an unknown name (listing them).
BenchmarkResult run_benchmark(const std::string& name, const BenchmarkOptions& o);

}  // namespace capsim::wall
