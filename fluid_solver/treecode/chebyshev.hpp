// Chebyshev points of the second kind t_j = cos(jπ/n), j = 0..n, on [−1, 1] and the Lagrange
// basis through them in barycentric form, l_j(u) = (w_j/(u − t_j)) / Σ_i w_i/(u − t_i),
// w_j = (−1)^j (halved at j = 0, n), exact (l_j = δ_ij) when u hits a point. Degree n = 0 is
// the single point 0 with l_0 = 1. The treecode (proxy_sources.hpp) interpolates the kernels
// on tensor grids of these points; interpolation of a function analytic in the Bernstein
// ellipse of parameter ρ converges as ρ^−n (ρ = δ + √(δ² − 1) for a singularity at distance
// δ half-widths from the centre along the axis).
#pragma once

namespace capsim::fluid {

/// Largest degree per axis of the proxy grids.
inline constexpr int kMaxChebyshevDegree = 16;

/// t[0..n]: the n + 1 points of degree n (n in [0, kMaxChebyshevDegree]).
void chebyshev_points(int n, double* t);

/// l[0..n]: the Lagrange basis of degree n at u (u in [−1, 1]; t from chebyshev_points).
void chebyshev_basis(int n, const double* t, double u, double* l);

/// Bernstein-ellipse parameter ρ = δ + √(δ² − 1) of a singularity δ ≥ 1 half-widths away.
double bernstein_rho(double delta);

}  // namespace capsim::fluid
