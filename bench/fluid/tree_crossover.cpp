// Timed CLI: one λ = 1 fluid evaluation (default options: curved single layer, strain load on
// the icosphere, shear flow) with the full 12-point rule, the distance-adaptive rule (direct
// sums, tree_min_nodes = 0) and the treecode far field, at the subdivisions given; the error
// of each against the full rule, max over nodes |v − v_full| / max |v_full|. Times: minimum wall time, and minimum
// process CPU time (all threads), of `reps` evaluations after one warm-up evaluation (the solver's work arrays
// allocated), same process, same run.
//   capsim_tree_crossover [--threads T] [--reps R] [--degrees n1,n2,..] [--theta θ]
//                         [--tree-only] s1 s2 ...
// Prints one CSV row per (s, mode, degree): s,nodes,mode,degree,theta,threads,seconds,
// cpu_seconds,error_vs_full (−1 with --tree-only).
#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fluid_solver/bim_solver.hpp"
#include "geometry/icosphere.hpp"

namespace {

using namespace capsim;

struct Timed {
  geo::Points v;
  double seconds, cpu_seconds;
};

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

Timed time_evaluation(const geo::Mesh& m, const geo::Points& q, const fluid::BimOptions& o, int reps) {
  fluid::BoundaryIntegralSolver solver(m, physics::BackgroundFlow{}, o);
  Timed t{solver.evaluate(0.0, m.X, q).velocity, 1e300, 1e300};
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    t.v = solver.evaluate(0.0, m.X, q).velocity;
    t.cpu_seconds = std::min(t.cpu_seconds, cpu_now() - c0);
    t.seconds = std::min(t.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, reps = 3;
  std::vector<int> degrees;
  double theta = fluid::BimOptions{}.tree_theta;
  bool skip_full = false;
  std::vector<int> levels;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--reps" && i + 1 < argc)
      reps = std::atoi(argv[++i]);
    else if (a == "--degrees" && i + 1 < argc)
      for (char* p = argv[++i]; *p;) degrees.push_back(static_cast<int>(std::strtol(p, &p, 10))), p += *p == ',';
    else if (a == "--theta" && i + 1 < argc)
      theta = std::atof(argv[++i]);
    else if (a == "--tree-only")
      skip_full = true;
    else
      levels.push_back(std::atoi(a.c_str()));
  }
  if (degrees.empty()) degrees.push_back(fluid::BimOptions{}.tree_degree);
  omp_set_num_threads(threads);  // as the server does once from --threads
  std::printf("s,nodes,mode,degree,theta,threads,seconds,cpu_seconds,error_vs_full\n");
  for (int s : levels) {
    const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, s);
    Eigen::Matrix3d A;
    A << 0.7, 0.3, -0.2, 0.3, -0.4, 0.5, -0.2, 0.5, -0.3;
    const geo::Points q = m.X.rowwise().normalized() * A.transpose();
    fluid::BimOptions o;
    Timed full;
    if (!skip_full) full = time_evaluation(m, q, o, reps);
    auto row = [&](const char* mode, int degree, const Timed& t) {
      const double err =
          skip_full ? -1 : (t.v - full.v).rowwise().norm().maxCoeff() / full.v.rowwise().norm().maxCoeff();
      std::printf("%d,%d,%s,%d,%g,%d,%.4g,%.4g,%.3e\n", s, m.num_nodes(), mode, degree, theta, threads, t.seconds,
                  t.cpu_seconds, err);
      std::fflush(stdout);
    };
    if (!skip_full) row("full", 0, full);
    o.quadrature = fluid::QuadratureMode::kAdaptive;
    o.tree_min_nodes = 0;  // the direct adaptive sums at every size
    if (!skip_full) row("adaptive", 0, time_evaluation(m, q, o, reps));
    o.quadrature = fluid::QuadratureMode::kTree;
    o.tree_theta = theta;
    for (int degree : degrees) {
      o.tree_degree = degree;
      row("tree", degree, time_evaluation(m, q, o, reps));
    }
  }
  return 0;
}
