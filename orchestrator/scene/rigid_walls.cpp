// Scene walls: the mesh and the fit check (see rigid_walls.hpp).
#include "orchestrator/scene/rigid_walls.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "geometry/walls/conduit_meshes.hpp"

namespace capsim::orch {

std::optional<geo::RigidWallMesh> build_rigid_walls(const Scene& s) {
  if (s.walls.kind == WallsKind::kNone) return std::nullopt;
  const double h = s.walls.spacing;
  geo::TubeSpec spec{s.flow.tube_radius, -s.walls.length, s.walls.length, true, {h, 0.0, 0.0, h}};
  spec.caps = s.walls.caps;
  return geo::make_tube(spec);
}

double min_wall_gap(const Scene& s) { return 0.25 * s.walls.spacing; }

void check_capsule_fits(const Scene& s, const geo::Points& X) {
  if (s.walls.kind == WallsKind::kNone) return;
  const double R = s.flow.tube_radius, L = s.walls.length;
  double r_max = 0.0, x_max = 0.0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    r_max = std::max(r_max, std::hypot(X(i, 1), X(i, 2)));
    x_max = std::max(x_max, std::abs(X(i, 0)));
  }
  const double gap = std::min(R - r_max, L - x_max), need = min_wall_gap(s);
  if (gap >= need) return;
  const std::string where = R - r_max <= L - x_max
                                ? "its lateral wall (flow.tube_radius = " + scene_number_text(R) +
                                      ", the capsule reaches r = " + scene_number_text(r_max) + ")"
                                : "a cap (walls.length = " + scene_number_text(L) +
                                      ", the capsule reaches |x| = " + scene_number_text(x_max) + ")";
  // The gap to 6 digits: its last bits differ between compilers (r_max is a hypot of sums).
  char gap_text[32];
  std::snprintf(gap_text, sizeof(gap_text), "%.6g", gap);
  throw SceneError("the capsule does not fit in the tube: gap " + scene_number_text(std::strtod(gap_text, nullptr)) +
                   " to " + where + ", at least " + scene_number_text(need) +
                   " needed (a quarter of walls.spacing; contact and lubrication are out of scope)");
}

}  // namespace capsim::orch
