// Benchmarks of the boundary integral fluid solver (docs/performance.md):
//  - Kernel/*: the raw Stokeslet batch sum (rsqrt + Newton) against a plain 1/sqrt loop;
//  - Lambda1/s/threads: one λ = 1 evaluation (setup of the quadrature, near field, single
//    layer) on the icosphere s, full 12-point rule on every element, 1 or 2 threads;
//  - Lambda5, Lambda02 /s/method/threads: one λ = 5 (0.2) evaluation at s = 4, method 0 GMRES,
//    1 relaxation (iterations reported);
//  - Adaptive/s/threads, Lambda5Adaptive: the distance-adaptive quadrature mode;
//  - AdaptiveSpheroid/s/threads: the same on the C2SK rest shape (prolate a/b = 2, equal-volume
//    radius 1: the icosphere stretched by 4^(1/3) along x, 2^(-1/3) across), the studies' shape;
//    AdaptiveSpheroidDoubleFar: the same with the far levels summed in double
//    (BimOptions::single_precision_far = false: every far sum in double);
//  - AdaptiveRuns/s: the adaptive rule's runs of every target pair on that shape, with the
//    far-field points per target of each level as counters;
//  - FlatLambda1: flat facets instead of the default curved single layer;
//  - NearField/s/dl: the singular and nearly singular corrections alone (build_near_field) on
//    the curved lift of the icosphere, single layer (dl 0) or single + double layer (dl 1);
//    counter correction_points_per_target (accurate-rule points, the regular ones not counted).
// Counter `interactions_per_s_per_core` = #nodes × 12 #elements / time / threads.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fluid_solver/adaptive_quadrature.hpp"
#include "fluid_solver/bim_solver.hpp"
#include "fluid_solver/kernels/stokeslet_batch.hpp"
#include "fluid_solver/near_field.hpp"
#include "geometry/curved_geometry.hpp"
#include "geometry/icosphere.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace {

using namespace capsim;

const geo::Mesh& sphere(int s) {
  static std::vector<geo::Mesh> cache(8);
  if (cache[s].num_nodes() == 0) cache[s] = geo::make_sphere(geo::BaseSolid::kIcosahedron, s);
  return cache[s];
}

geo::Points strain_load(const geo::Mesh& m) {
  Eigen::Matrix3d A;
  A << 0.7, 0.3, -0.2, 0.3, -0.4, 0.5, -0.2, 0.5, -0.3;
  return m.X.rowwise().normalized() * A.transpose();
}

// Plain reference loop: what the compiler makes of 1/std::sqrt (vsqrtpd + vdivpd).
void plain_single_layer(int nt, const double* tx, const double* ty, const double* tz, std::ptrdiff_t n, const double* x,
                        const double* y, const double* z, const double* fx, const double* fy, const double* fz,
                        double* out) {
  for (int i = 0; i < nt; ++i) {
    double s0 = 0, s1 = 0, s2 = 0;
#pragma omp simd reduction(+ : s0, s1, s2)
    for (std::ptrdiff_t p = 0; p < n; ++p) {
      const double rx = x[p] - tx[i], ry = y[p] - ty[i], rz = z[p] - tz[i];
      const double ri = 1.0 / std::sqrt(rx * rx + ry * ry + rz * rz);
      const double c = (rx * fx[p] + ry * fy[p] + rz * fz[p]) * ri * ri * ri;
      s0 += fx[p] * ri + rx * c;
      s1 += fy[p] * ri + ry * c;
      s2 += fz[p] * ri + rz * c;
    }
    out[3 * i] += s0, out[3 * i + 1] += s1, out[3 * i + 2] += s2;
  }
}

