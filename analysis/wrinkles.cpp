// Wrinkle analysis (seed §5.4.4); see wrinkles.hpp for the definitions.
#include "analysis/wrinkles.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "geometry/ellipsoid.hpp"
#include "geometry/surface.hpp"
#include "io/surface_files.hpp"

namespace capsim::analysis {
namespace {

double wrap_angle(double a) {  // to (−π, π]
  while (a <= -std::numbers::pi) a += 2 * std::numbers::pi;
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  return a;
}

struct RawPoint {
  double y, z;
};

// Crossings of the edges with x = x0. A vertex exactly on the plane counts as on the +x side,
// so every crossing edge has one endpoint strictly below and one at or above.
std::vector<RawPoint> crossings(const geo::Points& X, const geo::Triangles& T, double x0) {
  std::vector<RawPoint> out;
  for (const auto& [i, j] : geo::unique_edges(T)) {
    const double a = X(i, 0) - x0, b = X(j, 0) - x0;
    if ((a < 0) == (b < 0)) continue;
    const double w = a / (a - b);
    out.push_back({X(i, 1) + w * (X(j, 1) - X(i, 1)), X(i, 2) + w * (X(j, 2) - X(i, 2))});
  }
  return out;
}

// Section ordered by the polar angle measured from `theta_ref`, with arc length from that
// origin (interpolated between the two points around it).
// With `rho_e` (the ellipsoid's radius at an absolute angle) the arc length is measured along the
// ellipsoid's section, not along the wrinkled polyline: the latter is longer by ≈ (πA/λ)² (2.5 %
// at A/λ = 0.05), which would bias λ_w; without it, along the polyline.
template <class RhoE>
std::vector<SectionPoint> ordered_section(const std::vector<RawPoint>& raw, double y0, double z0, double theta_ref,
                                          const RhoE& rho_e, bool along_ellipse) {
  std::vector<SectionPoint> p;
  p.reserve(raw.size());
  for (const auto& r : raw) {
    SectionPoint q;
    q.theta = wrap_angle(std::atan2(r.z - z0, r.y - y0) - theta_ref);
    q.rho = std::hypot(r.y - y0, r.z - z0);
    p.push_back(q);
  }
  std::sort(p.begin(), p.end(), [](const SectionPoint& a, const SectionPoint& b) { return a.theta < b.theta; });
  auto xy = [&](const SectionPoint& q) {
    const double t = q.theta + theta_ref;
    return Eigen::Vector2d(q.rho * std::cos(t), q.rho * std::sin(t));
  };
  // A vertex on (or a round-off from) the plane is reached by several edges: keep it once.
  std::vector<SectionPoint> u;
  for (const auto& q : p)
    if (u.empty() || (xy(q) - xy(u.back())).norm() > 1e-9 * (1.0 + q.rho)) u.push_back(q);
  p.swap(u);
  for (auto& q : p) q.rho_ellipsoid = rho_e(q.theta + theta_ref);
  auto ell = [&](double t) {
    const double r = rho_e(t + theta_ref);
    return Eigen::Vector2d(r * std::cos(t + theta_ref), r * std::sin(t + theta_ref));
  };
  std::vector<double> L(p.size(), 0.0);
  for (size_t k = 1; k < p.size(); ++k) {
    if (!along_ellipse) {
      L[k] = L[k - 1] + (xy(p[k]) - xy(p[k - 1])).norm();
      continue;
    }
    // chord sum of the ellipse on 8 sub-intervals (relative error ~ (Δθ/8)² curvature², < 1e-6)
    const double t0 = p[k - 1].theta, t1 = p[k].theta;
    double len = 0;
    for (int j = 0; j < 8; ++j) len += (ell(t0 + (t1 - t0) * (j + 1) / 8) - ell(t0 + (t1 - t0) * j / 8)).norm();
    L[k] = L[k - 1] + len;
  }
  // arc length at θ = 0: between the last point with θ < 0 and the first with θ ≥ 0
  size_t k1 = 0;
  while (k1 < p.size() && p[k1].theta < 0) ++k1;
  double s0;
  if (k1 == 0 || k1 == p.size()) {
    s0 = k1 == 0 ? L.front() : L.back();
  } else {
    const double t0 = p[k1 - 1].theta, t1 = p[k1].theta;
    const double w = (0 - t0) / (t1 - t0);
    s0 = L[k1 - 1] + w * (L[k1] - L[k1 - 1]);
  }
  for (size_t k = 0; k < p.size(); ++k) p[k].s = L[k] - s0;
  return p;
}

WrinkleSide analyze_side(const std::vector<SectionPoint>& p, double window, double hysteresis) {
  std::vector<double> s, r;
  for (const auto& q : p) {
    s.push_back(q.s);
    r.push_back(q.residual());
  }
  std::vector<double> es, er;
  find_extrema(s, r, hysteresis, &es, &er);
  // The first pivot of the zigzag is only the lowest/highest point of the start (−π side), not
  // a confirmed turning point; it is far outside any window of interest but dropped anyway.
  WrinkleSide out;
  for (size_t k = 1; k < es.size(); ++k)
    if (std::abs(es[k]) <= window) {
      out.extrema_s.push_back(es[k]);
      out.extrema_value.push_back(er[k]);
    }
  const size_t n = out.extrema_s.size();
  if (n >= 2) out.mean_spacing = (out.extrema_s.back() - out.extrema_s.front()) / double(n - 1);
  size_t largest = 0;  // gap k joins extrema k−1 and k
  for (size_t k = 1; k < n; ++k) {
    const double a = 0.5 * std::abs(out.extrema_value[k] - out.extrema_value[k - 1]);
    if (a > out.amplitude) out.amplitude = a, largest = k;
  }
  if (largest > 0) {
    const size_t lo = std::max<size_t>(1, largest - 1), hi = std::min(n - 1, largest + 1);
    out.central_spacing = (out.extrema_s[hi] - out.extrema_s[lo - 1]) / double(hi - lo + 1);
  }
  return out;
}

}  // namespace

std::vector<SectionPoint> plane_section(const geo::Points& X, const geo::Triangles& T, double x0, double y0,
                                        double z0) {
  const auto raw = crossings(X, T, x0);
  if (raw.size() < 3)
    throw std::invalid_argument("plane_section: the plane x = " + std::to_string(x0) + " misses the surface");
  return ordered_section(
      raw, y0, z0, 0.0, [](double) { return 0.0; }, false);
}

void find_extrema(const std::vector<double>& s, const std::vector<double>& r, double h, std::vector<double>* ext_s,
                  std::vector<double>* ext_r) {
  if (s.size() != r.size()) throw std::invalid_argument("find_extrema: s and r differ in size");
  if (!(h >= 0)) throw std::invalid_argument("find_extrema: hysteresis " + std::to_string(h) + " < 0");
  ext_s->clear();
  ext_r->clear();
  if (r.empty()) return;
  // Zigzag with hysteresis h: a candidate maximum is confirmed once r has fallen h below it,
  // a minimum once r has risen h above it.
  int dir = 0;
  size_t hi = 0, lo = 0;
  auto push = [&](size_t k) {
    ext_s->push_back(s[k]);
    ext_r->push_back(r[k]);
  };
  for (size_t k = 1; k < r.size(); ++k) {
    if (dir == 0) {
      if (r[k] > r[hi]) hi = k;
      if (r[k] < r[lo]) lo = k;
      if (r[k] < r[hi] - h) {
        push(hi);
        dir = -1;
        lo = k;
      } else if (r[k] > r[lo] + h) {
        push(lo);
        dir = 1;
        hi = k;
      }
    } else if (dir == 1) {
      if (r[k] > r[hi]) {
        hi = k;
      } else if (r[k] < r[hi] - h) {
        push(hi);
        dir = -1;
        lo = k;
      }
    } else {
      if (r[k] < r[lo]) {
        lo = k;
      } else if (r[k] > r[lo] + h) {
        push(lo);
        dir = 1;
        hi = k;
      }
    }
  }
}

double dominant_wavelength(const std::vector<double>& s, const std::vector<double>& r, double lmin, double lmax) {
  if (s.size() != r.size()) throw std::invalid_argument("dominant_wavelength: s and r differ in size");
  if (!(lmin > 0 && lmax > lmin))
    throw std::invalid_argument("dominant_wavelength: bad range [" + std::to_string(lmin) + ", " +
                                std::to_string(lmax) + "]");
  const size_t n = s.size();
  if (n < 8) return 0.0;
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (size_t k = 0; k < n; ++k) {
    A.row(k) << 1.0, s[k], s[k] * s[k];
    b(k) = r[k];
  }
  const Eigen::VectorXd rt = b - A * A.colPivHouseholderQr().solve(b);
  double best = 0, best_l = 0;
  const int nl = 2000;
  for (int j = 0; j <= nl; ++j) {
    const double l = lmin * std::pow(lmax / lmin, double(j) / nl), k = 2 * std::numbers::pi / l;
    double re = 0, im = 0;
    for (size_t i = 0; i + 1 < n; ++i) {
      const double h = 0.5 * (s[i + 1] - s[i]);
      re += h * (rt(i) * std::cos(k * s[i]) + rt(i + 1) * std::cos(k * s[i + 1]));
      im += h * (rt(i) * std::sin(k * s[i]) + rt(i + 1) * std::sin(k * s[i + 1]));
    }
    const double a = std::hypot(re, im);
    if (a > best) {
      best = a;
      best_l = l;
    }
  }
  return best_l;
}

WrinkleResult analyze_wrinkles(const geo::Points& X, const geo::Triangles& T, const WrinkleOptions& opt) {
  if (!(opt.window > 0)) throw std::invalid_argument("analyze_wrinkles: window " + std::to_string(opt.window) + " ≤ 0");
  const geo::VolumeMoments m = geo::volume_moments(X, T);
  const geo::InertiaEllipsoid e = geo::inertia_ellipsoid(m);  // throws on an inward/open mesh
  WrinkleResult out;
  out.theta_deg = geo::taylor_parameters(e).theta_deg;
  out.dx = geo::mean_edge_length(X, T);
  out.hysteresis = opt.hysteresis >= 0 ? opt.hysteresis : 0.25 * out.dx * out.dx;
  out.window = opt.window;
  const Eigen::Vector3d c = m.centroid;
  // ellipsoid (p−c)ᵀ M (p−c) = 1, M = V diag(1/L²) Vᵀ; along d in the plane: ρ_e = (dᵀMd)^(−1/2)
  const Eigen::Matrix3d M = e.v * e.L.cwiseInverse().cwiseAbs2().asDiagonal() * e.v.transpose();
  auto rho_e = [&](double theta_abs) {
    const Eigen::Vector3d d(0.0, std::cos(theta_abs), std::sin(theta_abs));
    return 1.0 / std::sqrt(d.dot(M * d));
  };
  const auto raw = crossings(X, T, c.x());
  if (raw.size() < 3) throw std::invalid_argument("analyze_wrinkles: the plane x = x_c misses the surface");
  auto side = [&](double theta_ref) { return ordered_section(raw, c.y(), c.z(), theta_ref, rho_e, true); };
  out.section = side(0.0);
  const auto p_neg = side(std::numbers::pi);
  out.side_pos = analyze_side(out.section, opt.window, out.hysteresis);
  out.side_neg = analyze_side(p_neg, opt.window, out.hysteresis);
  for (const std::vector<SectionPoint>* p :
       std::initializer_list<const std::vector<SectionPoint>*>{&out.section, &p_neg})
    for (const auto& q : *p)
      if (std::abs(q.s) <= opt.window) out.max_abs_residual = std::max(out.max_abs_residual, std::abs(q.residual()));
  {
    std::vector<double> ws, wr;
    for (const auto& q : out.section)
      if (std::abs(q.s) <= opt.window) {
        ws.push_back(q.s);
        wr.push_back(q.residual());
      }
    out.lambda_w_spectral = dominant_wavelength(ws, wr, 2 * out.dx, opt.window);
  }
  const int np = int(out.side_pos.extrema_s.size()), nn = int(out.side_neg.extrema_s.size());
  out.n_extrema = np + nn;
  out.wrinkled = np >= 4 || nn >= 4;
  if (out.wrinkled) {
    // mean spacing over all successive pairs of both sides
    double span = 0;
    int gaps = 0;
    for (const WrinkleSide* sd : std::initializer_list<const WrinkleSide*>{&out.side_pos, &out.side_neg})
      if (sd->extrema_s.size() >= 2) {
        span += sd->extrema_s.back() - sd->extrema_s.front();
        gaps += int(sd->extrema_s.size()) - 1;
      }
    out.lambda_w = 2.0 * span / gaps;
    out.lambda_e = out.lambda_w * std::cos(out.theta_deg * std::numbers::pi / 180.0);
    // The largest wrinkle of each wrinkled side (≥ 4 extrema; a side with fewer is the smooth
    // departure from the ellipsoid, spacing ~ ℓ), averaged over those sides: in shear and
    // elongation the two sides are images of each other by the flow's symmetry.
    double central = 0;
    int sides = 0;
    for (const WrinkleSide* sd : std::initializer_list<const WrinkleSide*>{&out.side_pos, &out.side_neg})
      if (sd->extrema_s.size() >= 4) central += sd->central_spacing, ++sides;
    out.lambda_w_central = sides ? 2.0 * central / sides : 0.0;
    out.lambda_e_central = out.lambda_w_central * std::cos(out.theta_deg * std::numbers::pi / 180.0);
    out.amplitude = std::max(out.side_pos.amplitude, out.side_neg.amplitude);
  }
  return out;
}

std::string wrinkles_text(const WrinkleResult& r) {
  std::ostringstream o;
  o.precision(4);
  o << "t = " << r.time << "  dx = " << r.dx << "  hysteresis = " << r.hysteresis << "  window |s| <= " << r.window
    << "  theta = " << r.theta_deg << " deg\n";
  o << "extrema: " << r.side_pos.extrema_s.size() << " (+y side), " << r.side_neg.extrema_s.size() << " (-y side)\n";
  o << "max |drho| in window = " << r.max_abs_residual << "\n";
  if (r.wrinkled)
    o << "wrinkled: lambda_w = " << r.lambda_w << "  lambda_e = lambda_w cos(theta) = " << r.lambda_e
      << "  amplitude A = " << r.amplitude << "\n"
      << "largest wrinkle: lambda_w = " << r.lambda_w_central << "  lambda_e = " << r.lambda_e_central << "\n";
  else
    o << "no wrinkles (fewer than 4 extrema above the hysteresis on each side)\n";
  o << "spectral cross-check (+y window, no threshold): dominant lambda_w = " << r.lambda_w_spectral << "\n";
  return o.str();
}

std::string wrinkles_json(const WrinkleResult& r, bool with_section) {
  nlohmann::ordered_json j = {{"time", r.time},
                              {"dx", r.dx},
                              {"hysteresis", r.hysteresis},
                              {"window", r.window},
                              {"theta_deg", r.theta_deg},
                              {"wrinkled", r.wrinkled},
                              {"lambda_w", r.lambda_w},
                              {"lambda_e", r.lambda_e},
                              {"lambda_w_central", r.lambda_w_central},
                              {"lambda_e_central", r.lambda_e_central},
                              {"lambda_w_spectral", r.lambda_w_spectral},
                              {"amplitude", r.amplitude},
                              {"max_abs_residual", r.max_abs_residual},
                              {"extrema_pos_s", r.side_pos.extrema_s},
                              {"extrema_pos_value", r.side_pos.extrema_value},
                              {"extrema_neg_s", r.side_neg.extrema_s},
                              {"extrema_neg_value", r.side_neg.extrema_value}};
  if (with_section) {
    std::vector<double> s, res;
    for (const auto& q : r.section) {
      s.push_back(q.s);
      res.push_back(q.residual());
    }
    j["section_s"] = s;
    j["section_residual"] = res;
  }
  return j.dump() + "\n";
}

// ---- file side ----

namespace {
std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}
}  // namespace

