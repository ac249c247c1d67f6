#include "orchestrator/stepping/motion_tracking.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "geometry/curved_geometry.hpp"
#include "geometry/p2_shape.hpp"

namespace capsim::orch {

Eigen::Vector3d continue_principal_axis(const Eigen::Matrix3d& second_moment, const Eigen::Vector3d& previous) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(second_moment);
  if (es.info() != Eigen::Success || !second_moment.allFinite())
    throw std::invalid_argument("continue_principal_axis: the second moment is not a finite symmetric matrix");
  const Eigen::Vector3d lambda = es.eigenvalues();
  const Eigen::Matrix3d V = es.eigenvectors();
  const double scale = lambda.cwiseAbs().maxCoeff();
  if (!(scale > 0)) return previous;  // no shape at all: nothing to follow
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(V.col(i).dot(previous)) > std::abs(V.col(best).dot(previous))) best = i;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  int cluster = 0;
  for (int j = 0; j < 3; ++j)
    if (std::abs(lambda(j) - lambda(best)) <= kDegenerateGap * scale) {
      axis += V.col(j).dot(previous) * V.col(j);  // projection onto the degenerate eigenspace
      ++cluster;
    }
  if (cluster == 1 || axis.norm() < 1e-12) axis = V.col(best);
  axis.normalize();
  return axis.dot(previous) < 0 ? Eigen::Vector3d(-axis) : axis;
}

TrackedRank tracked_rank(const Eigen::Matrix3d& second_moment, const Eigen::Vector3d& axis) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(second_moment, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d lambda = es.eigenvalues();  // ascending
  const double gap = kSwapGap * lambda.cwiseAbs().maxCoeff(), q = axis.dot(second_moment * axis) / axis.squaredNorm();
  const bool longest = q >= lambda(2) - gap, shortest = q <= lambda(0) + gap;
  if (longest == shortest) return TrackedRank::kContinued;  // a sphere, or the middle axis
  return longest ? TrackedRank::kLongest : TrackedRank::kShortest;
}

Eigen::Vector3d track_principal_axis(const Eigen::Matrix3d& second_moment, const Eigen::Vector3d& previous,
                                     TrackedRank rank) {
  const Eigen::Vector3d continued = continue_principal_axis(second_moment, previous);
  if (rank == TrackedRank::kContinued) return continued;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(second_moment);
  const Eigen::Vector3d lambda = es.eigenvalues();  // ascending
  const double scale = lambda.cwiseAbs().maxCoeff();
  const int target = rank == TrackedRank::kLongest ? 2 : 0;
  if (std::abs(continued.dot(second_moment * continued) - lambda(target)) <= kSwapGap * scale) return continued;
  // A swap: another physical axis now holds the rank (its degenerate partners' span, if any).
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j)
    if (std::abs(lambda(j) - lambda(target)) <= kDegenerateGap * scale)
      axis += es.eigenvectors().col(j).dot(previous) * es.eigenvectors().col(j);
  if (axis.norm() < 1e-12) axis = es.eigenvectors().col(target);
  axis.normalize();
  const bool z_decides = std::abs(previous(2)) >= kSwapSignZ && std::abs(axis(2)) >= kSwapSignZ;
  const bool flip = z_decides ? axis(2) * previous(2) < 0 : axis.dot(previous) < 0;
  return flip ? Eigen::Vector3d(-axis) : axis;
}

double angle_to_vorticity_deg(const Eigen::Vector3d& v) {
  // atan2 keeps full precision near 0° and 90°, where acos(|v_z|/|v|) does not.
  return std::atan2(std::hypot(v(0), v(1)), std::abs(v(2))) * 180.0 / std::numbers::pi;
}

MotionSurface make_motion_surface(const geo::Points& X, const geo::Triangles& T, bool curved) {
  if (T.cols() != 3 && T.cols() != 6)
    throw std::invalid_argument("make_motion_surface: T must have 3 or 6 columns, has " + std::to_string(T.cols()));
  if (!curved) return {X, T.leftCols(3)};
  if (T.cols() == 6) return {X, T};
  MotionSurface s;
  s.X = geo::lift_to_p2(X, T, geo::EdgeTopology(T), s.T);
  return s;
}

