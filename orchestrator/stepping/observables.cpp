#include "orchestrator/stepping/observables.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "geometry/ellipsoid.hpp"
#include "geometry/profile.hpp"
#include "geometry/surface.hpp"
#include "orchestrator/sides/sides.hpp"

namespace capsim::orch {

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> c = {
      "t", "Dxy", "theta_deg", "D12", "D13", "D23", "L1", "L2", "L3", "volume", "volume_error", "area", "energy",
      "tension_min", "tension_max",
      // Extensions (docs/outputs.md): step, dt, normal load, marker, solver effort.
      "step", "dt", "max_normal_load", "marker_angle_deg", "marker_x", "marker_y", "marker_z", "fluid_iterations",
      "newton_iterations", "volume_flux_removed",
      // Large-deformation measures (geometry/profile.hpp, docs/validation.md "Large deformation").
      "r_max", "r_min", "D_r", "D_section", "area_ratio_max", "power",
      // Motion (docs/outputs.md "Motion"): Lz, the tracked axis, its tip M, the material pole A.
      "Lz", "axis_x", "axis_y", "axis_z", "zeta_deg", "tip_x", "tip_y", "tip_z", "pole_x", "pole_y", "pole_z", "xi_deg",
      // Compression (docs/outputs.md): area fractions compressed (plain law) or wrinkled + slack, and wrinkled.
      "compressed_area_fraction", "wrinkled_area_fraction"};
  return c;
}

namespace {
geo::VolumeMoments shape_moments(const ObservableContext& ctx, const geo::Points& X) {
  return ctx.curved_shape ? geo::curved_volume_moments(X, ctx.T) : geo::volume_moments(X, ctx.T);
}
}  // namespace

Eigen::Vector3d initial_motion_axis(const ObservableContext& ctx, const geo::Points& X0) {
  return track_motion_axis(ctx, X0, ctx.revolution_axis);
}

Eigen::Vector3d track_motion_axis(const ObservableContext& ctx, const geo::Points& X, const Eigen::Vector3d& previous) {
  return track_principal_axis(shape_moments(ctx, X).second_moment, previous, ctx.rank);
}

ObservableContext make_observable_context(const geo::Mesh& reference, bool curved_shape,
                                          const Eigen::Vector3d& revolution_axis) {
  ObservableContext c;
  c.T = reference.T;
  c.X0 = reference.X;
  c.curved_shape = curved_shape;
  c.revolution_axis = revolution_axis.normalized();
  const Eigen::Matrix3d M0 = shape_moments(c, reference.X).second_moment;
  c.rank = tracked_rank(M0, continue_principal_axis(M0, c.revolution_axis));
  const Eigen::Vector3d axis0 = initial_motion_axis(c, reference.X);
  c.pole = intersect_ray(make_motion_surface(reference.X, reference.T, curved_shape),
                         shape_moments(c, reference.X).centroid, axis0)
               .at;
  c.volume0 = geo::enclosed_volume(reference.X, reference.T);
  double best = -INFINITY;
  for (int i = 0; i < reference.num_nodes(); ++i) {
    const double s = reference.X(i, 0) - 1e-9 * i;  // deterministic tie-break
    if (s > best) best = s, c.marker_node = i;
  }
  return c;
}

namespace {
/// Lz (the semi-axis whose axis is nearest e_z), the tracked axis and ζ, the tip M (axis ∩ wall
/// from the centroid), the material pole A and ξ = angle(OA, e_z).
std::vector<double> motion_columns(const ObservableContext& ctx, const geo::Points& X, const geo::VolumeMoments& shape,
                                   const geo::InertiaEllipsoid& ell, const Eigen::Vector3d& axis) {
  Eigen::Index k = 0;
  ell.v.row(2).cwiseAbs().maxCoeff(&k);
  const Eigen::Vector3d O = shape.centroid;
  const MotionSurface surface = make_motion_surface(X, ctx.T, ctx.curved_shape);
  // A diagnostic never ends a run: a ray that meets no element (a folded or self-crossing wall)
  // leaves the tip NaN for this row.
  Eigen::Vector3d tip = Eigen::Vector3d::Constant(NAN);
  try {
    tip = intersect_ray(surface, O, axis).x;
  } catch (const std::invalid_argument&) {
  }
  const Eigen::Vector3d pole = point_at(surface, ctx.pole);
  return {ell.L(k), axis(0), axis(1), axis(2), angle_to_vorticity_deg(axis),    tip(0), tip(1),
          tip(2),   pole(0), pole(1), pole(2), angle_to_vorticity_deg(pole - O)};
}
}  // namespace

std::vector<double> observe(const ObservableContext& ctx, double t, long step, double dt, const geo::Points& X,
                            const WallOutput& wall, int fluid_iterations, double flux_removed,
                            const Eigen::Vector3d& motion_axis, const geo::Points& velocity) {
  // Volume (and its error) stay polyhedral: that is the volume the orchestrator's correction
  // conserves (volume_gradient); the shape comes from the curved surface when asked.
  const geo::VolumeMoments m = geo::volume_moments(X, ctx.T);
  const geo::VolumeMoments shape = ctx.curved_shape ? geo::curved_volume_moments(X, ctx.T) : m;
  const geo::InertiaEllipsoid ell = geo::inertia_ellipsoid(shape);
  const geo::TaylorParameters tp = geo::taylor_parameters(ell);
  const double area = geo::surface_area(X, ctx.T);
  double max_qn = 0.0;
  if (wall.load.rows() == X.rows()) {
    const geo::Points N = geo::area_weighted_node_normals(X, ctx.T);
    for (Eigen::Index i = 0; i < X.rows(); ++i) max_qn = std::max(max_qn, std::abs(wall.load.row(i).dot(N.row(i))));
  }
  const Eigen::RowVector3d p = X.row(ctx.marker_node) - m.centroid.transpose();
  const double marker_angle = std::atan2(p(1), p(0)) * 180.0 / std::numbers::pi;
  const geo::RadialExtremes nodes = geo::node_radius_extremes(X, m.centroid);
  const geo::RadialExtremes section = geo::shear_plane_section_extremes(X, ctx.T, m.centroid);
  const bool have_power = wall.load.rows() == X.rows() && velocity.rows() == X.rows();
  const double power = have_power ? geo::surface_power(X, ctx.T, wall.load, velocity) : NAN;
  const std::vector<double> motion = motion_columns(ctx, X, shape, ell, motion_axis);
  std::vector<double> row = {t,
                             tp.Dxy,
                             tp.theta_deg,
                             tp.D12,
                             tp.D13,
                             tp.D23,
                             ell.L(0),
                             ell.L(1),
                             ell.L(2),
                             m.volume,
                             std::abs(m.volume - ctx.volume0) / ctx.volume0,
                             area,
                             wall.energy,
                             wall.tension_min,
                             wall.tension_max,
                             static_cast<double>(step),
                             dt,
                             max_qn,
                             marker_angle,
                             X(ctx.marker_node, 0),
                             X(ctx.marker_node, 1),
                             X(ctx.marker_node, 2),
                             static_cast<double>(fluid_iterations),
                             static_cast<double>(wall.newton_iterations),
                             flux_removed,
                             nodes.r_max,
                             nodes.r_min,
                             nodes.taylor(),
                             section.taylor(),
                             geo::max_area_ratio(X, ctx.X0, ctx.T),
                             power};
  row.insert(row.end(), motion.begin(), motion.end());
  row.push_back(wall.compressed_area_fraction);
  row.push_back(wall.wrinkled_area_fraction);
  return row;
}

}  // namespace capsim::orch
