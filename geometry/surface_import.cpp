// Checks and normal form of an imported triangle surface (surface_import.hpp). The orientation is
// propagated across edges from the first triangle of each piece: a neighbour that traverses the
// shared edge in the same direction as the triangle it is reached from is flipped relative to it.
#include "geometry/surface_import.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "geometry/surface.hpp"

namespace capsim::geo {
namespace {

std::uint64_t edge_key(int i, int j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(i, j))) << 32) |
         static_cast<std::uint32_t>(std::max(i, j));
}

std::string edge_text(int i, int j) {
  return "edge (" + std::to_string(std::min(i, j)) + ", " + std::to_string(std::max(i, j)) + ")";
}

Eigen::Vector3d vertex(const Points& X, int i) { return X.row(i).transpose(); }

/// Index range, finite coordinates, repeated vertices and zero areas, triangle by triangle.
std::optional<SurfaceDefect> find_element_defect(const Points& X, const Triangles& T) {
  const int n = static_cast<int>(X.rows());
  if (T.rows() == 0 || T.cols() != 3)
    return SurfaceDefect{"the surface has " + std::to_string(T.rows()) + " triangles of " + std::to_string(T.cols()) +
                         " vertices (need at least one, of 3)"};
  std::vector<double> area(static_cast<size_t>(T.rows()));
  for (int e = 0; e < T.rows(); ++e) {
    for (int k = 0; k < 3; ++k) {
      const int v = T(e, k);
      if (v < 0 || v >= n)
        return SurfaceDefect{"triangle " + std::to_string(e) + " names vertex " + std::to_string(v) + ", outside [0, " +
                                 std::to_string(n) + ")",
                             e};
      if (!X.row(v).allFinite())
        return SurfaceDefect{
            "vertex " + std::to_string(v) + " (used by triangle " + std::to_string(e) + ") has a non-finite coordinate",
            e, v};
    }
    if (T(e, 0) == T(e, 1) || T(e, 1) == T(e, 2) || T(e, 2) == T(e, 0))
      return SurfaceDefect{"triangle " + std::to_string(e) + " repeats a vertex (" + std::to_string(T(e, 0)) + ", " +
                               std::to_string(T(e, 1)) + ", " + std::to_string(T(e, 2)) + ")",
                           e};
    const Eigen::Vector3d x0 = vertex(X, T(e, 0));
    area[static_cast<size_t>(e)] = 0.5 * (vertex(X, T(e, 1)) - x0).cross(vertex(X, T(e, 2)) - x0).norm();
  }
  double mean = 0;
  for (double a : area) mean += a / static_cast<double>(area.size());
  for (int e = 0; e < T.rows(); ++e)
    if (!(area[static_cast<size_t>(e)] > 1e-12 * mean)) {
      std::ostringstream s;
      s << "triangle " << e << " is degenerate: area " << area[static_cast<size_t>(e)] << " against a mean of " << mean;
      return SurfaceDefect{s.str(), e};
    }
  return std::nullopt;
}

/// The two (triangle, local edge) uses of every undirected edge; a defect if an edge has another
/// number of uses (a boundary of the surface, or an edge of more than two sheets).
using EdgeUses = std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>>;
std::optional<SurfaceDefect> collect_edges(const Triangles& T, EdgeUses& uses) {
  uses.reserve(static_cast<size_t>(3 * T.rows()));
  for (int e = 0; e < T.rows(); ++e)
    for (int k = 0; k < 3; ++k) uses[edge_key(T(e, k), T(e, (k + 1) % 3))].emplace_back(e, k);
  for (int e = 0; e < T.rows(); ++e)
    for (int k = 0; k < 3; ++k) {
      const int i = T(e, k), j = T(e, (k + 1) % 3);
      const size_t count = uses.at(edge_key(i, j)).size();
      if (count == 1)
        return SurfaceDefect{edge_text(i, j) + " of triangle " + std::to_string(e) +
                                 " has no neighbour: the surface is open (a hole or a missing triangle)",
                             e};
      if (count > 2)
        return SurfaceDefect{edge_text(i, j) + " is shared by " + std::to_string(count) +
                                 " triangles, among them triangle " + std::to_string(e) +
                                 ": the surface is not a 2-manifold",
                             e};
    }
  return std::nullopt;
}

