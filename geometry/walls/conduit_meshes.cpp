// Ring-swept meshes of tubes, ducts, the constricted channel and a plane patch (see
// conduit_meshes.hpp).
#include "geometry/walls/conduit_meshes.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace capsim::geo {

namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

/// A closed loop of nodes with increasing parameters t in [t_0, t_0 + 1) (a single node: a
/// cap's centre). Stitching pairs the nodes of two rings by t.
struct Ring {
  std::vector<Eigen::Vector3d> x;
  std::vector<double> t;
};

Ring circle_ring(double x, double cy, double cz, double r, int n, double phase, int axis = 0) {
  Ring ring;
  for (int k = 0; k < n; ++k) {
    const double t = (k + phase) / n, th = 2 * kPi * t;
    const double u = r * std::cos(th), v = r * std::sin(th);
    ring.x.push_back(axis == 0 ? Eigen::Vector3d(x, cy + u, cz + v) : Eigen::Vector3d(cy + u, cz + v, x));
    ring.t.push_back(t);
  }
  return ring;
}

Ring point_ring(const Eigen::Vector3d& p) { return Ring{{p}, {0.0}}; }

// Rectangle |y| = a, |z| = b at x, ny nodes per side along y, nz along z, counter-clockwise
// seen from +x starting at the corner (−a, −b); each side spans a quarter of t, so the corners
// of any two rectangles meet at t = 0, 1/4, 1/2, 3/4.
Ring rectangle_ring(double x, double a, double b, int ny, int nz) {
  Ring ring;
  const Eigen::Vector2d corner[4] = {{-a, -b}, {a, -b}, {a, b}, {-a, b}};
  const int count[4] = {ny, nz, ny, nz};
  for (int s = 0; s < 4; ++s)
    for (int k = 0; k < count[s]; ++k) {
      const double f = static_cast<double>(k) / count[s];
      const Eigen::Vector2d p = (1 - f) * corner[s] + f * corner[(s + 1) % 4];
      ring.x.emplace_back(x, p.x(), p.y());
      ring.t.push_back((s + f) / 4.0);
    }
  return ring;
}

/// Adds rings one after the other and stitches each to the previous one.
class RingSweep {
 public:
  void add(const Ring& ring, WallPart band) {
    std::vector<int> idx(ring.x.size());
    for (size_t k = 0; k < ring.x.size(); ++k) idx[k] = static_cast<int>(nodes_.size()), nodes_.push_back(ring.x[k]);
    if (!prev_.empty()) stitch(prev_, prev_t_, idx, ring.t, band);
    prev_ = idx, prev_t_ = ring.t;
  }
  /// side kInside/kOutside: orient by the signed volume; kOpen: so that the first triangle's
  /// normal has a positive component along `fluid_dir(centroid)`.
  template <class Dir>
  RigidWallMesh finish(FluidSide side, Dir fluid_dir) const {
    RigidWallMesh w;
    w.side = side;
    w.mesh.order = 1;
    w.mesh.X.resize(static_cast<Eigen::Index>(nodes_.size()), 3);
    for (size_t i = 0; i < nodes_.size(); ++i) w.mesh.X.row(i) = nodes_[i].transpose();
    w.mesh.T.resize(static_cast<Eigen::Index>(tris_.size()), 3);
    for (size_t e = 0; e < tris_.size(); ++e) w.mesh.T.row(e) << tris_[e][0], tris_[e][1], tris_[e][2];
    w.part = parts_;
    bool flip;
    if (side == FluidSide::kOpen) {
      const Eigen::Vector3d a = nodes_[tris_[0][0]], b = nodes_[tris_[0][1]], c = nodes_[tris_[0][2]];
      flip = (b - a).cross(c - a).dot(fluid_dir((a + b + c) / 3.0)) < 0;
    } else {
      const double v = measure_quality(w.mesh).signed_volume;
      flip = side == FluidSide::kInside ? v > 0 : v < 0;
    }
    if (flip) flip_orientation(w.mesh);
    return w;
  }

 private:
  std::vector<Eigen::Vector3d> nodes_;
  std::vector<std::array<int, 3>> tris_;
  std::vector<WallPart> parts_;
  std::vector<int> prev_;
  std::vector<double> prev_t_;

