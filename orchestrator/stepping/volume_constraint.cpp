#include "orchestrator/stepping/volume_constraint.hpp"

#include <cmath>
#include <utility>

#include "geometry/surface.hpp"

namespace capsim::orch {

VolumeConstraint::VolumeConstraint(geo::Triangles T, double volume0, bool enabled, double max_error)
    : T_(std::move(T)), volume0_(volume0), max_error_(max_error), enabled_(enabled) {}

double VolumeConstraint::remove_flux(const geo::Points& X, geo::Points& velocity) const {
  if (!enabled_) return 0.0;
  // The boundary integral flux error is O(h²) but grows like 1/(1 − (1−λ)/(1+λ)) as λ → 0.
  const geo::Points G = geo::volume_gradient(X, T_);
  const double flux = (velocity.array() * G.array()).sum(), gg = G.squaredNorm();
  velocity -= (flux / gg) * G;
  return flux / geo::surface_area(X, T_);
}

Status VolumeConstraint::check_and_project(geo::Points& X, double t) const {
  const double vol = geo::enclosed_volume(X, T_);
  const double verr = std::abs(vol - volume0_) / volume0_;
  if (verr > max_error_)
    return Status::failure("relative volume error " + std::to_string(verr) +
                           " exceeds time.max_volume_error = " + std::to_string(max_error_) +
                           " at t = " + std::to_string(t) + ": unstable or under-resolved; reduce time.dt");
  if (enabled_) {
    // What the stages' flux removal leaves is the step's O(dt²) volume change (V is not linear
    // in x); one Newton step along ∂V/∂x puts it back to O(ΔV²): a displacement ~ΔV/A normal
    // to the wall, far below the time error (large RKC2 steps: 1e-4 → 1e-8).
    const geo::Points G = geo::volume_gradient(X, T_);
    const double g2 = G.squaredNorm();
    if (g2 > 0) X += ((volume0_ - vol) / g2) * G;
  }
  return Status::success();
}

}  // namespace capsim::orch
