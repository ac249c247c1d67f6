// Chebyshev points and barycentric Lagrange basis (see chebyshev.hpp).
#include "fluid_solver/treecode/chebyshev.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace capsim::fluid {

void chebyshev_points(int n, double* t) {
  if (n == 0) {
    t[0] = 0.0;
    return;
  }
  for (int j = 0; j <= n; ++j) t[j] = std::cos(j * std::numbers::pi / n);
}

void chebyshev_basis(int n, const double* t, double u, double* l) {
  if (n == 0) {
    l[0] = 1.0;
    return;
  }
  double sum = 0.0;
  for (int j = 0; j <= n; ++j) {
    const double d = u - t[j];
    if (d == 0.0) {
      for (int i = 0; i <= n; ++i) l[i] = i == j ? 1.0 : 0.0;
      return;
    }
    const double w = ((j & 1) ? -1.0 : 1.0) * ((j == 0 || j == n) ? 0.5 : 1.0);
    l[j] = w / d;
    sum += l[j];
  }
  const double inv = 1.0 / sum;
  for (int j = 0; j <= n; ++j) l[j] *= inv;
}

double bernstein_rho(double delta) { return delta + std::sqrt(std::max(0.0, delta * delta - 1.0)); }

}  // namespace capsim::fluid
