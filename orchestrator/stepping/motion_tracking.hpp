// The capsule's orientation and membrane rotation at one instant (seed §6.2.4, §7.2.3): a
// principal axis of the inertia ellipsoid, its tip M(t) where the axis from the centroid O leaves
// the membrane, a material point A(t) of the membrane, and the angles ζ = (axis, e_z) and
// ξ = (OA, e_z), both in [0°, 90°] (an axis is a line: its sign does not matter).
// Which axis: the seed's, by rank (L1 > L2 > L3, §6.2.4 and §7.2.3) — v1, the LONGEST, of a
// prolate (§6.3.4: ζ_max is "the maximum angle between the capsule longest principal axis v1 and
// the vorticity axis") and v3, the SHORTEST, of an oblate (§7.2.3), whatever physical axis holds
// that rank now. Following one eigenvector by continuity instead ends on the wrong axis: when L1 and L2 cross during a
// transient, the followed axis becomes v2 and stays there (C2SK, ζ0 = 45°, Ca_s = 0.6, P1 s = 3:
// it ended in the shear plane, ζ ≈ 87°, while v1 rolled on the vorticity axis). Continuity still
// sets the sign (the tip stays at one end) and breaks ties (a hysteresis of kSwapGap: two nearly
// equal axes do not alternate from step to step; a sphere keeps its axis).
#pragma once

#include <Eigen/Core>

#include "geometry/mesh.hpp"

namespace capsim::orch {

/// Relative eigenvalue gap below which two principal axes count as one degenerate pair.
inline constexpr double kDegenerateGap = 1e-9;

/// Relative eigenvalue margin (of max|λ|) by which another principal axis must pass the tracked
/// one to take its rank: 1e-3 in the second moment is 5e-4 in L, far below the L1/L2 − 1 ≥ 1 % of
/// the crossings the sweeps meet and far above the second moment's rounding.
inline constexpr double kSwapGap = 1e-3;

/// |axis_z| below which a swapped axis lies in the shear plane and takes its sign from continuity.
inline constexpr double kSwapSignZ = 1e-3;

/// Which principal axis is tracked: the longest (v1: a prolate's revolution axis), the shortest
/// (v3: an oblate's), or, for a shape where the start axis holds neither rank by kSwapGap (a
/// sphere), the eigenvector that continues the previous one.
enum class TrackedRank { kLongest, kShortest, kContinued };

/// The rank `axis` (unit) holds in the symmetric `second_moment`: kLongest if its Rayleigh
/// quotient is within kSwapGap·max|λ| of the largest eigenvalue and not of the smallest,
/// kShortest the other way round, otherwise kContinued.
TrackedRank tracked_rank(const Eigen::Matrix3d& second_moment, const Eigen::Vector3d& axis);

/// The tracked axis after `previous` (unit): kContinued: continue_principal_axis. kLongest /
/// kShortest: the eigenvector of the largest / smallest eigenvalue (the projection of `previous`
/// onto its eigenspace when degenerate), unless the continued eigenvector's eigenvalue lies within
/// kSwapGap·max|λ| of it (then the continued one). Signed so that axis·previous ≥ 0, except on a
/// swap (the axis chosen is not the one nearest previous, so nearly ⊥ it): then axis_z keeps the
/// sign of previous_z where both exceed kSwapSignZ, since a swap is not a crossing of the shear
/// plane (the regime test reads crossings from the sign of axis_z, motion_analysis.hpp).
Eigen::Vector3d track_principal_axis(const Eigen::Matrix3d& second_moment, const Eigen::Vector3d& previous,
                                     TrackedRank rank);

/// The unit eigenvector of the symmetric `second_moment` (3×3, e.g. ∫(x−c)(x−c)ᵀ dV) that
/// continues the unit axis `previous`: the eigenvector with the largest |v·previous|, or, when its
/// eigenvalue lies within kDegenerateGap·max|λ| of others, the projection of `previous` onto
/// their common eigenspace (a sphere keeps its axis); signed so that axis·previous ≥ 0.
Eigen::Vector3d continue_principal_axis(const Eigen::Matrix3d& second_moment, const Eigen::Vector3d& previous);

/// Angle in degrees, in [0, 90], between the line along `v` (non-zero) and e_z.
double angle_to_vorticity_deg(const Eigen::Vector3d& v);

/// A point of a wall surface: element index and reference coordinates (ξ, η) in it.
struct SurfaceLocation {
  int element = -1;
  double xi = 0, eta = 0;
};

/// The surface the motion points lie on: X #nodes×3 and T #elements×3 (flat facets) or ×6
/// (P2 elements, mesh.hpp order). Element e is element e of the wall it was made from.
struct MotionSurface {
  geo::Points X;
  geo::Triangles T;
};

/// The wall (X #nodes×3, T #elements×3 or ×6) as a motion surface: `curved` lifts a P1 wall to
/// the P2 surface of geometry/curved_geometry.hpp (the fluid's integration surface) and keeps a
/// P2 wall as it is; otherwise the flat vertex triangles.
MotionSurface make_motion_surface(const geo::Points& X, const geo::Triangles& T, bool curved);

/// Position of `p` on `s`.
Eigen::Vector3d point_at(const MotionSurface& s, const SurfaceLocation& p);

struct RayHit {
  SurfaceLocation at;
  Eigen::Vector3d x;    ///< the intersection point
  double distance = 0;  ///< |x − origin| along the unit direction
};

/// Nearest intersection of the ray origin + s·direction (s > 0) with `s`: exact on flat facets,
/// Newton on the quadratic elements started from the flat facet's hit (the flat hit where no
/// Newton solve lands), computed relative to `origin` so that a surface far from the frame's
/// origin loses no digits. Throws std::invalid_argument if the ray meets no element (origin
/// outside a closed surface).
RayHit intersect_ray(const MotionSurface& s, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

}  // namespace capsim::orch