/// Relative orientation of every triangle (+1 or −1 against the first triangle of its piece) and
/// its piece index, by a breadth-first walk over the edges.
struct Orientation {
  std::vector<int> sign, piece;
  int pieces = 0;
};
std::optional<SurfaceDefect> propagate_orientation(const Triangles& T, const EdgeUses& uses, Orientation& o) {
  const int ne = static_cast<int>(T.rows());
  o.sign.assign(static_cast<size_t>(ne), 0);
  o.piece.assign(static_cast<size_t>(ne), -1);
  std::vector<int> queue;
  for (int seed = 0; seed < ne; ++seed) {
    if (o.sign[static_cast<size_t>(seed)]) continue;
    o.sign[static_cast<size_t>(seed)] = 1;
    o.piece[static_cast<size_t>(seed)] = o.pieces;
    queue.assign(1, seed);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int e = queue[q];
      for (int k = 0; k < 3; ++k) {
        const int i = T(e, k), j = T(e, (k + 1) % 3);
        for (const auto& [f, kf] : uses.at(edge_key(i, j))) {
          if (f == e) continue;
          const bool same_direction = T(f, kf) == i;  // both traverse i → j
          const int want = same_direction ? -o.sign[static_cast<size_t>(e)] : o.sign[static_cast<size_t>(e)];
          int& s = o.sign[static_cast<size_t>(f)];
          if (s == 0) {
            s = want;
            o.piece[static_cast<size_t>(f)] = o.pieces;
            queue.push_back(f);
          } else if (s != want) {
            return SurfaceDefect{
                "the surface cannot be oriented (a one-sided surface such as a Moebius strip): the "
                "orientation carried around reaches triangle " +
                    std::to_string(f) + " both ways",
                f};
          }
        }
      }
    }
    ++o.pieces;
  }
  return std::nullopt;
}

/// A triangle flipped against its neighbours: the first of the smaller orientation class of the
/// first piece that has both (one flipped triangle is reported as itself).
std::optional<SurfaceDefect> find_flipped_triangle(const Orientation& o) {
  for (int p = 0; p < o.pieces; ++p) {
    std::vector<int> plus, minus;
    for (size_t e = 0; e < o.sign.size(); ++e)
      if (o.piece[e] == p) (o.sign[e] > 0 ? plus : minus).push_back(static_cast<int>(e));
    if (minus.empty()) continue;
    const std::vector<int>& few = minus.size() <= plus.size() ? minus : plus;
    return SurfaceDefect{"triangle " + std::to_string(few.front()) + " is oriented against its neighbours (" +
                             std::to_string(few.size()) + " of " + std::to_string(plus.size() + minus.size()) +
                             " triangles face the other way; list each triangle's vertices in one rotational order)",
                         few.front()};
  }
  return std::nullopt;
}

/// One fan of triangles around every vertex: the links a → b of its (consistently oriented)
/// triangles (v, a, b) close into a single cycle; two cones touching at a tip make two.
std::optional<SurfaceDefect> find_pinched_vertex(const Triangles& T) {
  std::vector<std::array<int, 4>> link;  // (v, a, b, triangle)
  link.reserve(static_cast<size_t>(3 * T.rows()));
  for (int e = 0; e < T.rows(); ++e)
    for (int k = 0; k < 3; ++k) link.push_back({T(e, k), T(e, (k + 1) % 3), T(e, (k + 2) % 3), e});
  std::sort(link.begin(), link.end());
  for (size_t lo = 0, hi = 0; lo < link.size(); lo = hi) {
    while (hi < link.size() && link[hi][0] == link[lo][0]) ++hi;
    size_t steps = 0;
    int a = link[lo][1];
    do {
      size_t i = lo;
      while (i < hi && link[i][1] != a) ++i;
      if (i == hi) break;
      a = link[i][2];
      ++steps;
    } while (a != link[lo][1] && steps <= hi - lo);
    if (steps != hi - lo)
      return SurfaceDefect{"vertex " + std::to_string(link[lo][0]) + " joins " + std::to_string(hi - lo) +
                               " triangles that do not form one fan (the surface touches itself there)",
                           link[lo][3], link[lo][0]};
  }
  return std::nullopt;
}

