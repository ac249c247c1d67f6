// Observables of one state (docs/outputs.md, "timeseries.csv columns"; seed §4.2, §6.2.4): volume and its error, area,
// the inertia ellipsoid, Taylor parameters, wall energy and tension extrema as the wall reports them, the largest
// normal load, and a Lagrangian marker for the tank-treading motion.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/mesh.hpp"
#include "orchestrator/stepping/motion_tracking.hpp"

namespace capsim::orch {

/// timeseries.csv columns, in order (docs/outputs.md); the first 15 are a fixed contract: new ones go after.
const std::vector<std::string>& timeseries_columns();

struct WallOutput;

struct ObservableContext {
  geo::Triangles T;     ///< topology (#elements×3 or ×6)
  geo::Points X0;       ///< reference positions (local area dilatation)
  double volume0 = 0;   ///< reference volume
  int marker_node = 0;  ///< node that starts nearest +e_x (tank-treading marker)
  /// Shape measures (Dxy, θ, D12…, L1–L3) from the curved surface through the nodes
  /// (geo::curved_volume_moments) instead of the inscribed polyhedron (output.shape_measure).
  bool curved_shape = true;
  /// Motion (orchestrator/stepping/motion_tracking.hpp): the revolution axis e'_z the tracked inertia axis
  /// starts from, and the material point A that starts at the tip of that axis (on the
  /// curved surface when curved_shape).
  Eigen::Vector3d revolution_axis = Eigen::Vector3d::UnitZ();
  /// The rank the tracked axis keeps: the one the initial shape's axis nearest revolution_axis
  /// holds (v1 of a prolate, v3 of an oblate; continued for a sphere).
  TrackedRank rank = TrackedRank::kContinued;
  SurfaceLocation pole;
};

/// `revolution_axis`: e'_z of the reference shape (unit; the sphere's is arbitrary, e_z rotated
/// like a spheroid's).
ObservableContext make_observable_context(const geo::Mesh& reference, bool curved_shape = true,
                                          const Eigen::Vector3d& revolution_axis = Eigen::Vector3d::UnitZ());

/// The tracked inertia axis at the start: the principal axis nearest e'_z.
Eigen::Vector3d initial_motion_axis(const ObservableContext& ctx, const geo::Points& X0);
/// The tracked axis after a step to positions X (#nodes×3): the principal axis of ctx.rank (the
/// longest of a prolate, the seed's v1), whatever physical axis holds it, signed by continuity;
/// called at EVERY accepted step so that the sign and the hysteresis at ties see every state
/// (motion_tracking.hpp).
Eigen::Vector3d track_motion_axis(const ObservableContext& ctx, const geo::Points& X, const Eigen::Vector3d& previous);

/// One timeseries row (values in timeseries_columns() order); `motion_axis` the tracked axis at
/// this state. `velocity` (#nodes×3, the one the integrator moves the nodes with) gives the
/// column power = ∫ q·v dS; empty: power = NaN.
std::vector<double> observe(const ObservableContext& ctx, double t, long step, double dt, const geo::Points& X,
                            const WallOutput& wall, int fluid_iterations, double flux_removed,
                            const Eigen::Vector3d& motion_axis, const geo::Points& velocity = {});

}  // namespace capsim::orch