SurfaceSnapshot read_vtp_surface(const std::string& path) {
  io::SurfaceFile f = io::read_vtp(path);
  return {std::move(f.X), std::move(f.T), f.time, path};
}

SurfaceSnapshot snapshot_at(const std::string& dir, double t) {
  namespace fs = std::filesystem;
  const std::string pvd = (fs::path(dir) / "capsule.pvd").string();
  if (!fs::exists(pvd))
    throw std::runtime_error(dir + " has no VTK snapshots (capsule.pvd); run with output.vtk_every > 0");
  const std::string s = read_all(pvd);
  // <DataSet timestep="T" ... file="vtk/step_X.vtp"/>
  double best_t = 0, best_d = INFINITY;
  std::string best_file;
  for (size_t p = s.find("<DataSet"); p != std::string::npos; p = s.find("<DataSet", p + 1)) {
    const size_t pt = s.find("timestep=\"", p), pf = s.find("file=\"", p);
    if (pt == std::string::npos || pf == std::string::npos) break;
    const double ts = std::stod(s.substr(pt + 10));
    const size_t fe = s.find('"', pf + 6);
    const std::string file = s.substr(pf + 6, fe - pf - 6);
    const double d = t < 0 ? -ts : std::abs(ts - t);
    if (d <= best_d) {
      best_d = d;
      best_t = ts;
      best_file = file;
    }
  }
  if (best_file.empty()) throw std::runtime_error(pvd + " lists no snapshots");
  SurfaceSnapshot snap = read_vtp_surface((fs::path(dir) / best_file).string());
  snap.t = best_t;
  return snap;
}

}  // namespace capsim::analysis