/// Six times the enclosed volume, about the first vertex in use (unused vertices may be anything).
double six_volume(const Points& X, const Triangles& T) {
  const Eigen::Vector3d p = vertex(X, T(0, 0));
  double v = 0;
  for (int e = 0; e < T.rows(); ++e)
    v += (vertex(X, T(e, 0)) - p).dot((vertex(X, T(e, 1)) - p).cross(vertex(X, T(e, 2)) - p));
  return v;
}

}  // namespace

std::optional<SurfaceDefect> orient_closed_surface(const Points& X, Triangles& T) {
  if (auto d = find_element_defect(X, T)) return d;
  EdgeUses uses;
  if (auto d = collect_edges(T, uses)) return d;
  Orientation o;
  if (auto d = propagate_orientation(T, uses, o)) return d;
  if (auto d = find_flipped_triangle(o)) return d;
  if (auto d = find_pinched_vertex(T)) return d;
  if (const auto c = find_crossing_triangles(X, T))
    return SurfaceDefect{"triangles " + std::to_string((*c)[0]) + " and " + std::to_string((*c)[1]) +
                             " cross each other: the surface intersects itself",
                         (*c)[0]};
  if (o.pieces > 1) {
    const int first = static_cast<int>(std::find(o.piece.begin(), o.piece.end(), 1) - o.piece.begin());
    return SurfaceDefect{"the surface has " + std::to_string(o.pieces) + " separate pieces (triangle " +
                             std::to_string(first) +
                             " is the first of the second one); a capsule is one closed surface",
                         first};
  }
  const double v6 = six_volume(X, T);
  if (!(std::abs(v6) > 0)) return SurfaceDefect{"the surface encloses no volume"};
  if (v6 < 0) T.col(1).swap(T.col(2));
  return std::nullopt;
}

}  // namespace capsim::geo

namespace capsim::geo {
namespace {

/// Six times the signed volume of the tetrahedron (a, b, c, d).
double orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& d) {
  return (b - a).cross(c - a).dot(d - a);
}

/// Whether the segment pq passes through the inside of triangle abc: p and q strictly on either
/// side of its plane, and the line pq strictly inside its three edges.
bool segment_crosses_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
  if (!((sp > 0 && sq < 0) || (sp < 0 && sq > 0))) return false;
  const double u = orient3d(p, q, a, b), v = orient3d(p, q, b, c), w = orient3d(p, q, c, a);
  return (u > 0 && v > 0 && w > 0) || (u < 0 && v < 0 && w < 0);
}

/// Whether triangles e and f (rows of T) cross (find_crossing_triangles' rule).
bool triangles_cross(const Points& X, const Triangles& T, int e, int f) {
  int shared = 0, se = -1, sf = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (T(e, i) == T(f, j)) ++shared, se = i, sf = j;
  if (shared >= 2) return false;
  auto x = [&](int t, int k) { return vertex(X, T(t, k)); };
  auto edge_hits = [&](int s, int k, int t) {
    return segment_crosses_triangle(x(s, k), x(s, (k + 1) % 3), x(t, 0), x(t, 1), x(t, 2));
  };
  if (shared == 1) return edge_hits(e, (se + 1) % 3, f) || edge_hits(f, (sf + 1) % 3, e);  // the edges opposite it
  for (int k = 0; k < 3; ++k)
    if (edge_hits(e, k, f) || edge_hits(f, k, e)) return true;
  return false;
}

}  // namespace

