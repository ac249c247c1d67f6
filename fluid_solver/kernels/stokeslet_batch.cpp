// Vectorised Stokeslet / stresslet sums (see stokeslet_batch.hpp). Two targets share every load
// of the source arrays; 1/r comes from a hardware estimate refined by Newton steps
// y ← y (3 − r² y²)/2 (AVX-512: 14-bit estimate, two steps; AVX2: 12-bit float estimate,
// two steps, ~1e-15). The scalar path is the reference and the fallback.
#include "fluid_solver/kernels/stokeslet_batch.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <type_traits>

#include "fluid_solver/kernels/simd.hpp"

namespace capsim::fluid {

const char* batch_kernel_isa() {
#if defined(CAPSIM_FLUID_AVX512)
  return "avx512";
#elif defined(CAPSIM_FLUID_AVX2)
  return "avx2";
#else
  return "scalar";
#endif
}

namespace {

#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
using namespace simd;
#endif

[[maybe_unused]] void single_layer_scalar(const double t[3], std::ptrdiff_t b, std::ptrdiff_t n, const double* x,
                                          const double* y, const double* z, const double* fx, const double* fy,
                                          const double* fz, double* out) {
  double s0 = 0, s1 = 0, s2 = 0;
  for (std::ptrdiff_t p = b; p < n; ++p) {
    const double rx = x[p] - t[0], ry = y[p] - t[1], rz = z[p] - t[2];
    const double ri = 1.0 / std::sqrt(rx * rx + ry * ry + rz * rz);
    const double c = (rx * fx[p] + ry * fy[p] + rz * fz[p]) * ri * ri * ri;
    s0 += fx[p] * ri + rx * c;
    s1 += fy[p] * ri + ry * c;
    s2 += fz[p] * ri + rz * c;
  }
  out[0] += s0, out[1] += s1, out[2] += s2;
}

// Float partial sums are widened to double at every multiple of this source index (and at
// the end of a segment): at most 32 float terms per lane, and the same partial sums whether a
// run is swept whole or in tiles (tiles are multiples of it), so both stay bitwise equal.
constexpr std::ptrdiff_t kFloatChunk = 256;

// The single-precision form (SourceArrays::single): t relative to the level's origin.
[[maybe_unused]] void single_layer_scalar_f(const float t[3], std::ptrdiff_t b, std::ptrdiff_t n, const float* x,
                                            const float* y, const float* z, const float* fx, const float* fy,
                                            const float* fz, double* out) {
  while (b < n) {  // float partial sums per chunk, as the vector form (kFloatChunk)
    const std::ptrdiff_t ce = std::min(n, (b / kFloatChunk + 1) * kFloatChunk);
    float s0 = 0, s1 = 0, s2 = 0;
    for (std::ptrdiff_t p = b; p < ce; ++p) {
      const float rx = x[p] - t[0], ry = y[p] - t[1], rz = z[p] - t[2];
      const float ri = 1.0f / std::sqrt(rx * rx + ry * ry + rz * rz);
      const float c = (rx * fx[p] + ry * fy[p] + rz * fz[p]) * ri * ri;
      s0 += ri * (fx[p] + rx * c);
      s1 += ri * (fy[p] + ry * c);
      s2 += ri * (fz[p] + rz * c);
    }
    out[0] += s0, out[1] += s1, out[2] += s2;
    b = ce;
  }
}

// One run of a level for one target: the single-precision copies where the level has them.
[[maybe_unused]] void single_layer_scalar_run(const double t[3], const SourceArrays& a, const SourceRun& r,
                                              double* out) {
  if (!a.single()) return single_layer_scalar(t, r.begin, r.end, a.x, a.y, a.z, a.ax, a.ay, a.az, out);
  const float tf[3] = {float(t[0] - a.origin[0]), float(t[1] - a.origin[1]), float(t[2] - a.origin[2])};
  single_layer_scalar_f(tf, r.begin, r.end, a.sx, a.sy, a.sz, a.sax, a.say, a.saz, out);
}

[[maybe_unused]] void double_layer_scalar(const double t[3], const double vt[3], std::ptrdiff_t b, std::ptrdiff_t n,
                                          const double* x, const double* y, const double* z, const double* vx,
                                          const double* vy, const double* vz, const double* mx, const double* my,
                                          const double* mz, double* out) {
  double s0 = 0, s1 = 0, s2 = 0;
  for (std::ptrdiff_t p = b; p < n; ++p) {
    const double rx = x[p] - t[0], ry = y[p] - t[1], rz = z[p] - t[2];
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double ri = 1.0 / std::sqrt(r2);
    const double ri2 = ri * ri;
    const double rv = rx * (vx[p] - vt[0]) + ry * (vy[p] - vt[1]) + rz * (vz[p] - vt[2]);
    const double rm = rx * mx[p] + ry * my[p] + rz * mz[p];
    const double c = -6.0 * rv * rm * ri2 * ri2 * ri;
    s0 += rx * c;
    s1 += ry * c;
    s2 += rz * c;
  }
  out[0] += s0, out[1] += s1, out[2] += s2;
}

}  // namespace

#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
namespace {

// Accumulate the single layer of NT targets over sources [b, e) into vector accumulators.
template <int NT>
inline void sl_block(const Vd (&t)[NT][3], Vd (&acc)[NT][3], std::ptrdiff_t b, std::ptrdiff_t e, const double* x,
                     const double* y, const double* z, const double* fx, const double* fy, const double* fz) {
  for (std::ptrdiff_t p = b; p < e; p += kW) {
    const Vd px = vload(x + p), py = vload(y + p), pz = vload(z + p);
    const Vd qx = vload(fx + p), qy = vload(fy + p), qz = vload(fz + p);
    for (int i = 0; i < NT; ++i) {
      const Vd rx = vsub(px, t[i][0]), ry = vsub(py, t[i][1]), rz = vsub(pz, t[i][2]);
      const Vd r2 = vfma(rx, rx, vfma(ry, ry, vmul(rz, rz)));
      const Vd ri = vrsqrt(r2);
      const Vd c = vmul(vfma(rx, qx, vfma(ry, qy, vmul(rz, qz))), vmul(ri, vmul(ri, ri)));
      acc[i][0] = vfma(qx, ri, vfma(rx, c, acc[i][0]));
      acc[i][1] = vfma(qy, ri, vfma(ry, c, acc[i][1]));
      acc[i][2] = vfma(qz, ri, vfma(rz, c, acc[i][2]));
    }
  }
}

// The single layer of NT targets (float coordinates relative to the level's origin) over the
// single-precision sources [b, e), as (f + r (r·f)/r²)/r, summed in float per chunk and added
// to the double accumulators. 18 multiply-pipe operations and one rsqrt per 8 interactions,
// against sl_block's 22 per 4 (AVX2).
template <int NT>
inline void sl_block_f(const Vf (&t)[NT][3], Vd (&acc)[NT][3], std::ptrdiff_t b, std::ptrdiff_t e, const float* x,
                       const float* y, const float* z, const float* fx, const float* fy, const float* fz) {
  while (b < e) {
    const std::ptrdiff_t ce = std::min(e, (b / kFloatChunk + 1) * kFloatChunk);
    Vf s[NT][3];
    for (int i = 0; i < NT; ++i) s[i][0] = s[i][1] = s[i][2] = fzero();
    for (std::ptrdiff_t p = b; p < ce; p += kWf) {
      const Vf px = fload(x + p), py = fload(y + p), pz = fload(z + p);
      const Vf qx = fload(fx + p), qy = fload(fy + p), qz = fload(fz + p);
      for (int i = 0; i < NT; ++i) {
        const Vf rx = fsub(px, t[i][0]), ry = fsub(py, t[i][1]), rz = fsub(pz, t[i][2]);
        const Vf ri = frsqrt(ffma(rx, rx, ffma(ry, ry, fmul(rz, rz))));
        const Vf c = fmul(ffma(rx, qx, ffma(ry, qy, fmul(rz, qz))), fmul(ri, ri));
        s[i][0] = ffma(ri, ffma(rx, c, qx), s[i][0]);
        s[i][1] = ffma(ri, ffma(ry, c, qy), s[i][1]);
        s[i][2] = ffma(ri, ffma(rz, c, qz), s[i][2]);
      }
    }
    for (int i = 0; i < NT; ++i)
      for (int k = 0; k < 3; ++k) acc[i][k] = vadd_widened(acc[i][k], s[i][k]);
    b = ce;
  }
}

// The n targets relative to the origin of level a as float vectors (zero for a double level).
inline void float_targets(int n, const double* tx, const double* ty, const double* tz, const SourceArrays& a,
                          Vf (*tf)[3]) {
  for (int i = 0; i < n; ++i) {
    tf[i][0] = a.single() ? fset(float(tx[i] - a.origin[0])) : fzero();
    tf[i][1] = a.single() ? fset(float(ty[i] - a.origin[1])) : fzero();
    tf[i][2] = a.single() ? fset(float(tz[i] - a.origin[2])) : fzero();
  }
}

// The single layer of NT targets over [b, e) of level a, in the level's precision.
template <int NT>
inline void sl_level_block(const Vd (&t)[NT][3], const Vf (&tf)[NT][3], Vd (&acc)[NT][3], std::ptrdiff_t b,
                           std::ptrdiff_t e, const SourceArrays& a) {
  if (a.single())
    sl_block_f<NT>(tf, acc, b, e, a.sx, a.sy, a.sz, a.sax, a.say, a.saz);
  else
    sl_block<NT>(t, acc, b, e, a.x, a.y, a.z, a.ax, a.ay, a.az);
}

// Accumulate the subtracted double layer of NT targets (velocities u) over sources [b, e).
template <int NT>
inline void dl_block(const Vd (&t)[NT][3], const Vd (&u)[NT][3], Vd (&acc)[NT][3], std::ptrdiff_t b, std::ptrdiff_t e,
                     const double* x, const double* y, const double* z, const double* vx, const double* vy,
                     const double* vz, const double* mx, const double* my, const double* mz) {
  const Vd m6 = vset(-6.0);
  for (std::ptrdiff_t p = b; p < e; p += kW) {
    const Vd px = vload(x + p), py = vload(y + p), pz = vload(z + p);
    const Vd ux = vload(vx + p), uy = vload(vy + p), uz = vload(vz + p);
    const Vd nx = vload(mx + p), ny = vload(my + p), nz = vload(mz + p);
    for (int i = 0; i < NT; ++i) {
      const Vd rx = vsub(px, t[i][0]), ry = vsub(py, t[i][1]), rz = vsub(pz, t[i][2]);
      const Vd r2 = vfma(rx, rx, vfma(ry, ry, vmul(rz, rz)));
      const Vd ri = vrsqrt(r2);
      const Vd ri2 = vmul(ri, ri);
      const Vd rv = vfma(rx, vsub(ux, u[i][0]), vfma(ry, vsub(uy, u[i][1]), vmul(rz, vsub(uz, u[i][2]))));
      const Vd rm = vfma(rx, nx, vfma(ry, ny, vmul(rz, nz)));
      const Vd c = vmul(vmul(rv, rm), vmul(vmul(ri2, ri2), vmul(ri, m6)));
      acc[i][0] = vfma(rx, c, acc[i][0]);
      acc[i][1] = vfma(ry, c, acc[i][1]);
      acc[i][2] = vfma(rz, c, acc[i][2]);
    }
  }
}

template <int NT>
inline void load_targets(int i0, const double* tx, const double* ty, const double* tz, Vd (&t)[NT][3],
                         Vd (&acc)[NT][3]) {
  for (int i = 0; i < NT; ++i) {
    t[i][0] = vset(tx[i0 + i]), t[i][1] = vset(ty[i0 + i]), t[i][2] = vset(tz[i0 + i]);
    acc[i][0] = acc[i][1] = acc[i][2] = vzero();
  }
}

template <int NT>
inline void store(int i0, const Vd (&acc)[NT][3], double* out) {
  for (int i = 0; i < NT; ++i)
    for (int k = 0; k < 3; ++k) out[3 * (i0 + i) + k] += vsum(acc[i][k]);
}

}  // namespace
#endif

#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
namespace {

// Sources per tile: the six (nine) source arrays of a tile stay in L2 while all targets of a
// group sweep it. Each target still accumulates its sources in increasing order into the
// same lanes, so tiling does not change a single bit of the result.
constexpr std::ptrdiff_t kTile = 2048;
constexpr int kGroup = 16;

template <class Block>
void tiled(int nt, const double* tx, const double* ty, const double* tz, std::ptrdiff_t n, double* out, Block&& block) {
  for (int g0 = 0; g0 < nt; g0 += kGroup) {
    const int ng = std::min(kGroup, nt - g0);
    Vd t[kGroup][3], acc[kGroup][3];
    for (int i = 0; i < ng; ++i) {
      t[i][0] = vset(tx[g0 + i]), t[i][1] = vset(ty[g0 + i]), t[i][2] = vset(tz[g0 + i]);
      acc[i][0] = acc[i][1] = acc[i][2] = vzero();
    }
    for (std::ptrdiff_t b = 0; b < n; b += kTile) {
      const std::ptrdiff_t e = std::min(n, b + kTile);
      int i = 0;
      for (; i + 2 <= ng; i += 2) {
        Vd tt[2][3] = {{t[i][0], t[i][1], t[i][2]}, {t[i + 1][0], t[i + 1][1], t[i + 1][2]}};
        Vd aa[2][3] = {{acc[i][0], acc[i][1], acc[i][2]}, {acc[i + 1][0], acc[i + 1][1], acc[i + 1][2]}};
        block(g0 + i, tt, aa, b, e);
        for (int k = 0; k < 3; ++k) acc[i][k] = aa[0][k], acc[i + 1][k] = aa[1][k];
      }
      if (i < ng) {
        Vd tt[1][3] = {{t[i][0], t[i][1], t[i][2]}};
        Vd aa[1][3] = {{acc[i][0], acc[i][1], acc[i][2]}};
        block(g0 + i, tt, aa, b, e);
        for (int k = 0; k < 3; ++k) acc[i][k] = aa[0][k];
      }
    }
    for (int i = 0; i < ng; ++i)
      for (int k = 0; k < 3; ++k) out[3 * (g0 + i) + k] += vsum(acc[i][k]);
  }
}

}  // namespace
#endif

void sum_single_layer(int nt, const double* tx, const double* ty, const double* tz, std::ptrdiff_t n, const double* x,
                      const double* y, const double* z, const double* fx, const double* fy, const double* fz,
                      double* out) {
  assert(n % kBatchPad == 0);
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  tiled(nt, tx, ty, tz, n, out, [&](int, const auto& t, auto& acc, std::ptrdiff_t b, std::ptrdiff_t e) {
    constexpr int NT = std::extent_v<std::remove_reference_t<decltype(t)>>;
    sl_block<NT>(t, acc, b, e, x, y, z, fx, fy, fz);
  });
#else
  for (int i = 0; i < nt; ++i) {
    const double t[3] = {tx[i], ty[i], tz[i]};
    single_layer_scalar(t, 0, n, x, y, z, fx, fy, fz, out + 3 * i);
  }
#endif
}

void sum_double_layer(int nt, const double* tx, const double* ty, const double* tz, const double* vt, std::ptrdiff_t n,
                      const double* x, const double* y, const double* z, const double* vx, const double* vy,
                      const double* vz, const double* mx, const double* my, const double* mz, double* out) {
  assert(n % kBatchPad == 0);
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  tiled(nt, tx, ty, tz, n, out, [&](int i0, const auto& t, auto& acc, std::ptrdiff_t b, std::ptrdiff_t e) {
    constexpr int NT = std::extent_v<std::remove_reference_t<decltype(t)>>;
    Vd u[NT][3];
    for (int j = 0; j < NT; ++j)
      for (int k = 0; k < 3; ++k) u[j][k] = vset(vt[3 * (i0 + j) + k]);
    dl_block<NT>(t, u, acc, b, e, x, y, z, vx, vy, vz, mx, my, mz);
  });
#else
  for (int i = 0; i < nt; ++i) {
    const double t[3] = {tx[i], ty[i], tz[i]};
    double_layer_scalar(t, vt + 3 * i, 0, n, x, y, z, vx, vy, vz, mx, my, mz, out + 3 * i);
  }
#endif
}

void sum_single_layer_runs(int nt, const double* tx, const double* ty, const double* tz, const SourceArrays* L,
                           const SourceRun* runs, int nr, double* out) {
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  auto go = [&](auto NTc) {
    constexpr int NT = decltype(NTc)::value;
    Vd t[NT][3], acc[NT][3];
    Vf tf[3][NT][3];
    load_targets<NT>(0, tx, ty, tz, t, acc);
    for (int l = 0; l < 3; ++l) float_targets(NT, tx, ty, tz, L[l], tf[l]);
    for (int r = 0; r < nr; ++r) {
      const int l = runs[r].level;
      sl_level_block<NT>(t, tf[l], acc, runs[r].begin, runs[r].end, L[l]);
    }
    store<NT>(0, acc, out);
  };
  if (nt == 2)
    go(std::integral_constant<int, 2>{});
  else
    go(std::integral_constant<int, 1>{});
#else
  for (int i = 0; i < nt; ++i) {
    const double t[3] = {tx[i], ty[i], tz[i]};
    for (int r = 0; r < nr; ++r) single_layer_scalar_run(t, L[runs[r].level], runs[r], out + 3 * i);
  }
#endif
}

void sum_double_layer_runs(int nt, const double* tx, const double* ty, const double* tz, const double* vt,
                           const SourceArrays* L, const SourceRun* runs, int nr, double* out) {
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  auto go = [&](auto NTc) {
    constexpr int NT = decltype(NTc)::value;
    Vd t[NT][3], acc[NT][3], u[NT][3];
    load_targets<NT>(0, tx, ty, tz, t, acc);
    for (int j = 0; j < NT; ++j)
      for (int k = 0; k < 3; ++k) u[j][k] = vset(vt[3 * j + k]);
    for (int r = 0; r < nr; ++r) {
      const SourceArrays& a = L[runs[r].level];
      dl_block<NT>(t, u, acc, runs[r].begin, runs[r].end, a.x, a.y, a.z, a.ax, a.ay, a.az, a.bx, a.by, a.bz);
    }
    store<NT>(0, acc, out);
  };
  if (nt == 2)
    go(std::integral_constant<int, 2>{});
  else
    go(std::integral_constant<int, 1>{});
#else
  for (int i = 0; i < nt; ++i) {
    const double t[3] = {tx[i], ty[i], tz[i]};
    for (int r = 0; r < nr; ++r) {
      const SourceArrays& a = L[runs[r].level];
      double_layer_scalar(t, vt + 3 * i, runs[r].begin, runs[r].end, a.x, a.y, a.z, a.ax, a.ay, a.az, a.bx, a.by, a.bz,
                          out + 3 * i);
    }
  }
#endif
}

#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
namespace {

// The tile sweep shared by the tiled run sums: block(pair, t, acc, level arrays, b, e) adds the
// sources [b, e) of one level to the pair's accumulators.
template <bool kDl>
void runs_tiled(int nt, const double* tx, const double* ty, const double* tz, const double* vt, const SourceArrays* L,
                const std::vector<SourceRun>* runs, const std::ptrdiff_t tile[3], double* out) {
  constexpr int kMaxPairs = kGroup / 2;
  const int np = (nt + 1) / 2;
  assert(np <= kMaxPairs);
  Vd t[kGroup][3], acc[kGroup][3], u[kGroup][3];
  Vf tf[3][kGroup][3];
  for (int i = 0; i < nt; ++i) {
    t[i][0] = vset(tx[i]), t[i][1] = vset(ty[i]), t[i][2] = vset(tz[i]);
    for (int k = 0; k < 3; ++k) acc[i][k] = vzero(), u[i][k] = kDl ? vset(vt[3 * i + k]) : vzero();
  }
  if constexpr (!kDl)
    for (int l = 0; l < 3; ++l) float_targets(nt, tx, ty, tz, L[l], tf[l]);
  std::size_t cursor[kMaxPairs] = {};
  for (std::ptrdiff_t j = 0;; ++j) {
    bool more = false;
    for (int k = 0; k < np; ++k) {
      const std::vector<SourceRun>& r = runs[k];
      const int i = 2 * k, n = std::min(2, nt - i);
      while (cursor[k] < r.size()) {
        const SourceRun& run = r[cursor[k]];
        const std::ptrdiff_t lo = j * tile[run.level], hi = lo + tile[run.level];
        more = true;
        if (run.begin >= hi) break;  // starts in a later tile
        const std::ptrdiff_t b = std::max(run.begin, lo), e = std::min(run.end, hi);
        const SourceArrays& a = L[run.level];
        auto go = [&](auto NTc) {
          constexpr int NT = decltype(NTc)::value;
          Vd tt[NT][3], aa[NT][3];
          for (int q = 0; q < NT; ++q)
            for (int c = 0; c < 3; ++c) tt[q][c] = t[i + q][c], aa[q][c] = acc[i + q][c];
          if constexpr (kDl) {
            Vd uu[NT][3];
            for (int q = 0; q < NT; ++q)
              for (int c = 0; c < 3; ++c) uu[q][c] = u[i + q][c];
            dl_block<NT>(tt, uu, aa, b, e, a.x, a.y, a.z, a.ax, a.ay, a.az, a.bx, a.by, a.bz);
          } else {
            Vf ff[NT][3];
            for (int q = 0; q < NT; ++q)
              for (int c = 0; c < 3; ++c) ff[q][c] = tf[run.level][i + q][c];
            sl_level_block<NT>(tt, ff, aa, b, e, a);
          }
          for (int q = 0; q < NT; ++q)
            for (int c = 0; c < 3; ++c) acc[i + q][c] = aa[q][c];
        };
        if (b < e) {
          if (n == 2)
            go(std::integral_constant<int, 2>{});
          else
            go(std::integral_constant<int, 1>{});
        }
        if (run.end > hi) break;  // continues in the next tile
        ++cursor[k];
      }
    }
    if (!more) break;
  }
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] += vsum(acc[i][k]);
}

}  // namespace
#endif

