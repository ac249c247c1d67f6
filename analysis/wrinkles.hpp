// Wrinkle analysis of a capsule wall (seed §5.4.4, Fig. 5.8): the section of the mesh by the
// plane x = x_c through the centre (the lab yz-plane, normal to the shear plane xy), minus the
// section of the ellipsoid of inertia by the same plane; the extrema of that radius difference
// Δρ(s) near the shear plane (|s| ≤ window, s the arc length along the section, s = 0 on the
// +y axis, where the section crosses the shear plane z = z_c) give the wavelength and amplitude.
//
// Definitions used here (the seed's words: "distance between two successive extrema"):
//  - an extremum is a turning point of Δρ(s) that differs from its neighbours on both sides by
//    more than `hysteresis` (a drop of the residual by that much after a maximum, a rise after
//    a minimum; default Δx²/4, twice the chord sagitta Δx²/8R of a faceted unit sphere),
//    so the element-scale sawtooth of a faceted surface does not count as wrinkles: wrinkles of
//    amplitude A ≳ Δx²/8 are detected;
//  - s is measured along the ellipsoid's section (the smooth capsule), not the wrinkled one;
//  - λ_w = 2 × mean distance (in s) between successive extrema (a full wave is two extrema
//    apart), λ_e = λ_w cos Θ (Θ the inclination in the shear plane);
//  - A = half the largest jump of Δρ between successive extrema (the wrinkle amplitude, blind
//    to a constant offset of Δρ); max|Δρ| is also reported;
//  - λ_w,c ("central") = 2 × the mean distance over the three extremum gaps centred on the
//    largest jump of a side (the wavelength of that side's largest wrinkle, the one A is
//    measured on), averaged over the wrinkled sides (≥ 4 extrema). On sheared capsules the
//    wrinkle is not one sinusoid: a large wrinkle at the shear plane (the one the seed
//    measures, Fig. 5.8b) sits among smaller, shorter ones that come and go with the
//    tank-treading, and the window mean mixes them (it changes by ±20–30 % between snapshots
//    and with the hysteresis). Neither estimator is uniformly steadier: docs/validation.md
//    "Wrinkles" reports both with their scatter;
//  - "wrinkled" iff at least 4 extrema (two maxima and two minima) lie in the window on one
//    side: fewer are the smooth departure of the capsule from its ellipsoid (spacing ~ ℓ).
// The numerics take Eigen arrays and do no I/O; read_vtp_surface reads a snapshot (io::read_vtp).
#pragma once

#include <string>
#include <vector>

#include "geometry/mesh.hpp"

namespace capsim::analysis {

/// One point of the section: polar angle about the centre (from +y towards +z, in (−π, π]),
/// arc length s from θ = 0 (signed: s > 0 for θ > 0; along the ellipsoid's section in
/// analyze_wrinkles, along the polyline in plane_section), radius ρ, ellipsoid radius ρ_e.
struct SectionPoint {
  double theta = 0, s = 0, rho = 0, rho_ellipsoid = 0;
  double residual() const { return rho - rho_ellipsoid; }
};

/// Section of the closed triangulated surface (X, T) by the plane x = x0: the crossing points
/// of the edges, ordered by polar angle about (y0, z0), with arc length along the polyline.
/// Throws std::invalid_argument if the plane misses the surface.
std::vector<SectionPoint> plane_section(const geo::Points& X, const geo::Triangles& T, double x0, double y0, double z0);

struct WrinkleOptions {
  double window = 1.28;    ///< |s| range around each crossing of the shear plane (seed: 1.28 ℓ)
  double hysteresis = -1;  ///< < 0: Δx²/4 with Δx the mean edge length (2× the chord sagitta)
};

struct WrinkleSide {
  std::vector<double> extrema_s;      ///< arc lengths of the accepted extrema (s from that side's origin)
  std::vector<double> extrema_value;  ///< Δρ there
  double mean_spacing = 0;            ///< mean distance between successive extrema (0 if < 2)
  double central_spacing = 0;         ///< mean distance over the ≤ 3 gaps centred on the largest jump (0 if < 2)
  double amplitude = 0;               ///< half the largest jump between successive extrema
};

struct WrinkleResult {
  double time = 0;
  double dx = 0, hysteresis = 0, window = 0;
  double theta_deg = 0;            ///< inclination Θ of the inertia ellipsoid (shear plane)
  WrinkleSide side_pos, side_neg;  ///< around θ = 0 (+y) and θ = π (−y)
  int n_extrema = 0;
  double lambda_w = 0, lambda_e = 0;  ///< 0 when not wrinkled
  double lambda_w_central = 0,
         lambda_e_central = 0;   ///< the largest wrinkle's (mean of both sides); 0 when not wrinkled
  double lambda_w_spectral = 0;  ///< dominant_wavelength over the +y window, λ ∈ [2Δx, window]
  double amplitude = 0;          ///< max of both sides' A
  double max_abs_residual = 0;   ///< max |Δρ| over both windows
  bool wrinkled = false;
  std::vector<SectionPoint> section;  ///< the whole section (for plotting)
};

/// Threshold-free cross-check of λ_w: the wavelength in [lambda_min, lambda_max] that maximises
/// the trapezoidal Fourier amplitude |∫ r̃(s) e^{2πis/λ} ds| of the residual on the samples,
/// r̃ = r minus its least-squares quadratic in s (the smooth shape). 0 if fewer than 8 samples.
double dominant_wavelength(const std::vector<double>& s, const std::vector<double>& r, double lambda_min,
                           double lambda_max);

/// Extrema of residual r(s) (s increasing) with the hysteresis rule above.
void find_extrema(const std::vector<double>& s, const std::vector<double>& r, double hysteresis,
                  std::vector<double>* ext_s, std::vector<double>* ext_r);

/// The analysis of one surface (closed, outward-oriented).
WrinkleResult analyze_wrinkles(const geo::Points& X, const geo::Triangles& T, const WrinkleOptions& opt = {});

/// Human-readable and JSON reports.
std::string wrinkles_text(const WrinkleResult& r);
std::string wrinkles_json(const WrinkleResult& r, bool with_section);

// ---- file side (I/O) ----
struct SurfaceSnapshot {
  geo::Points X;
  geo::Triangles T;
  double t = 0;
  std::string path;
};
/// Read positions and triangles of a vtk/step_*.vtp snapshot written by write_vtk_snapshot
/// (io::read_vtp; throws io::MeshFileError, a std::runtime_error).
SurfaceSnapshot read_vtp_surface(const std::string& path);
/// The snapshot of run folder `dir` whose time is nearest `t` (t < 0: the last one), from
/// capsule.pvd. Throws std::runtime_error if the run has no VTK snapshots.
SurfaceSnapshot snapshot_at(const std::string& dir, double t);

}  // namespace capsim::analysis
