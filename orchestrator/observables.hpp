// Observables of one state (DESIGN §4, seed §4.2, §6.2.4): volume and its error, area, the
// inertia ellipsoid, Taylor parameters, wall energy and tension extrema as the wall reports
// them, the largest normal load, and a Lagrangian marker for the tank-treading motion.
#pragma once

#include <string>
#include <vector>

#include "geometry/mesh.hpp"

namespace capsim::orch {

/// timeseries.csv columns, in order; the first 15 are the contract of DESIGN §5.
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
};

ObservableContext make_observable_context(const geo::Mesh& reference, bool curved_shape = true);

/// One timeseries row (values in timeseries_columns() order). `velocity` (#nodes×3, the one the
/// integrator moves the nodes with) gives the column power = ∫ q·v dS; empty: power = NaN.
std::vector<double> observe(const ObservableContext& ctx, double t, long step, double dt,
                            const geo::Points& X, const WallOutput& wall, int fluid_iterations,
                            double flux_removed, const geo::Points& velocity = {});

/// Area-weighted outward node normals (#nodes×3, unit), from the flat vertex triangles; P2
/// mid-edge nodes get the mean of their two elements' normals.
geo::Points area_weighted_normals(const geo::Points& X, const geo::Triangles& T);

}  // namespace capsim::orch
