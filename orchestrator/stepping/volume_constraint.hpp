// The volume constraint of a run (time.volume_correction, time.max_volume_error): the capsule's
// inner volume V(x) of the polyhedron through the nodes is held at its initial value V0 in two
// parts (docs/architecture.md, "One time step"):
//  - flux removal, at every stage: v ← v − ((Σ v·G)/|G|²) G with G = ∂V/∂x (#nodes×3), so
//    dV/dt = Σ v·G = 0; the mean normal velocity removed, (Σ v·G)/A, is reported (column
//    volume_flux_removed) so that the boundary integral's flux error stays visible;
//  - the volume projection, after every step: x ← x + ((V0 − V)/|G|²) G, one Newton step on
//    V(x) = V0, which leaves O(ΔV²) of the step's O(dt²) volume change.
// Failure mode: a relative volume error |V − V0|/V0 above time.max_volume_error after a step is a
// blow-up (docs/errors.md: kNumerical); check_and_project says so and leaves x as it was.
#pragma once

#include <string>

#include "geometry/mesh.hpp"
#include "orchestrator/outputs/status.hpp"

namespace capsim::orch {

class VolumeConstraint {
 public:
  /// T: #elements×3 (or ×6) topology; volume0 > 0 the volume to hold; enabled: time.volume_correction
  /// (off: no flux removal, no projection, only the blow-up check); max_error: time.max_volume_error.
  VolumeConstraint(geo::Triangles T, double volume0, bool enabled, double max_error);

  /// Remove the normal flux of `velocity` (#nodes×3, at positions X #nodes×3) in place; returns
  /// the mean normal velocity removed (0 when disabled).
  double remove_flux(const geo::Points& X, geo::Points& velocity) const;

  /// The step's end positions X (#nodes×3), reached at time t: success when the relative volume
  /// error is within max_error (X is then projected back onto V0 when enabled), else why X is refused.
  [[nodiscard]] Status check_and_project(geo::Points& X, double t) const;

  double volume0() const { return volume0_; }

 private:
  geo::Triangles T_;
  double volume0_, max_error_;
  bool enabled_;
};

}  // namespace capsim::orch