template <bool kBatch>
void Kernel(benchmark::State& state) {
  const int nt = 64, n = 61440;
  std::vector<double> t(3 * nt), p(6 * n), out(3 * nt);
  for (int i = 0; i < 3 * nt; ++i) t[i] = std::sin(i * 1.3);
  for (int i = 0; i < 6 * n; ++i) p[i] = 3.0 + std::cos(i * 0.7);
  const double* P = p.data();
  for (auto _ : state) {
    (kBatch ? fluid::sum_single_layer : plain_single_layer)(nt, &t[0], &t[nt], &t[2 * nt], n, P, P + n, P + 2 * n,
                                                            P + 3 * n, P + 4 * n, P + 5 * n, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["interactions_per_s_per_core"] =
      benchmark::Counter(double(nt) * n, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(kBatch ? fluid::batch_kernel_isa() : "plain 1/sqrt");
}
BENCHMARK(Kernel<true>)->Name("Kernel/batch")->Unit(benchmark::kMillisecond);
BENCHMARK(Kernel<false>)->Name("Kernel/plain")->Unit(benchmark::kMillisecond);

void evaluate_on(benchmark::State& state, const geo::Mesh& m, int threads, const fluid::BimOptions& o) {
  omp_set_num_threads(threads);  // as the server does once from --threads
  physics::BackgroundFlow flow;  // shear
  fluid::BoundaryIntegralSolver solver(m, flow, o);
  const geo::Points q = strain_load(m);
  int it = 0;
  for (auto _ : state) {
    const fluid::BimResult r = solver.evaluate(0.0, m.X, q);
    it = r.iterations;
    benchmark::DoNotOptimize(r.velocity.data());
  }
  state.counters["nodes"] = m.num_nodes();
  state.counters["iterations"] = it;
  state.counters["interactions_per_s_per_core"] = benchmark::Counter(
      double(m.num_nodes()) * 12.0 * m.num_elements() / threads, benchmark::Counter::kIsIterationInvariantRate);
}

void evaluate(benchmark::State& state, int s, int threads, fluid::BimOptions o) {
  evaluate_on(state, sphere(s), threads, o);
}

void Lambda1(benchmark::State& state) { evaluate(state, int(state.range(0)), int(state.range(1)), {}); }
BENCHMARK(Lambda1)
    ->ArgsProduct({{3, 4, 5}, {1, 2}})
    ->ArgNames({"s", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void Lambda5(benchmark::State& state) {
  fluid::BimOptions o;
  o.viscosity_ratio = 5.0;
  o.method = state.range(1) == 0 ? fluid::IterativeMethod::kGmres : fluid::IterativeMethod::kRelaxation;
  state.SetLabel(state.range(1) == 0 ? "gmres" : "relaxation");
  evaluate(state, int(state.range(0)), int(state.range(2)), o);
}
BENCHMARK(Lambda5)
    ->ArgsProduct({{4}, {0, 1}, {1, 2}})
    ->ArgNames({"s", "method", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void Lambda02(benchmark::State& state) {
  fluid::BimOptions o;
  o.viscosity_ratio = 0.2;
  o.method = state.range(1) == 0 ? fluid::IterativeMethod::kGmres : fluid::IterativeMethod::kRelaxation;
  state.SetLabel(state.range(1) == 0 ? "gmres" : "relaxation");
  evaluate(state, int(state.range(0)), int(state.range(2)), o);
}
BENCHMARK(Lambda02)
    ->ArgsProduct({{4}, {0, 1}, {1, 2}})
    ->ArgNames({"s", "method", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void Adaptive(benchmark::State& state) {
  fluid::BimOptions o;
  o.quadrature = fluid::QuadratureMode::kAdaptive;
  evaluate(state, int(state.range(0)), int(state.range(1)), o);
}
BENCHMARK(Adaptive)
    ->ArgsProduct({{3, 4, 5}, {1, 2}})
    ->ArgNames({"s", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

const geo::Mesh& spheroid(int s) {
  static std::vector<geo::Mesh> cache(8);
  if (cache[s].num_nodes() == 0) {
    cache[s] = sphere(s);
    cache[s].X.col(0) *= std::cbrt(4.0);
    cache[s].X.rightCols(2) /= std::cbrt(2.0);
  }
  return cache[s];
}

// One adaptive evaluation on the C2SK rest shape, the far levels summed in single or double.
void adaptive_spheroid(benchmark::State& state, bool single_far) {
  fluid::BimOptions o;
  o.quadrature = fluid::QuadratureMode::kAdaptive;
  o.single_precision_far = single_far;
  evaluate_on(state, spheroid(int(state.range(0))), int(state.range(1)), o);
}
void AdaptiveSpheroid(benchmark::State& state) { adaptive_spheroid(state, true); }
void AdaptiveSpheroidDoubleFar(benchmark::State& state) { adaptive_spheroid(state, false); }
BENCHMARK(AdaptiveSpheroid)
    ->ArgsProduct({{3, 4}, {1, 2}})
    ->ArgNames({"s", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(AdaptiveSpheroidDoubleFar)
    ->ArgsProduct({{3, 4}, {1, 2}})
    ->ArgNames({"s", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The adaptive rule's runs of every target pair on the C2SK rest shape (runs_for, the
// bookkeeping of an evaluation), 1 thread; counters: far-field points per target in the 12-,
// 6- and 3-point levels (docs/performance.md, "Single-precision far field").
void AdaptiveRuns(benchmark::State& state) {
  const geo::Mesh& m = spheroid(int(state.range(0)));
  const fluid::Discretization d{m.X, m.T, 1, m.T, 1};
  const fluid::PatchLayout layout(m.X, m.T);
  const fluid::AdaptiveQuadrature aq(d, layout, fluid::BimOptions{}.adaptive_tolerance);
  std::vector<fluid::SourceRun> runs;
  double points[3] = {0, 0, 0};
  for (auto _ : state) {
    for (int l = 0; l < 3; ++l) points[l] = 0;
    for (int i = 0; i < m.num_nodes(); i += 2) {
      const int nt = std::min(2, m.num_nodes() - i), j = i + nt - 1;
      const double tx[2] = {m.X(i, 0), m.X(j, 0)}, ty[2] = {m.X(i, 1), m.X(j, 1)}, tz[2] = {m.X(i, 2), m.X(j, 2)};
      aq.runs_for(nt, tx, ty, tz, runs);
      for (const fluid::SourceRun& r : runs) points[r.level] += double(nt) * double(r.end - r.begin);
    }
    benchmark::DoNotOptimize(points);
  }
  const char* names[3] = {"points_12", "points_6", "points_3"};
  for (int l = 0; l < 3; ++l) state.counters[names[l]] = points[l] / m.num_nodes();
  state.counters["nodes"] = m.num_nodes();
}
BENCHMARK(AdaptiveRuns)->Arg(3)->Arg(4)->ArgName("s")->Unit(benchmark::kMillisecond);

void Lambda5Adaptive(benchmark::State& state) {
  fluid::BimOptions o;
  o.viscosity_ratio = 5.0;
  o.quadrature = fluid::QuadratureMode::kAdaptive;
  o.method = state.range(1) == 0 ? fluid::IterativeMethod::kGmres : fluid::IterativeMethod::kRelaxation;
  state.SetLabel(state.range(1) == 0 ? "gmres" : "relaxation");
  evaluate(state, int(state.range(0)), int(state.range(2)), o);
}
BENCHMARK(Lambda5Adaptive)
    ->ArgsProduct({{3, 4}, {0, 1}, {1, 2}})
    ->ArgNames({"s", "method", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void FlatLambda1(benchmark::State& state) {
  fluid::BimOptions o;
  o.geometry = fluid::WallGeometry::kFlat;
  evaluate(state, int(state.range(0)), int(state.range(1)), o);
}
BENCHMARK(FlatLambda1)
    ->ArgsProduct({{4}, {1, 2}})
    ->ArgNames({"s", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void NearField(benchmark::State& state) {
  const geo::Mesh& m = sphere(int(state.range(0)));
  const geo::EdgeTopology topo(m.T);
  geo::Triangles Tg;
  const geo::Points Xg = geo::lift_to_p2(m.X, m.T, topo, Tg);
  const fluid::Discretization d{Xg, Tg, 2, m.T, 1};
  const geo::NodeIncidence inc(m.T, m.num_nodes());
  const geo::TriangleRule regular = geo::dunavant(6);
  fluid::NearFieldOptions o;
  o.double_layer = state.range(1) != 0;
  fluid::NearField nf;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  for (auto _ : state) {
    fluid::build_near_field(d, m.X, inc, regular, o, nf);
    benchmark::DoNotOptimize(nf.target.data());
  }
  omp_set_num_threads(saved);
  state.counters["correction_points_per_target"] = double(nf.correction_points) / m.num_nodes();
}
BENCHMARK(NearField)
    ->ArgsProduct({{3, 4}, {0, 1}})
    ->ArgNames({"s", "dl"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