  // The band between rings A and B: advance along whichever ring's next node comes first in t
  // (ties: B first), one triangle per step, nA + nB triangles (a one-node ring: a fan).
  void stitch(const std::vector<int>& A, const std::vector<double>& tA, const std::vector<int>& B,
              const std::vector<double>& tB, WallPart band) {
    const int nA = static_cast<int>(A.size()), nB = static_cast<int>(B.size());
    const int a_steps = nA > 1 ? nA : 0, b_steps = nB > 1 ? nB : 0;
    auto next_t = [](const std::vector<double>& t, int i) {
      const int n = static_cast<int>(t.size());
      return t[(i + 1) % n] + ((i + 1) / n);
    };
    int i = 0, j = 0;
    while (i < a_steps || j < b_steps) {
      const bool advance_a = j >= b_steps || (i < a_steps && next_t(tA, i) < next_t(tB, j) - 1e-12);
      if (advance_a) {
        tris_.push_back({A[i % nA], A[(i + 1) % nA], B[j % nB]});
        ++i;
      } else {
        tris_.push_back({A[i % nA], B[(j + 1) % nB], B[j % nB]});
        ++j;
      }
      parts_.push_back(band);
    }
  }
};

int at_least(int n, double v) { return std::max(n, static_cast<int>(std::lround(v))); }

// Circular cap rings between the centre and the rim ring (n nodes, radius r) at x, outward from
// the centre (inlet) or inward to it (outlet).
void add_circle_cap(RingSweep& s, double x, double r, int n, double h0, bool outward, WallPart part) {
  const int M = at_least(1, r / h0);
  std::vector<Ring> rings;
  rings.push_back(point_ring(Eigen::Vector3d(x, 0, 0)));
  for (int m = 1; m < M; ++m) rings.push_back(circle_ring(x, 0, 0, r * m / M, at_least(3, n * double(m) / M), 0.25));
  if (!outward) std::reverse(rings.begin(), rings.end());
  for (const Ring& ring : rings) s.add(ring, part);
}

// Hemispherical cap of radius r beyond the rim ring at x (n nodes): rings at polar angle
// φ_m = (π/2) m/M from the pole on the axis, x ∓ r cos φ, radius r sin φ, n sin φ nodes.
void add_hemisphere_cap(RingSweep& s, double x, double r, int n, double h0, bool inlet, WallPart part) {
  const int M = at_least(2, 0.5 * kPi * r / h0);
  const double dir = inlet ? -1.0 : 1.0;
  std::vector<Ring> rings;
  rings.push_back(point_ring(Eigen::Vector3d(x + dir * r, 0, 0)));
  for (int m = 1; m < M; ++m) {
    const double phi = 0.5 * kPi * m / M;
    rings.push_back(
        circle_ring(x + dir * r * std::cos(phi), 0, 0, r * std::sin(phi), at_least(3, n * std::sin(phi)), 0.25));
  }
  if (!inlet) std::reverse(rings.begin(), rings.end());
  for (const Ring& ring : rings) s.add(ring, part);
}

void add_rectangle_cap(RingSweep& s, double x, double a, double b, int ny, int nz, double h0, bool outward,
                       WallPart part) {
  const int M = at_least(1, std::max(a, b) / h0);
  std::vector<Ring> rings;
  rings.push_back(point_ring(Eigen::Vector3d(x, 0, 0)));
  for (int m = 1; m < M; ++m) {
    const double f = double(m) / M;
    rings.push_back(rectangle_ring(x, a * f, b * f, at_least(1, ny * f), at_least(1, nz * f)));
  }
  if (!outward) std::reverse(rings.begin(), rings.end());
  for (const Ring& ring : rings) s.add(ring, part);
}

int side_nodes(double length, double h0) { return at_least(1, length / h0); }

// The band that ends at lateral ring k: the first one closes the inlet cap (its rim).
WallPart band(bool capped, size_t k) { return capped && k == 0 ? WallPart::kInletCap : WallPart::kLateral; }

}  // namespace

