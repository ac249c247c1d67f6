// Sphere meshes by recursive subdivision of a Platonic solid (seed section 3.2, Table 3.1) and
// the volume-preserving map to a tilted spheroid (seed Eq. 6.1, Fig. 6.1).
// Node order is deterministic: the solid's vertices, then each level's mid-edge nodes in order of
// first encounter over the triangles; P2 mid-edge nodes come after all vertex nodes, so the first
// 10·4^s + 2 (or 4·4^s + 2) rows of a P2 mesh are the P1 mesh of the same s.
#include "geometry/icosphere.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace capsim::geo {
namespace {

constexpr int kMaxSubdivisions = 10;  // 20·4^10 ≈ 2.1e7 elements

struct Solid {
  std::vector<Eigen::Vector3d> x;
  std::vector<std::array<int, 3>> t;
};

// Regular icosahedron with vertices (0, ±1, ±φ) and cyclic permutations: the coordinate planes
// are mirror planes, and for s ≥ 1 the six points ±e_x, ±e_y, ±e_z are mesh nodes.
Solid icosahedron() {
  const double p = std::numbers::phi;
  Solid s;
  s.x = {{-1, p, 0},  {1, p, 0},  {-1, -p, 0}, {1, -p, 0}, {0, -1, p},  {0, 1, p},
         {0, -1, -p}, {0, 1, -p}, {p, 0, -1},  {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
  s.t = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  return s;
}

// Regular octahedron with vertices ±e_x, ±e_y, ±e_z.
Solid octahedron() {
  Solid s;
  s.x = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  s.t = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return s;
}

std::uint64_t edge_key(int i, int j) {
  if (i > j) std::swap(i, j);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}

// Node on the unit sphere above the middle of edge (i, j), created on first request.
class MidEdgeNodes {
 public:
  explicit MidEdgeNodes(std::vector<Eigen::Vector3d>& x) : x_(x) {}
  int operator()(int i, int j) {
    const auto [it, inserted] = index_.try_emplace(edge_key(i, j), static_cast<int>(x_.size()));
    if (inserted) x_.push_back((0.5 * (x_[i] + x_[j])).normalized());
    return it->second;
  }

 private:
  std::vector<Eigen::Vector3d>& x_;
  std::unordered_map<std::uint64_t, int> index_;
};

}  // namespace

Mesh make_sphere(BaseSolid base, int subdivisions, int order) {
  if (subdivisions < 0 || subdivisions > kMaxSubdivisions)
    throw std::invalid_argument("make_sphere: subdivisions = " + std::to_string(subdivisions) + " (allowed: 0.." +
                                std::to_string(kMaxSubdivisions) + ")");
  if (order != 1 && order != 2)
    throw std::invalid_argument("make_sphere: order = " + std::to_string(order) + " (allowed: 1, 2)");

  Solid s = base == BaseSolid::kIcosahedron ? icosahedron() : octahedron();
  for (auto& x : s.x) x.normalize();
  // Counter-clockwise seen from outside: the facet normal points away from the centre.
  for (auto& t : s.t) {
    const Eigen::Vector3d n = (s.x[t[1]] - s.x[t[0]]).cross(s.x[t[2]] - s.x[t[0]]);
    if (n.dot(s.x[t[0]] + s.x[t[1]] + s.x[t[2]]) < 0) std::swap(t[1], t[2]);
  }

  // Each level: triangle (a, b, c) → (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca),
  // all counter-clockwise like their parent.
  for (int level = 0; level < subdivisions; ++level) {
    MidEdgeNodes mid(s.x);
    std::vector<std::array<int, 3>> finer;
    finer.reserve(4 * s.t.size());
    for (const auto& [a, b, c] : s.t) {
      const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      finer.push_back({a, ab, ca});
      finer.push_back({ab, b, bc});
      finer.push_back({ca, bc, c});
      finer.push_back({ab, bc, ca});
    }
    s.t = std::move(finer);
  }

  Mesh mesh;
  mesh.order = order;
  mesh.T.resize(static_cast<Eigen::Index>(s.t.size()), 3 * order);
  if (order == 1) {
    for (std::size_t e = 0; e < s.t.size(); ++e)
      for (int k = 0; k < 3; ++k) mesh.T(static_cast<Eigen::Index>(e), k) = s.t[e][k];
  } else {
    // Columns v0, v1, v2, m01, m12, m20 (seed Eq. 3.4).
    MidEdgeNodes mid(s.x);
    for (std::size_t e = 0; e < s.t.size(); ++e) {
      const auto& [a, b, c] = s.t[e];
      const auto r = static_cast<Eigen::Index>(e);
      mesh.T(r, 0) = a;
      mesh.T(r, 1) = b;
      mesh.T(r, 2) = c;
      mesh.T(r, 3) = mid(a, b);
      mesh.T(r, 4) = mid(b, c);
      mesh.T(r, 5) = mid(c, a);
    }
  }
  mesh.X.resize(static_cast<Eigen::Index>(s.x.size()), 3);
  for (std::size_t i = 0; i < s.x.size(); ++i) mesh.X.row(static_cast<Eigen::Index>(i)) = s.x[i].transpose();
  return mesh;
}

void map_to_spheroid(Points& X, double aspect_ratio, double orientation_deg) {
  if (!(aspect_ratio > 0.0) || !std::isfinite(aspect_ratio))
    throw std::invalid_argument("map_to_spheroid: aspect_ratio = " + std::to_string(aspect_ratio) +
                                " (must be finite and > 0)");
  if (!std::isfinite(orientation_deg)) throw std::invalid_argument("map_to_spheroid: orientation_deg must be finite");
  // a/b = r and a b² = 1 (ℓ = 1): b = r^(−1/3), a = r^(2/3).
  const double b = std::cbrt(1.0 / aspect_ratio);
  const double a = aspect_ratio * b;
  // Rotation by ζ0 about e_x, right-hand rule: e_y → cos ζ0 e_y + sin ζ0 e_z.
  const double z = orientation_deg * std::numbers::pi / 180.0;
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(z), -std::sin(z), 0, std::sin(z), std::cos(z);
  const Eigen::Matrix3d F = R * Eigen::Vector3d(b, b, a).asDiagonal();
  X = X * F.transpose();
}

Eigen::Vector3d spheroid_axis(double orientation_deg) {
  const double z = orientation_deg * std::numbers::pi / 180.0;
  return {0.0, -std::sin(z), std::cos(z)};
}

}  // namespace capsim::geo

namespace capsim::geo {
namespace {
constexpr double kC0 = 0.81 / 3.91, kC1 = 7.83 / 3.91, kC2 = -4.39 / 3.91;  // Evans & Fung 1972, over R0
}  // namespace

double evans_fung_radius() {
  // V/R0³ = 2π ∫0^1 ρ √(1 − ρ²) (c0 + c1 ρ² + c2 ρ⁴) dρ; with u = 1 − ρ², ∫ ρ^(2k+1) √(1 − ρ²) dρ
  // = ½ ∫0^1 √u (1 − u)^k du = 1/3, 2/15, 8/105 for k = 0, 1, 2.
  const double v = 2 * std::numbers::pi * (kC0 / 3 + 2 * kC1 / 15 + 8 * kC2 / 105);
  return std::cbrt(4 * std::numbers::pi / 3 / v);
}

void map_to_evans_fung(Points& X, double orientation_deg) {
  const double r0 = evans_fung_radius();
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const double x = X(i, 0), y = X(i, 1), z = X(i, 2);
    // On the unit sphere ±√(1 − ρ²) = z: the map is a polynomial, smooth through the rim.
    const double rho2 = x * x + y * y;
    X.row(i) << r0 * x, r0 * y, r0 * 0.5 * z * (kC0 + kC1 * rho2 + kC2 * rho2 * rho2);
  }
  map_to_spheroid(X, 1.0, orientation_deg);  // the tilt only
}

}  // namespace capsim::geo
