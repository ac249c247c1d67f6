// Meshes of rigid confining walls (issue 29): tube, rectangular duct, the constricted square
// channel of Park & Dimitrakopoulos (2013), a plane patch. All conduits run along e_x with the
// cross-section centred on the x axis; sizes are in units of the capsule's equal-volume radius
// (ℓ = 1). A conduit is a sequence of rings (closed loops of nodes around e_x) swept along its
// meridian — the inlet cap from its centre out, the lateral wall downstream, a step inward or
// outward, the outlet cap back to its centre — and consecutive rings are stitched into triangles
// by their arclength parameter, so rings of different node counts join without gaps.
// Convention: normals point into the fluid (wall_mesh.hpp); the caps close the conduit so that
// the single layer's solvability (zero net flux through a closed wall) is explicit.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/walls/wall_mesh.hpp"

namespace capsim::geo {

/// Axial spacing graded away from x = center: h(x) = min(h0 (1 + growth |x − center|), h_max).
struct AxialGrading {
  double h0 = 0.25;     ///< spacing at `center` (and the node spacing around the cross-section)
  double center = 0.0;  ///< where the spacing is finest (the capsule's start)
  double growth = 0.0;  ///< relative growth of h per unit distance (0: uniform)
  double h_max = 0.25;  ///< largest axial spacing (≥ h0); elements stretch up to h_max/h0
  void validate() const;
  /// Stations x_min = x_0 < … < x_n = x_max with the graded spacing, rescaled on each side of
  /// `center` to end exactly at the ends. Throws unless x_min < x_max.
  std::vector<double> stations(double x_min, double x_max) const;
};

/// How a capped tube is closed. kDisc: flat discs at x_min and x_max, with a right-angled rim
/// where a continuous P1 traction cannot take both faces' −p n (docs/walls.md: the rim's spurious
/// flow is the tube's largest error). kHemisphere: half-spheres of radius R beyond x_min and
/// x_max, a smooth closed wall (the fluid inside them is as much at rest as a disc's).
enum class TubeCaps { kDisc, kHemisphere };

/// Circular tube y² + z² = R², x ∈ [x_min, x_max]; caps at both ends when `capped`.
struct TubeSpec {
  double radius = 2.0;
  double x_min = -10.0, x_max = 10.0;
  bool capped = true;
  AxialGrading grading;
  TubeCaps caps = TubeCaps::kDisc;
};
RigidWallMesh make_tube(const TubeSpec& spec);

/// Rectangular duct |y| = a, |z| = b (half-widths), x ∈ [x_min, x_max], capped at both ends.
struct DuctSpec {
  double half_width_y = 2.0, half_width_z = 2.0;
  double x_min = -10.0, x_max = 10.0;
  bool capped = true;
  AxialGrading grading;
};
RigidWallMesh make_duct(const DuctSpec& spec);

/// A square channel of half-width `half_width` with a constriction of half-widths (gap_y, gap_z)
/// over x ∈ [−length/2, length/2], flat steps at both ends of it; capped. Park & Dimitrakopoulos
/// (2013) as Basilisk's lagrangian_caps tabulates it: channel side 4a, gap side 2a, length 2a,
/// i.e. half_width = 2, gap_y = gap_z = 1, length = 2 for a capsule of radius a = 1.
struct ConstrictionSpec {
  double half_width = 2.0;
  double gap_y = 1.0, gap_z = 1.0;
  double length = 2.0;
  double x_min = -12.0, x_max = 12.0;
  AxialGrading grading;  ///< center: the finest axial spacing (the constriction, 0)
};
RigidWallMesh make_constriction(const ConstrictionSpec& spec);

/// The outline of a plane patch: a disc of radius `radius`, or the square of half-side `radius`
/// (|x − cx|, |y − cy| ≤ radius), both graded from the centre.
enum class PlaneShape { kDisc, kSquare };

/// Plane wall z = 0 (fluid at z > 0): the disc (or square) of radius `radius` about (cx, cy),
/// rings of radius r_{m+1} = r_m + h(r_m), h(r) = min(h0 (1 + growth r), h_max), so the mesh is
/// finest under the capsule. Open (its rim is a free edge).
struct PlaneSpec {
  double radius = 10.0;
  double cx = 0.0, cy = 0.0;
  double h0 = 0.25, growth = 0.0, h_max = 1.0;
  PlaneShape shape = PlaneShape::kDisc;
};
RigidWallMesh make_plane_patch(const PlaneSpec& spec);

}  // namespace capsim::geo