std::optional<std::array<int, 2>> find_crossing_triangles(const Points& X, const Triangles& T) {
  const int ne = static_cast<int>(T.rows());
  if (ne < 2) return std::nullopt;
  Eigen::Array3d lo = Eigen::Array3d::Constant(INFINITY), hi = -lo;
  std::vector<Eigen::Array3d> blo(static_cast<size_t>(ne)), bhi(static_cast<size_t>(ne));
  double edge_sum = 0;
  for (int e = 0; e < ne; ++e) {
    blo[e] = bhi[e] = X.row(T(e, 0)).transpose().array();
    for (int k = 1; k < 3; ++k) {
      blo[e] = blo[e].min(X.row(T(e, k)).transpose().array());
      bhi[e] = bhi[e].max(X.row(T(e, k)).transpose().array());
    }
    for (int k = 0; k < 3; ++k) edge_sum += (X.row(T(e, k)) - X.row(T(e, (k + 1) % 3))).norm();
    lo = lo.min(blo[e]), hi = hi.max(bhi[e]);
  }
  // Cells of the mean edge length, at most 128 per direction (a triangle spanning the whole box
  // then fills 2^21 cells, not more; a key packs three 21-bit indices).
  const double h = std::max(edge_sum / (3.0 * ne), (hi - lo).maxCoeff() / 128.0);
  auto cell = [&](const Eigen::Array3d& p) { return ((p - lo) / h).floor().cast<std::int64_t>().eval(); };
  auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return std::uint64_t(i) << 42 | std::uint64_t(j) << 21 | std::uint64_t(k);
  };
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  for (int e = 0; e < ne; ++e) {
    const auto a = cell(blo[e]), b = cell(bhi[e]);
    for (auto i = a(0); i <= b(0); ++i)
      for (auto j = a(1); j <= b(1); ++j)
        for (auto k = a(2); k <= b(2); ++k) grid[key(i, j, k)].push_back(e);
  }
  std::optional<std::array<int, 2>> found;
  for (const auto& [k, members] : grid)
    for (size_t p = 0; p < members.size(); ++p)
      for (size_t q = p + 1; q < members.size(); ++q) {
        const int e = members[p], f = members[q];
        const Eigen::Array3d olo = blo[e].max(blo[f]), ohi = bhi[e].min(bhi[f]);
        if ((olo > ohi).any()) continue;
        const auto c = cell(olo);  // each pair once: in the cell of its boxes' overlap corner
        if (key(c(0), c(1), c(2)) != k || !triangles_cross(X, T, e, f)) continue;
        const std::array<int, 2> pair{std::min(e, f), std::max(e, f)};
        if (!found || pair < *found) found = pair;  // the same answer whatever the hash order
      }
  return found;
}

void drop_unused_vertices(Points& X, Triangles& T) {
  std::vector<int> index(static_cast<size_t>(X.rows()), -1);
  for (int e = 0; e < T.rows(); ++e)
    for (int k = 0; k < T.cols(); ++k) index[static_cast<size_t>(T(e, k))] = 0;
  int n = 0;
  for (int& i : index)
    if (i == 0) i = n++;
  if (n == X.rows()) return;
  Points Y(n, 3);
  for (int v = 0; v < X.rows(); ++v)
    if (index[static_cast<size_t>(v)] >= 0) Y.row(index[static_cast<size_t>(v)]) = X.row(v);
  for (int e = 0; e < T.rows(); ++e)
    for (int k = 0; k < T.cols(); ++k) T(e, k) = index[static_cast<size_t>(T(e, k))];
  X = std::move(Y);
}

void centre_and_scale_to_unit_radius(Points& X, const Triangles& T) {
  const VolumeMoments m = volume_moments(X, T);
  X.rowwise() -= m.centroid.transpose();
  X *= std::cbrt(4.0 * std::numbers::pi / (3.0 * m.volume));
}

int project_radially_on_unit_sphere(Points& X, const Triangles& T) {
  for (int e = 0; e < T.rows(); ++e)
    if (!(vertex(X, T(e, 0)).dot(vertex(X, T(e, 1)).cross(vertex(X, T(e, 2)))) > 0)) return e;
  X.rowwise().normalize();
  return -1;
}

}  // namespace capsim::geo