void sum_single_layer_runs_tiled(int nt, const double* tx, const double* ty, const double* tz, const SourceArrays* L,
                                 const std::vector<SourceRun>* runs, const std::ptrdiff_t tile[3], double* out) {
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  runs_tiled<false>(nt, tx, ty, tz, nullptr, L, runs, tile, out);
#else
  (void)tile;
  for (int i = 0; i < nt; i += 2) {
    const std::vector<SourceRun>& r = runs[i / 2];
    sum_single_layer_runs(std::min(2, nt - i), tx + i, ty + i, tz + i, L, r.data(), static_cast<int>(r.size()),
                          out + 3 * i);
  }
#endif
}

void sum_double_layer_runs_tiled(int nt, const double* tx, const double* ty, const double* tz, const double* vt,
                                 const SourceArrays* L, const std::vector<SourceRun>* runs,
                                 const std::ptrdiff_t tile[3], double* out) {
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  runs_tiled<true>(nt, tx, ty, tz, vt, L, runs, tile, out);
#else
  (void)tile;
  for (int i = 0; i < nt; i += 2) {
    const std::vector<SourceRun>& r = runs[i / 2];
    sum_double_layer_runs(std::min(2, nt - i), tx + i, ty + i, tz + i, vt + 3 * i, L, r.data(),
                          static_cast<int>(r.size()), out + 3 * i);
  }
#endif
}

}  // namespace capsim::fluid