void AxialGrading::validate() const {
  require(std::isfinite(h0) && h0 > 0, "wall grading: h0 must be finite and > 0");
  require(std::isfinite(growth) && growth >= 0, "wall grading: growth must be finite and >= 0");
  require(std::isfinite(h_max) && h_max >= h0, "wall grading: h_max must be finite and >= h0");
  require(std::isfinite(center), "wall grading: center must be finite");
}

std::vector<double> AxialGrading::stations(double x_min, double x_max) const {
  validate();
  require(std::isfinite(x_min) && std::isfinite(x_max) && x_min < x_max, "wall grading: x_min < x_max required");
  const double c = std::clamp(center, x_min, x_max);
  auto h = [&](double x) { return std::min(h0 * (1 + growth * std::abs(x - center)), h_max); };
  // March from c to one end with the graded spacing, then stretch the run to end there exactly.
  auto march = [&](double end) {
    std::vector<double> xs{c};
    const double dir = end > c ? 1 : -1;
    while (dir * (end - xs.back()) > 1e-12) xs.push_back(xs.back() + dir * h(xs.back()));
    if (xs.size() > 2 && dir * (xs.back() - end) > 0.5 * h(end)) xs.pop_back();  // the last step overshot: merge
    const double scale = (end - c) / (xs.back() - c);
    for (double& x : xs) x = c + (x - c) * scale;
    return xs;
  };
  std::vector<double> out;
  if (c > x_min) {
    std::vector<double> left = march(x_min);
    out.assign(left.rbegin(), left.rend());
  } else {
    out.push_back(c);
  }
  if (c < x_max) {
    const std::vector<double> right = march(x_max);
    out.insert(out.end(), right.begin() + 1, right.end());
  }
  return out;
}

RigidWallMesh make_tube(const TubeSpec& spec) {
  require(std::isfinite(spec.radius) && spec.radius > 0, "tube: radius must be finite and > 0");
  const std::vector<double> xs = spec.grading.stations(spec.x_min, spec.x_max);
  const double h0 = spec.grading.h0;
  const int n = at_least(6, 2 * kPi * spec.radius / h0);
  RingSweep s;
  const bool dome = spec.caps == TubeCaps::kHemisphere;
  if (spec.capped && dome) add_hemisphere_cap(s, xs.front(), spec.radius, n, h0, true, WallPart::kInletCap);
  if (spec.capped && !dome) add_circle_cap(s, xs.front(), spec.radius, n, h0, true, WallPart::kInletCap);
  for (size_t k = 0; k < xs.size(); ++k)  // staggered by half a node: near-equilateral triangles
    s.add(circle_ring(xs[k], 0, 0, spec.radius, n, 0.5 * (k % 2)), band(spec.capped, k));
  if (spec.capped && dome) add_hemisphere_cap(s, xs.back(), spec.radius, n, h0, false, WallPart::kOutletCap);
  if (spec.capped && !dome) add_circle_cap(s, xs.back(), spec.radius, n, h0, false, WallPart::kOutletCap);
  return s.finish(spec.capped ? FluidSide::kInside : FluidSide::kOpen,
                  [](const Eigen::Vector3d& x) { return Eigen::Vector3d(0, -x.y(), -x.z()); });
}

RigidWallMesh make_duct(const DuctSpec& spec) {
  const double a = spec.half_width_y, b = spec.half_width_z, h0 = spec.grading.h0;
  require(std::isfinite(a) && a > 0 && std::isfinite(b) && b > 0, "duct: half-widths must be finite and > 0");
  const std::vector<double> xs = spec.grading.stations(spec.x_min, spec.x_max);
  const int ny = side_nodes(2 * a, h0), nz = side_nodes(2 * b, h0);
  RingSweep s;
  if (spec.capped) add_rectangle_cap(s, xs.front(), a, b, ny, nz, h0, true, WallPart::kInletCap);
  for (size_t k = 0; k < xs.size(); ++k) s.add(rectangle_ring(xs[k], a, b, ny, nz), band(spec.capped, k));
  if (spec.capped) add_rectangle_cap(s, xs.back(), a, b, ny, nz, h0, false, WallPart::kOutletCap);
  return s.finish(spec.capped ? FluidSide::kInside : FluidSide::kOpen,
                  [](const Eigen::Vector3d& x) { return Eigen::Vector3d(0, -x.y(), -x.z()); });
}

