// Reference capsule meshes (seed section 3.2, Fig. 6.1): a Platonic solid subdivided s times
// and projected on the unit sphere, optionally mapped to a spheroid of equal volume
// (ℓ = (a b²)^(1/3) = 1) and tilted by ζ0 about e_x.
// Counts: icosahedron N_E = 20·4^s, N_nodes = 10·4^s + 2; octahedron N_E = 8·4^s, 4·4^s + 2.
#pragma once

#include "geometry/mesh.hpp"

namespace capsim::geo {

enum class BaseSolid { kIcosahedron, kOctahedron };

/// Unit sphere mesh: `base` subdivided `subdivisions` times (each triangle into 4), every new
/// node projected radially on |x| = 1. order = 2 adds mid-edge nodes, also projected.
/// Node order is deterministic; P2 mid-edge nodes follow all vertex nodes, so the first rows
/// are the P1 mesh. ±e_x, ±e_y, ±e_z are nodes (octahedron: any s; icosahedron: s ≥ 1).
/// Throws std::invalid_argument unless 0 ≤ subdivisions ≤ 10 and order ∈ {1, 2}.
Mesh make_sphere(BaseSolid base, int subdivisions, int order = 1);

/// Map unit-sphere points to the spheroid (x/b)² + (y/b)² + (z/a)² = 1 with a/b =
/// `aspect_ratio` and a b² = 1 (same volume as the unit sphere), then rotate by
/// `orientation_deg` about e_x (ζ0 of Fig. 6.1). Applied in place to `X` (#nodes×3).
void map_to_spheroid(Points& X, double aspect_ratio, double orientation_deg);

/// Map unit-sphere points to the Evans-Fung biconcave disc (Evans & Fung 1972, the resting red
/// blood cell): (x, y) → R0 (x, y), z → sign(z) R0 · ½ √(1 − ρ²) (c0 + c1 ρ² + c2 ρ⁴) with
/// ρ² = x² + y², c0 = 0.81/3.91, c1 = 7.83/3.91, c2 = −4.39/3.91 (their R0 = 3.91 µm, C0 = 0.81,
/// C2 = 7.83, C4 = −4.39 µm), and R0 = kEvansFungRadius so the disc's volume is 4π/3 (ℓ = 1);
/// then tilted by `orientation_deg` about e_x as map_to_spheroid tilts. Its revolution axis e_z
/// is the shortest. In place on `X` (#nodes×3).
void map_to_evans_fung(Points& X, double orientation_deg);

/// R0 of the equal-volume (ℓ = 1) Evans-Fung disc: V = 2π R0³ (c0/3 + 2c1/15 + 8c2/105) = 4π/3.
double evans_fung_radius();

/// The revolution axis e'_z after map_to_spheroid's tilt: (0, −sin ζ0, cos ζ0).
Eigen::Vector3d spheroid_axis(double orientation_deg);

}  // namespace capsim::geo