namespace {

Eigen::Vector3d node(const MotionSurface& s, int e, int k) { return s.X.row(s.T(e, k)).transpose(); }

/// Position and tangents of element e at (ξ, η).
void map_element(const MotionSurface& s, int e, double xi, double eta, Eigen::Vector3d& x, Eigen::Vector3d& a1,
                 Eigen::Vector3d& a2) {
  if (s.T.cols() == 3) {
    const Eigen::Vector3d x0 = node(s, e, 0);
    a1 = node(s, e, 1) - x0, a2 = node(s, e, 2) - x0;
    x = x0 + xi * a1 + eta * a2;
    return;
  }
  const geo::P2Shape sh = geo::p2_shape(xi, eta);
  x.setZero(), a1.setZero(), a2.setZero();
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d xk = node(s, e, k);
    x += sh.N(k) * xk, a1 += sh.dxi(k) * xk, a2 += sh.deta(k) * xk;
  }
}

/// Solve x(ξ, η) = o + s·d on element e by Newton from (ξ, η, s) = start; nullopt if it does
/// not converge or the ray is tangent there.
std::optional<Eigen::Vector3d> newton_hit(const MotionSurface& s, int e, const Eigen::Vector3d& o,
                                          const Eigen::Vector3d& d, Eigen::Vector3d u, double size) {
  for (int it = 0; it < 30; ++it) {
    Eigen::Vector3d x, a1, a2;
    map_element(s, e, u(0), u(1), x, a1, a2);
    Eigen::Matrix3d J;
    J << a1, a2, -d;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(J);
    if (!lu.isInvertible()) return std::nullopt;
    const Eigen::Vector3d step = lu.solve(-(x - o - u(2) * d));
    u += step;
    if (std::abs(step(2)) <= 1e-14 * size && step.head<2>().cwiseAbs().maxCoeff() <= 1e-13) return u;
  }
  return std::nullopt;
}

}  // namespace

Eigen::Vector3d point_at(const MotionSurface& s, const SurfaceLocation& p) {
  if (p.element < 0 || p.element >= s.T.rows())
    throw std::out_of_range("point_at: element " + std::to_string(p.element) + " not in the surface");
  Eigen::Vector3d x, a1, a2;
  map_element(s, p.element, p.xi, p.eta, x, a1, a2);
  return x;
}

RayHit intersect_ray(const MotionSurface& surface, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  // Everything relative to the origin (the centroid, for the tip): a capsule hundreds of radii from
  // the frame's origin keeps its digits, and the Newton test below, relative to the size, can pass.
  const MotionSurface s{surface.X.rowwise() - origin.transpose(), surface.T};
  const Eigen::Vector3d d = direction.normalized();
  const double size = s.X.rowwise().norm().maxCoeff();
  const bool curved = s.T.cols() == 6;
  // Flat facets: exact (Möller–Trumbore); curved elements: every facet the ray passes near
  // (barycentric margin 0.5) seeds a Newton solve, kept if it lands inside its element. Should no
  // Newton solve land (a ray grazing an edge), the nearest flat-facet hit stands in.
  const double margin = curved ? 0.5 : 1e-12, inside = 1e-10;
  RayHit best, flat;
  best.distance = flat.distance = std::numeric_limits<double>::infinity();
  for (int e = 0; e < s.T.rows(); ++e) {
    const Eigen::Vector3d x0 = node(s, e, 0), e1 = node(s, e, 1) - x0, e2 = node(s, e, 2) - x0;
    Eigen::Matrix3d A;
    A << e1, e2, -d;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
    if (!lu.isInvertible()) continue;
    Eigen::Vector3d u = lu.solve(-x0);  // (ξ, η, s)
    if (u(0) < -margin || u(1) < -margin || u(0) + u(1) > 1 + margin || u(2) <= 0) continue;
    if (u(0) >= -1e-12 && u(1) >= -1e-12 && u(0) + u(1) <= 1 + 1e-12 && u(2) < flat.distance) {
      flat.at = {e, u(0), u(1)};
      flat.distance = u(2);
    }
    if (curved) {
      const auto refined = newton_hit(s, e, Eigen::Vector3d::Zero(), d, u, size);
      if (!refined) continue;
      u = *refined;
      if (u(0) < -inside || u(1) < -inside || u(0) + u(1) > 1 + inside || u(2) <= 0) continue;
    }
    if (u(2) < best.distance) {
      best.at = {e, u(0), u(1)};
      best.distance = u(2);
    }
  }
  if (best.at.element < 0) best = flat;
  if (best.at.element < 0)
    throw std::invalid_argument(
        "intersect_ray: the ray from the origin meets no element (origin outside the surface?)");
  best.x = origin + point_at(s, best.at);
  return best;
}

}  // namespace capsim::orch
