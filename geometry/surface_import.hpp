// Checks and normal form of a triangle surface given from outside (capsule.shape = "file",
// docs/scenes.md): it must be a closed, connected, consistently oriented 2-manifold with no
// degenerate and no crossing triangles (seed section 3.2: the wall is a closed surface); it is
// then turned outward ((x1−x0)×(x2−x0) pointing out, mesh.hpp), and may be centred on its volume
// centroid and scaled to the equal-volume radius ℓ = 1 (volume 4π/3 of the flat facets, the
// volume the run's `volume` column measures). No I/O: io/surface_files.hpp reads the files and
// turns the indices of a defect into lines of the file.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "geometry/mesh.hpp"

namespace capsim::geo {

/// The first defect found in a surface, in terms of its own arrays.
struct SurfaceDefect {
  std::string problem;  ///< what is wrong, naming the vertex, edge and triangle indices
  int triangle = -1;    ///< the triangle (row of T) it is found at, −1 if none
  int vertex = -1;      ///< the vertex (row of X) it is found at, −1 if none
};

/// Checks the surface X (#vertices×3), T (#triangles×3, P1) in this order: indices in range,
/// finite coordinates of the vertices in use, no triangle with a repeated vertex or an area
/// below 1e-12 × the mean, every edge in exactly two triangles, one orientation throughout (no
/// triangle flipped against its neighbours), one fan of triangles around each vertex, no two
/// triangles crossing (find_crossing_triangles), one connected piece, a non-zero volume. On
/// success T is made outward (every triangle's columns 1 and 2 swapped if the enclosed volume is
/// negative) and std::nullopt returned; otherwise T is unchanged and the first defect returned.
/// Vertices no triangle uses are allowed (drop_unused_vertices removes them).
std::optional<SurfaceDefect> orient_closed_surface(const Points& X, Triangles& T);

/// Two triangles (rows of T, #triangles×3) whose interiors cross: an edge of one passes through
/// the inside of the other (a proper crossing; triangles sharing an edge are not compared, and
/// for two sharing one vertex only the edges opposite it are tested). Candidate pairs come from a
/// uniform grid of cells of the mean edge length over the triangles' bounding boxes, so the cost
/// is O(#triangles) for a mesh of even size. std::nullopt when none cross.
std::optional<std::array<int, 2>> find_crossing_triangles(const Points& X, const Triangles& T);

/// Removes the vertices no triangle uses; the others keep their order (T renumbered).
void drop_unused_vertices(Points& X, Triangles& T);

/// Translates the closed outward surface so that the centroid of its enclosed volume is at the
/// origin and scales it about the origin to volume 4π/3 (equal-volume radius 1); flat facets.
void centre_and_scale_to_unit_radius(Points& X, const Triangles& T);

/// Projects the vertices radially onto |x| = 1. The surface must be star-shaped about the origin:
/// every triangle seen from it counter-clockwise, x0·(x1×x2) > 0, so that the projection is
/// again a surface without folds. Returns the first triangle that is not (X then unchanged), or
/// −1 on success.
int project_radially_on_unit_sphere(Points& X, const Triangles& T);

}  // namespace capsim::geo
