// Vectorised sums of the Stokes kernels (seed Eq. 2.64) over structure-of-arrays source points:
//   single layer  s(x) = Σ_p  f_p/r + r (r·f_p)/r³                 f_p = w_p q(y_p)
//   double layer  d(x) = Σ_p −6 (r·(v_p − v_x)) (r·m_p) r / r⁵      m_p = w_p n(y_p)
// with r = y_p − x. Reciprocal square roots use the hardware estimate (AVX-512 rsqrt14, or
// AVX2 single-precision rsqrt) refined by Newton steps to ~1e-16 relative error; without AVX2 a
// plain 1/sqrt loop is used. Each target is summed in a fixed order by one thread, so results
// do not depend on the OpenMP thread count. Source arrays are padded to a multiple of
// kBatchPad with zero weights (padding positions must be far from every target).
#pragma once

#include <cstddef>
#include <vector>

namespace capsim::fluid {

/// Source arrays are padded to a multiple of this length.
inline constexpr int kBatchPad = 8;

/// Name of the instruction set the batch kernels were compiled for ("avx512", "avx2", "scalar").
const char* batch_kernel_isa();

/// Single-layer sums for `nt` targets (tx, ty, tz: nt positions) over `n` sources (n a multiple
/// of kBatchPad). out: nt×3 row-major, ADDED to.
void sum_single_layer(int nt, const double* tx, const double* ty, const double* tz, std::ptrdiff_t n, const double* x,
                      const double* y, const double* z, const double* fx, const double* fy, const double* fz,
                      double* out);

/// Double-layer sums with singularity subtraction for `nt` targets with velocities vt (nt×3,
/// row-major) over `n` sources (multiple of kBatchPad) carrying velocities v and weighted
/// normals m. out: nt×3 row-major, ADDED to.
void sum_double_layer(int nt, const double* tx, const double* ty, const double* tz, const double* vt, std::ptrdiff_t n,
                      const double* x, const double* y, const double* z, const double* vx, const double* vy,
                      const double* vz, const double* mx, const double* my, const double* mz, double* out);

/// Source arrays of one quadrature level (SoA; b* only used by the double layer). A level may
/// also carry single-precision copies of its positions (relative to `origin`) and single-layer
/// loads: the single-layer run sums then use those (8 float lanes, ~1e-6 relative per term
/// against ~1e-16), the double layer never does.
struct SourceArrays {
  const double *x, *y, *z, *ax, *ay, *az, *bx, *by, *bz;
  const float *sx = nullptr, *sy = nullptr, *sz = nullptr, *sax = nullptr, *say = nullptr, *saz = nullptr;
  double origin[3] = {0.0, 0.0, 0.0};
  bool single() const { return sx != nullptr; }
};

/// A contiguous run [begin, end) of the sources of level `level` (length a multiple of
/// kBatchPad).
struct SourceRun {
  std::ptrdiff_t begin, end;
  int level;
};

/// Single-layer sums of 1 or 2 targets over a list of runs (adaptive quadrature), summed in
/// the order of the runs. out: nt×3, ADDED to.
void sum_single_layer_runs(int nt, const double* tx, const double* ty, const double* tz, const SourceArrays* levels,
                           const SourceRun* runs, int num_runs, double* out);

/// Single-layer sums of up to 16 targets, pair k = targets (2k, 2k+1) (the last one alone if nt
/// is odd) summing over runs[k], sweeping the sources in tiles: tile j of level l is the
/// sources [j·tile[l], (j+1)·tile[l]) (tile[l] a multiple of kBatchPad), which all pairs sum
/// before the next, so a tile stays in cache for all of them. Every target adds its sources
/// in the same order into the same vector lanes as sum_single_layer_runs: bitwise the same.
void sum_single_layer_runs_tiled(int nt, const double* tx, const double* ty, const double* tz,
                                 const SourceArrays* levels, const std::vector<SourceRun>* runs,
                                 const std::ptrdiff_t tile[3], double* out);

/// The double layer (with subtraction, vt: nt×3) in the same way.
void sum_double_layer_runs_tiled(int nt, const double* tx, const double* ty, const double* tz, const double* vt,
                                 const SourceArrays* levels, const std::vector<SourceRun>* runs,
                                 const std::ptrdiff_t tile[3], double* out);

/// Double-layer sums (with subtraction, vt: nt×3) of 1 or 2 targets over a list of runs.
void sum_double_layer_runs(int nt, const double* tx, const double* ty, const double* tz, const double* vt,
                           const SourceArrays* levels, const SourceRun* runs, int num_runs, double* out);

}  // namespace capsim::fluid
