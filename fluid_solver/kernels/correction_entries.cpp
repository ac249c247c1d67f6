// Correction-point kernel entries (see correction_entries.hpp).
#include "fluid_solver/kernels/correction_entries.hpp"

#include <cassert>
#include <cmath>

#include "fluid_solver/kernels/simd.hpp"
#include "fluid_solver/kernels/stokeslet_batch.hpp"

namespace capsim::fluid {
namespace {

template <bool kSl, bool kDl>
void entries(std::ptrdiff_t n, const double* rx_, const double* ry_, const double* rz_, const double* ax_,
             const double* ay_, const double* az_, const double* W_, double* const* j, double* const* k) {
#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
  using namespace simd;
  const Vd m6 = vset(-6.0);
  for (std::ptrdiff_t p = 0; p < n; p += kW) {
    const Vd rx = vload(rx_ + p), ry = vload(ry_ + p), rz = vload(rz_ + p);
    const Vd ax = vload(ax_ + p), ay = vload(ay_ + p), az = vload(az_ + p);
    const Vd W = vload(W_ + p);
    const Vd r2 = vfma(rx, rx, vfma(ry, ry, vmul(rz, rz)));
    const Vd ri = vrsqrt(r2);
    const Vd ri2 = vmul(ri, ri);
    if constexpr (kSl) {
      const Vd jac = vsqrt(vfma(ax, ax, vfma(ay, ay, vmul(az, az))));
      const Vd wj = vmul(vmul(W, jac), vmul(ri2, ri));  // J = I/r + r r/r³
      vstore(j[0] + p, vmul(wj, vfma(rx, rx, r2)));
      vstore(j[1] + p, vmul(wj, vfma(ry, ry, r2)));
      vstore(j[2] + p, vmul(wj, vfma(rz, rz, r2)));
      vstore(j[3] + p, vmul(wj, vmul(rx, ry)));
      vstore(j[4] + p, vmul(wj, vmul(ry, rz)));
      vstore(j[5] + p, vmul(wj, vmul(rx, rz)));
    }
    if constexpr (kDl) {
      const Vd ra = vfma(rx, ax, vfma(ry, ay, vmul(rz, az)));
      const Vd wk = vmul(vmul(m6, vmul(W, ra)), vmul(vmul(ri2, ri2), ri));
      vstore(k[0] + p, vmul(wk, vmul(rx, rx)));
      vstore(k[1] + p, vmul(wk, vmul(ry, ry)));
      vstore(k[2] + p, vmul(wk, vmul(rz, rz)));
      vstore(k[3] + p, vmul(wk, vmul(rx, ry)));
      vstore(k[4] + p, vmul(wk, vmul(ry, rz)));
      vstore(k[5] + p, vmul(wk, vmul(rx, rz)));
    }
  }
#else
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    const double rx = rx_[p], ry = ry_[p], rz = rz_[p], ax = ax_[p], ay = ay_[p], az = az_[p];
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double ri = 1.0 / std::sqrt(r2);
    if constexpr (kSl) {
      const double wj = W_[p] * std::sqrt(ax * ax + ay * ay + az * az) * ri * ri * ri;
      j[0][p] = wj * (rx * rx + r2), j[1][p] = wj * (ry * ry + r2), j[2][p] = wj * (rz * rz + r2);
      j[3][p] = wj * rx * ry, j[4][p] = wj * ry * rz, j[5][p] = wj * rx * rz;
    }
    if constexpr (kDl) {
      const double wk = -6.0 * W_[p] * (rx * ax + ry * ay + rz * az) * ri * ri * ri * ri * ri;
      k[0][p] = wk * rx * rx, k[1][p] = wk * ry * ry, k[2][p] = wk * rz * rz;
      k[3][p] = wk * rx * ry, k[4][p] = wk * ry * rz, k[5][p] = wk * rx * rz;
    }
  }
#endif
}

}  // namespace

void correction_entries(std::ptrdiff_t n, const double* rx, const double* ry, const double* rz, const double* ax,
                        const double* ay, const double* az, const double* W, double* const* j, double* const* k) {
  assert(n % kBatchPad == 0);
  if (j && k)
    entries<true, true>(n, rx, ry, rz, ax, ay, az, W, j, k);
  else if (j)
    entries<true, false>(n, rx, ry, rz, ax, ay, az, W, j, k);
  else if (k)
    entries<false, true>(n, rx, ry, rz, ax, ay, az, W, j, k);
}

}  // namespace capsim::fluid