RigidWallMesh make_constriction(const ConstrictionSpec& spec) {
  const double H = spec.half_width, gy = spec.gap_y, gz = spec.gap_z, L = spec.length, h0 = spec.grading.h0;
  require(std::isfinite(H) && H > 0, "constriction: half_width must be finite and > 0");
  require(gy > 0 && gy < H && gz > 0 && gz < H, "constriction: gaps must be in (0, half_width)");
  require(std::isfinite(L) && L > 0, "constriction: length must be finite and > 0");
  require(spec.x_min < -L / 2 && spec.x_max > L / 2, "constriction: the channel must extend beyond the constriction");
  const int nw = side_nodes(2 * H, h0), ny = side_nodes(2 * gy, h0), nz = side_nodes(2 * gz, h0);
  // The flat step between the wide square and the gap: rectangles interpolated between them.
  const int K = at_least(1, (H - std::min(gy, gz)) / h0);
  auto step_ring = [&](double x, int k) {
    const double f = double(k) / K;
    return rectangle_ring(x, H + f * (gy - H), H + f * (gz - H), at_least(1, nw + f * (ny - nw)),
                          at_least(1, nw + f * (nz - nw)));
  };
  RingSweep s;
  const std::vector<double> up = spec.grading.stations(spec.x_min, -L / 2);
  const std::vector<double> mid = spec.grading.stations(-L / 2, L / 2);
  const std::vector<double> down = spec.grading.stations(L / 2, spec.x_max);
  add_rectangle_cap(s, up.front(), H, H, nw, nw, h0, true, WallPart::kInletCap);
  for (size_t k = 0; k < up.size(); ++k) s.add(rectangle_ring(up[k], H, H, nw, nw), band(true, k));
  for (int k = 1; k <= K; ++k) s.add(step_ring(-L / 2, k), WallPart::kStep);
  for (size_t k = 1; k < mid.size(); ++k) s.add(rectangle_ring(mid[k], gy, gz, ny, nz), WallPart::kLateral);
  for (int k = K - 1; k >= 0; --k) s.add(step_ring(L / 2, k), WallPart::kStep);
  for (size_t k = 1; k < down.size(); ++k) s.add(rectangle_ring(down[k], H, H, nw, nw), WallPart::kLateral);
  add_rectangle_cap(s, down.back(), H, H, nw, nw, h0, false, WallPart::kOutletCap);
  return s.finish(FluidSide::kInside, [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); });
}

RigidWallMesh make_plane_patch(const PlaneSpec& spec) {
  require(std::isfinite(spec.radius) && spec.radius > 0, "plane wall: radius must be finite and > 0");
  AxialGrading g{spec.h0, 0.0, spec.growth, spec.h_max};
  const std::vector<double> rs = g.stations(0.0, spec.radius);
  RingSweep s;
  s.add(point_ring(Eigen::Vector3d(spec.cx, spec.cy, 0)), WallPart::kPlane);
  for (size_t m = 1; m < rs.size(); ++m) {
    const double dr = rs[m] - rs[m - 1];
    if (spec.shape == PlaneShape::kDisc) {
      s.add(circle_ring(0.0, spec.cx, spec.cy, rs[m], at_least(6, 2 * kPi * rs[m] / dr), 0.5 * (m % 2), 2),
            WallPart::kPlane);
      continue;
    }
    // The square ring of half-side r in the plane z = 0 (rectangle_ring's (y, z) taken as (x, y)).
    const int per_side = at_least(1, 2 * rs[m] / dr);
    Ring ring = rectangle_ring(0.0, rs[m], rs[m], per_side, per_side);
    for (Eigen::Vector3d& x : ring.x) x = Eigen::Vector3d(spec.cx + x.y(), spec.cy + x.z(), 0.0);
    s.add(ring, WallPart::kPlane);
  }
  return s.finish(FluidSide::kOpen, [](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, 1); });
}

}  // namespace capsim::geo
