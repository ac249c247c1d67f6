// Equivalent ellipsoid of inertia and Taylor parameters (seed Eq. 4.6, 6.7; docs/outputs.md).
// A solid ellipsoid of semi-axes L_i has second moment S = V/5 · diag(L_i²) in its principal
// frame, so L_i = sqrt(5 λ_i / V) with λ_i the eigenvalues of S. Axis signs are fixed so that
// each of v1, v2 has its largest-magnitude component positive and v3 = v1 × v2 (right-handed).
#include "geometry/ellipsoid.hpp"

#include <Eigen/Geometry>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace capsim::geo {
namespace {

double taylor(double a, double b) { return a + b > 0.0 ? (a - b) / (a + b) : 0.0; }

void fix_sign(Eigen::Ref<Eigen::Vector3d> v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  if (v(k) < 0) v = -v;
}

}  // namespace

InertiaEllipsoid inertia_ellipsoid(const VolumeMoments& m) {
  if (!(m.volume > 0.0) || !std::isfinite(m.volume))
    throw std::invalid_argument("inertia_ellipsoid: volume = " + std::to_string(m.volume) +
                                " (must be > 0: closed surface with outward normals)");
  if (!m.second_moment.allFinite()) throw std::invalid_argument("inertia_ellipsoid: non-finite second moment");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.second_moment);
  if (eig.info() != Eigen::Success) throw std::runtime_error("inertia_ellipsoid: eigen-decomposition failed");
  // Eigen sorts ascending; reverse to L1 ≥ L2 ≥ L3.
  InertiaEllipsoid out;
  for (int i = 0; i < 3; ++i) {
    const double lambda = std::max(0.0, eig.eigenvalues()(2 - i));  // round-off can give −0
    out.L(i) = std::sqrt(5.0 * lambda / m.volume);
    out.v.col(i) = eig.eigenvectors().col(2 - i);
  }
  fix_sign(out.v.col(0));
  fix_sign(out.v.col(1));
  out.v.col(2) = out.v.col(0).cross(out.v.col(1)).normalized();
  return out;
}

TaylorParameters taylor_parameters(const InertiaEllipsoid& e) {
  TaylorParameters t;
  t.D12 = taylor(e.L(0), e.L(1));
  t.D13 = taylor(e.L(0), e.L(2));
  t.D23 = taylor(e.L(1), e.L(2));

  // In-plane pair: drop the axis with the largest |e_z| component (ties: the later one, so a
  // body with its axes on e_x, e_y, e_z keeps the natural pair).
  int out_of_plane = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(e.v(2, i)) >= std::abs(e.v(2, out_of_plane))) out_of_plane = i;
  std::array<int, 2> pair{};
  for (int i = 0, k = 0; i < 3; ++i)
    if (i != out_of_plane) pair[static_cast<std::size_t>(k++)] = i;
  const int a = e.L(pair[0]) >= e.L(pair[1]) ? pair[0] : pair[1];
  const int b = a == pair[0] ? pair[1] : pair[0];
  t.Dxy = taylor(e.L(a), e.L(b));

  // Angle of the longer in-plane axis's xy-projection from e_x, folded into (−90°, 90°].
  const double x = e.v(0, a), y = e.v(1, a);
  double theta = (x == 0.0 && y == 0.0) ? 0.0 : std::atan2(y, x) * 180.0 / std::numbers::pi;
  if (theta > 90.0) theta -= 180.0;
  if (theta <= -90.0) theta += 180.0;
  t.theta_deg = theta;
  return t;
}

}  // namespace capsim::geo
