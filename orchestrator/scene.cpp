#include "orchestrator/scene.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

namespace capsim::orch {
namespace {

enum class Type { kString, kNumber, kInteger, kBool, kNumberList };

struct KeySpec {
  const char* key;
  Type type;
  SceneValue default_value;
  std::vector<std::string> allowed;  ///< for strings: allowed values; empty = free text
  double min = -INFINITY, max = INFINITY;
  bool min_open = false;  ///< value must be > min (not ≥)
  const char* doc;
};

/// The schema row of a choice: its spellings and default from the choice's table (protocol/choices.hpp,
/// orchestrator/scene_choices.hpp).
template <class Table>
KeySpec choice_key(const Table& table, const char* doc) {
  return {
      table.key, Type::kString, std::string(table.default_spelling()), table.spellings(), -INFINITY, INFINITY, false,
      doc};
}

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> s = {
      choice_key(kCapsuleShapes,
                 "initial shape, equal-volume radius 1: sphere, spheroid of capsule.aspect_ratio, rbc (the Evans-Fung "
                 "biconcave disc), or file (the mesh of capsule.mesh_file)"),
      {"capsule.mesh_file",
       Type::kString,
       std::string(""),
       {},
       -INFINITY,
       INFINITY,
       false,
       "the closed P1 triangle surface of capsule.shape = \"file\": .off, .obj (triangles only), .stl (ASCII or "
       "binary) or .vtp (ASCII or appended raw, as capsim writes it); checked closed, manifold, connected, not "
       "self-intersecting, and turned outward; a relative path is taken from the scene file's folder (from the working "
       "folder in --set)"},
      choice_key(kMeshScalings,
                 "capsule.mesh_file's coordinates: equal-volume = volume centroid moved to the origin and scaled to "
                 "equal-volume radius 1 (flat facets), none = used as written (a mesh already in units of the radius, "
                 "e.g. a capsim vtk/step_*.vtp)"),
      {"capsule.aspect_ratio",
       Type::kNumber,
       1.0,
       {},
       0.0,
       INFINITY,
       true,
       "a/b of the spheroid (> 1 prolate, < 1 oblate)"},
      {"capsule.orientation_deg",
       Type::kNumber,
       0.0,
       {},
       -360,
       360,
       false,
       "zeta0: tilt of the revolution axis (e_z; of a file shape, the file's z axis) about e_x, degrees"},
      choice_key(kReferenceShapes,
                 "stress-free shape of the wall, equal-volume radius 1: the initial shape, the sphere, or a spheroid "
                 "of capsule.reference_aspect_ratio tilted like the capsule (of a file shape: its radial projection, "
                 "for star-shaped meshes only)"),
      {"capsule.reference_aspect_ratio", Type::kNumber, 1.0, {}, 0.0, INFINITY, true, "a/b of the reference spheroid"},
      {"capsule.prestress",
       Type::kNumber,
       0.0,
       {},
       -1.0,
       INFINITY,
       true,
       "alpha_p: the initial positions are (1 + alpha_p) times those of capsule.shape (Lac & Barthes-Biesel 2005)"},
      choice_key(kBaseSolids, "solid subdivided into the sphere mesh"),
      {"mesh.subdivisions",
       Type::kInteger,
       3.0,
       {},
       0,
       7,
       false,
       "s: N_E = 20*4^s (icosahedron) or 8*4^s (octahedron)"},
      choice_key(kMeshElements, "p1 flat or p2 curved triangles"),
      choice_key(protocol::kWallModels, "2D membrane or MITC3 thin shell"),
      choice_key(protocol::kWallLaws, "membrane constitutive law"),
      {"wall.skalak_c", Type::kNumber, 1.0, {}, -0.5, INFINITY, true, "C of the Skalak law (> -1/2)"},
      {"wall.poisson", Type::kNumber, 0.5, {}, -1.0, 1.0, true, "nu_s (membrane Hooke, < 1) or nu (shell, <= 0.5)"},
      {"wall.thickness", Type::kNumber, 0.01, {}, 0.0, 0.5, true, "alpha = h/l (shell)"},
      choice_key(protocol::kMassMatrices,
                 "membrane: mass matrix of M q = dW/dx (default: row-sum on p1, consistent on p2; consistent is the "
                 "seed's Eq. 3.7; row-sum and voronoi: diagonal, p1 only)"),
      choice_key(protocol::kFlowKinds, "background flow"),
      {"flow.capillary", Type::kNumber, 0.6, {}, 0.0, INFINITY, true, "Ca_s = mu*gamma_dot*l/G_s"},
      {"flow.viscosity_ratio", Type::kNumber, 1.0, {}, 0.0, INFINITY, true, "lambda = inner/outer viscosity"},
      {"flow.gradient",
       Type::kNumberList,
       std::vector<double>{},
       {},
       -INFINITY,
       INFINITY,
       false,
       "9 values, row-major traceless A (linear flow)"},
      {"flow.centerline_velocity", Type::kNumber, 1.0, {}, -INFINITY, INFINITY, false, "U (poiseuille)"},
      {"flow.tube_radius", Type::kNumber, 10.0, {}, 0.0, INFINITY, true, "R (poiseuille)"},
      {"flow.stop_at",
       Type::kNumber,
       0.0,
       {},
       0.0,
       INFINITY,
       false,
       "time the far flow is switched off: the capsule relaxes in fluid at rest (0 = never)"},
      {"flow.capillary_after",
       Type::kNumberList,
       std::vector<double>{},
       {},
       -INFINITY,
       INFINITY,
       false,
       "[T1, Ca1, T2, Ca2, ...]: Ca_s becomes Ca_i from time T_i on (times increasing)"},
      choice_key(
          kIntegrators,
          "time integrator (adaptive: Heun-Euler pair; rkc2: Runge-Kutta-Chebyshev, stages from the spectral radius)"),
      {"time.dt", Type::kNumber, 0.0, {}, 0.0, INFINITY, false, "time step (0 = automatic from the stability limit)"},
      {"time.t_end", Type::kNumber, 10.0, {}, 0.0, INFINITY, true, "end time (units of 1/gamma_dot)"},
      {"time.tolerance",
       Type::kNumber,
       0.0,
       {},
       0.0,
       1.0,
       false,
       "adaptive: max local position error per step (units of l); 0 = tied to the mesh, 7 dx^3 clamped to [1e-5, 1e-2] "
       "(docs/performance.md)"},
      choice_key(kOnFailures,
                 "on a numerical failure (a server's NUMERICAL_FAILURE, e.g. a shell Newton that does not converge, or "
                 "non-finite positions / a volume error above time.max_volume_error after a step): retry the step with "
                 "dt/2, down to dt/1024 (dt grows back after 50 good steps), or stop with a checkpoint"),
      {"time.volume_correction",
       Type::kBool,
       true,
       {},
       -INFINITY,
       INFINITY,
       false,
       "remove the discrete normal flux of the velocities so the volume is conserved (the removed flux is the column "
       "volume_flux_removed)"},
      {"time.max_volume_error",
       Type::kNumber,
       0.05,
       {},
       0.0,
       INFINITY,
       true,
       "relative volume error treated as a blow-up"},
      {"output.every", Type::kNumber, 0.1, {}, 0.0, INFINITY, true, "timeseries row interval"},
      {"output.vtk_every", Type::kNumber, 0.0, {}, 0.0, INFINITY, false, "VTK snapshot interval (0 = off)"},
      {"output.checkpoint_every", Type::kNumber, 1.0, {}, 0.0, INFINITY, false, "checkpoint interval (0 = off)"},
      choice_key(kShapeMeasures,
                 "surface the shape columns (Dxy, theta, D*, L*) are measured on: curved lift through the nodes or the "
                 "flat facets"),
      {"output.progress_every_s",
       Type::kNumber,
       10.0,
       {},
       0.0,
       INFINITY,
       true,
       "wall seconds between log progress lines (non-terminal)"},
      {"solvers.fluid",
       Type::kString,
       std::string("spawn"),
       {},
       -INFINITY,
       INFINITY,
       false,
       "\"spawn\", \"stub\" (in-process free flow) or an endpoint tcp://host:port, ipc://path"},
      {"solvers.shell",
       Type::kString,
       std::string("spawn"),
       {},
       -INFINITY,
       INFINITY,
       false,
       "\"spawn\", \"stub\" (in-process zero load) or an endpoint"},
      choice_key(protocol::kFluidModels, "physics the fluid server runs (free-flow: v = v_inf, a test stub)"),
      choice_key(protocol::kWallPhysics, "physics the shell server runs (springs/zero-load: test stubs)"),
      choice_key(protocol::kFluidMethods, "iterative method for lambda != 1"),
      choice_key(
          protocol::kFluidQuadratures,
          "quadrature on regular elements: distance-adaptive (its far field by the treecode from 5000 nodes on), tree "
          "= the treecode at any size, or full = the seed's 12 points everywhere (default = the server's: full)"),
      choice_key(protocol::kFluidGeometries,
                 "integration surface of P1 walls: curved through the nodes, or the flat facets (the seed's)"),
      {"solvers.fluid_tolerance",
       Type::kNumber,
       0.0,
       {},
       0.0,
       1.0,
       false,
       "stopping tolerance for lambda != 1: the GMRES relative residual, or the relaxation's largest velocity "
       "change per sweep over omega (0 = server default: 1e-8, 1e-6)"},
      {"solvers.threads", Type::kInteger, 0.0, {}, 0, 1024, false, "threads per spawned server (0 = all cores)"},
      {"solvers.timeout_s", Type::kNumber, 120.0, {}, 0.0, INFINITY, true, "seconds to wait for one reply"},
      {"solvers.retries",
       Type::kInteger,
       3.0,
       {},
       1,
       100,
       false,
       "tries per request before a remote server counts as lost"},
      {"solvers.fluid_public_key",
       Type::kString,
       std::string(""),
       {},
       -INFINITY,
       INFINITY,
       false,
       "file with the fluid server's CURVE public key (capsim keygen): connect to the solvers.fluid endpoint with "
       "CURVE (docs/remote.md)"},
      {"solvers.shell_public_key",
       Type::kString,
       std::string(""),
       {},
       -INFINITY,
       INFINITY,
       false,
       "file with the shell server's CURVE public key: connect to the solvers.shell endpoint with CURVE"},
      {"solvers.client_secret_key",
       Type::kString,
       std::string(""),
       {},
       -INFINITY,
       INFINITY,
       false,
       "file with this orchestrator's CURVE secret key (mode 0600); needed with either public key"},
      {"solvers.max_restarts",
       Type::kInteger,
       5.0,
       {},
       0,
       1000,
       false,
       "restarts of a spawned server before the run stops"},
  };
  return s;
}

const KeySpec* find_spec(const std::string& key) {
  for (const auto& k : schema())
    if (key == k.key) return &k;
  return nullptr;
}

std::string type_name(Type t) {
  switch (t) {
    case Type::kString:
      return "a string";
    case Type::kNumber:
      return "a number";
    case Type::kInteger:
      return "an integer";
    case Type::kBool:
      return "true or false";
    case Type::kNumberList:
      return "a list of numbers";
  }
  return "?";
}

// Shortest decimal that reads back to the same double (0.6, not 0.59999999999999998). −0 is
// written as 0: in a list "-0" reads back as the TOML integer 0 and would lose its sign, so
// the resolved scene would not repeat itself; no scene value means anything by the sign of 0.
std::string format_double(double d) {
  if (d == 0.0) d = 0.0;
  char b[32];
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(b, sizeof(b), "%.*g", p, d);
    if (std::strtod(b, nullptr) == d) break;
  }
  return b;
}

/// A TOML basic string: quotes and backslashes escaped (control characters never reach here:
/// check_value refuses them), so the resolved scene.toml reads back to the same value.
std::string toml_quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + '"';
}

std::string show(const SceneValue& v) {
  std::ostringstream o;
  if (auto s = std::get_if<std::string>(&v))
    o << toml_quoted(*s);
  else if (auto d = std::get_if<double>(&v))
    o << format_double(*d);
  else if (auto b = std::get_if<bool>(&v))
    o << (*b ? "true" : "false");
  else {
    o << '[';
    const auto& l = std::get<std::vector<double>>(v);
    for (size_t i = 0; i < l.size(); ++i) o << (i ? ", " : "") << format_double(l[i]);
    o << ']';
  }
  return o.str();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ("\"" + v[i] + "\"");
  return s;
}

std::string known_keys_hint(const std::string& key) {
  const std::string table = key.substr(0, key.find('.'));
  std::string s;
  for (const auto& k : schema())
    if (std::string(k.key).rfind(table + ".", 0) == 0) s += (s.empty() ? "" : ", ") + std::string(k.key);
  if (s.empty()) {
    std::vector<std::string> tables;
    for (const auto& k : schema()) {
      std::string t = std::string(k.key).substr(0, std::string(k.key).find('.'));
      if (tables.empty() || tables.back() != t) tables.push_back(t);
    }
    return "known tables: " + join(tables);
  }
  return "known keys: " + s;
}

/// Scene strings are paths, addresses and names: valid UTF-8 (TOML's own encoding, so a value
/// set by --set survives the resolved scene.toml of the run folder) and no control characters.
bool plain_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) return false;
    const int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xe ? 2 : (c >> 3) == 0x1e ? 3 : -1;
    if (extra < 0 || i + extra >= s.size()) return false;
    uint32_t cp = extra == 0 ? c : extra == 1 ? (c & 0x1f) : extra == 2 ? (c & 0x0f) : (c & 0x07);
    for (int j = 1; j <= extra; ++j) {
      const auto d = static_cast<unsigned char>(s[i + j]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3f);
    }
    static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};  // shortest form only
    if (cp < kMin[extra] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += extra + 1;
  }
  return true;
}

void check_value(const KeySpec& k, const SceneValue& v) {
  auto fail = [&](const std::string& why) {
    throw SceneError("scene key '" + std::string(k.key) + "' = " + show(v) + ": " + why);
  };
  if (k.type == Type::kString) {
    const auto& s = std::get<std::string>(v);
    if (!plain_utf8(s))
      throw SceneError("scene key '" + std::string(k.key) +
                       "': a string must be valid UTF-8 without control characters");
    if (!k.allowed.empty() && std::find(k.allowed.begin(), k.allowed.end(), s) == k.allowed.end())
      fail("allowed values are " + join(k.allowed));
    return;
  }
  if (k.type == Type::kNumber || k.type == Type::kInteger) {
    const double d = std::get<double>(v);
    if (!std::isfinite(d)) fail("must be a finite number");
    if (k.type == Type::kInteger && d != std::floor(d)) fail("must be an integer");
    std::ostringstream range;
    range << (k.min_open ? "> " : ">= ") << k.min;
    if (k.min_open ? !(d > k.min) : !(d >= k.min)) fail("must be " + range.str());
    if (d > k.max) fail("must be <= " + show(k.max));
  }
  if (k.type == Type::kNumberList)
    for (double d : std::get<std::vector<double>>(v))
      if (!std::isfinite(d)) fail("every entry must be a finite number");
}

SceneValue from_node(const KeySpec& k, const toml::node& n, const std::string& where) {
  auto fail = [&]() -> SceneValue {
    throw SceneError(where + ": scene key '" + std::string(k.key) + "' must be " + type_name(k.type));
  };
  switch (k.type) {
    case Type::kString:
      if (auto s = n.value<std::string>(); s && n.is_string()) return *s;
      return fail();
    case Type::kBool:
      if (n.is_boolean()) return *n.value<bool>();
      return fail();
    case Type::kNumber:
    case Type::kInteger:
      if (n.is_integer() || n.is_floating_point()) return *n.value<double>();
      return fail();
    case Type::kNumberList: {
      const auto* arr = n.as_array();
      if (!arr) return fail();
      std::vector<double> out;
      for (const auto& e : *arr) {
        if (!(e.is_integer() || e.is_floating_point())) return fail();
        out.push_back(*e.value<double>());
      }
      return out;
    }
  }
  return fail();
}

/// `path` made absolute against the folder `base` (unchanged if it is absolute already).
std::string absolute_path(const std::string& path, const std::filesystem::path& base) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? path : (base / p).lexically_normal().string();
}

/// flow.capillary_after: pairs (T_i, Ca_i), T_i > 0 increasing, Ca_i > 0.
void check_capillary_schedule(const std::vector<double>& v) {
  auto fail = [&](const std::string& why) {
    throw SceneError("scene key 'flow.capillary_after' = " + show(v) + ": " + why);
  };
  if (v.size() % 2) fail("expected pairs [T1, Ca1, T2, Ca2, ...] (an even number of values)");
  for (size_t i = 0; i < v.size(); i += 2) {
    if (!(v[i] > (i ? v[i - 2] : 0.0))) fail("the times must be > 0 and increasing");
    if (!(v[i + 1] > 0)) fail("every Ca_s must be > 0");
  }
}

template <class T>
T get(const std::map<std::string, SceneValue>& m, const std::string& key) {
  return std::get<T>(m.at(key));
}

/// The typed value of a validated choice key.
template <class Table>
auto choice(const std::map<std::string, SceneValue>& m, const Table& table) {
  return table.value_of(get<std::string>(m, table.key));
}

/// capsule.shape = "file" and capsule.mesh_file go together; the file is a P1 mesh of its own,
/// so the keys that build the icosphere must keep their defaults.
void check_file_shape(const std::map<std::string, SceneValue>& m) {
  const bool file = choice(m, kCapsuleShapes) == CapsuleShape::kFile;
  const std::string& path = get<std::string>(m, "capsule.mesh_file");
  if (file && path.empty())
    throw SceneError("scene key 'capsule.mesh_file' is empty: capsule.shape = \"file\" needs the path of a mesh file");
  if (!file && !path.empty())
    throw SceneError("scene key 'capsule.mesh_file' = \"" + path +
                     "\": only used with capsule.shape = \"file\"; set the shape or remove the key");
  if (!file && choice(m, kMeshScalings) != MeshScaling::kEqualVolume)
    throw SceneError("scene key 'capsule.mesh_scaling' = " + show(m.at("capsule.mesh_scaling")) +
                     ": only used with capsule.shape = \"file\"");
  if (!file) return;
  if (choice(m, kMeshElements) != MeshElement::kP1)
    throw SceneError("scene key 'mesh.element' = " + show(m.at("mesh.element")) +
                     ": capsule.shape = \"file\" reads flat P1 triangles; use \"p1\"");
  for (const char* key : {"mesh.subdivisions", "mesh.base"})
    if (!(m.at(key) == find_spec(key)->default_value))
      throw SceneError("scene key '" + std::string(key) + "' = " + show(m.at(key)) +
                       ": does not apply to capsule.shape = \"file\" (the file is the mesh); remove the key");
}

}  // namespace

SceneConfig::SceneConfig() {
  for (const auto& k : schema()) values_[k.key] = k.default_value;
}

void SceneConfig::assign(const std::string& key, const SceneValue& value, const std::string& origin) {
  const KeySpec* k = find_spec(key);
  if (!k) throw SceneError(origin + ": unknown scene key '" + key + "' (" + known_keys_hint(key) + ")");
  check_value(*k, value);
  values_[key] = value;
}

SceneConfig SceneConfig::from_toml(const std::string& text, const std::string& origin) {
  SceneConfig c;
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax error: " << e.description();
    throw SceneError(m.str());
  }
  for (const auto& [tname, tnode] : root) {
    const std::string table(tname.str());
    const auto* tab = tnode.as_table();
    if (!tab)
      throw SceneError(origin + ": top-level key '" + table + "' must be a table ([" + table + "]); " +
                       known_keys_hint(table + "."));
    for (const auto& [kname, knode] : *tab) {
      const std::string key = table + "." + std::string(kname.str());
      const KeySpec* k = find_spec(key);
      if (!k) throw SceneError(origin + ": unknown scene key '" + key + "' (" + known_keys_hint(key) + ")");
      c.assign(key, from_node(*k, knode, origin), origin);
    }
  }
  return c;
}

SceneConfig SceneConfig::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError("cannot read scene file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  SceneConfig c = from_toml(ss.str(), path);
  // A relative mesh path is the scene file's neighbour; kept absolute so that the resolved
  // scene.toml in the run folder (and a resume from it) names the same file.
  auto& mesh = std::get<std::string>(c.values_.at("capsule.mesh_file"));
  if (!mesh.empty()) mesh = absolute_path(mesh, std::filesystem::absolute(path).parent_path());
  return c;
}

void SceneConfig::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set '" + assignment + "': expected key=value, e.g. --set flow.capillary=0.3");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  const KeySpec* k = find_spec(key);
  if (!k) throw SceneError("--set: unknown scene key '" + key + "' (" + known_keys_hint(key) + ")");
  SceneValue v;
  if (k->type == Type::kString) {
    v = (text.size() >= 2 && text.front() == '"' && text.back() == '"') ? text.substr(1, text.size() - 2) : text;
  } else {
    // Parse the value as a TOML right-hand side so numbers, booleans and lists read as in a file.
    try {
      toml::table t = toml::parse("v = " + text);
      v = from_node(*k, *t.get("v"), "--set " + key);
    } catch (const toml::parse_error&) {
      throw SceneError("--set " + key + "=" + text + ": scene key '" + key + "' must be " + type_name(k->type));
    }
  }
  if (key == "capsule.mesh_file" && !std::get<std::string>(v).empty())
    v = absolute_path(std::get<std::string>(v), std::filesystem::current_path());
  assign(key, v, "--set");
}

void SceneConfig::validate() const {
  for (const auto& k : schema()) check_value(k, values_.at(k.key));
  const auto& m = values_;
  auto fail = [](const std::string& s) { throw SceneError(s); };
  if (choice(m, protocol::kFlowKinds) == geo::FlowKind::kLinear) {
    const auto g = get<std::vector<double>>(m, "flow.gradient");
    if (g.size() != 9)
      fail("scene key 'flow.gradient' = " + show(g) + ": flow.kind = \"linear\" needs 9 values (row-major 3x3)");
    const double tr = g[0] + g[4] + g[8];
    double scale = 1.0;
    for (double x : g) scale = std::max(scale, std::abs(x));
    if (std::abs(tr) > 1e-12 * scale)
      fail("scene key 'flow.gradient': must be traceless (incompressible flow), trace = " + show(tr));
  }
  check_capillary_schedule(get<std::vector<double>>(m, "flow.capillary_after"));
  if (choice(m, kCapsuleShapes) != CapsuleShape::kSpheroid && get<double>(m, "capsule.aspect_ratio") != 1.0)
    fail("scene key 'capsule.aspect_ratio' = " + show(m.at("capsule.aspect_ratio")) +
         ": only used with capsule.shape = \"spheroid\"; set the shape or remove the key");
  check_file_shape(m);
  if (choice(m, kReferenceShapes) != ReferenceShape::kSpheroid &&
      get<double>(m, "capsule.reference_aspect_ratio") != 1.0)
    fail("scene key 'capsule.reference_aspect_ratio' = " + show(m.at("capsule.reference_aspect_ratio")) +
         ": only used with capsule.reference = \"spheroid\"; set the reference or remove the key");
  if (choice(m, protocol::kWallModels) == protocol::WallModel::kShell && get<double>(m, "wall.poisson") > 0.5)
    fail("scene key 'wall.poisson' = " + show(m.at("wall.poisson")) + ": the shell's Poisson ratio must be <= 0.5");
  for (const char* side : {"solvers.fluid", "solvers.shell"}) {
    const auto& s = get<std::string>(m, side);
    if (s != "spawn" && s != "stub" && s.rfind("tcp://", 0) != 0 && s.rfind("ipc://", 0) != 0)
      fail("scene key '" + std::string(side) + "' = \"" + s +
           "\": allowed values are \"spawn\", \"stub\", \"tcp://HOST:PORT\" or \"ipc://PATH\"");
  }
  const bool client_key = !get<std::string>(m, "solvers.client_secret_key").empty();
  bool any_server_key = false;
  for (const auto& [side, key] : {std::pair{"solvers.fluid", "solvers.fluid_public_key"},
                                  std::pair{"solvers.shell", "solvers.shell_public_key"}}) {
    if (get<std::string>(m, key).empty()) continue;
    any_server_key = true;
    const auto& target = get<std::string>(m, side);
    if (target == "spawn" || target == "stub")
      fail("scene key '" + std::string(key) + "': CURVE is for a remote endpoint, but " + side + " = \"" + target +
           "\" (spawned servers use a private ipc socket)");
    if (!client_key)
      fail("scene key '" + std::string(key) + "' needs solvers.client_secret_key (the client's own secret key file)");
  }
  if (client_key && !any_server_key)
    fail("scene key 'solvers.client_secret_key' needs solvers.fluid_public_key or solvers.shell_public_key");
  const bool p2 = choice(m, kMeshElements) == MeshElement::kP2;
  if (p2 && choice(m, protocol::kWallModels) != protocol::WallModel::kMembrane)
    fail(
        "scene key 'mesh.element' = \"p2\": curved P2 elements are for wall.model = \"membrane\"; the shell uses "
        "\"p1\" (MITC3)");
  const protocol::MassMatrix mass = choice(m, protocol::kMassMatrices);
  if (p2 && mass != protocol::MassMatrix::kConsistent && mass != protocol::MassMatrix::kDefault)
    fail("scene key 'wall.mass_matrix' = " + show(m.at("wall.mass_matrix")) +
         ": diagonal mass matrices are P1 only; use \"consistent\" with mesh.element = \"p2\"");
}

Scene SceneConfig::scene() const {
  validate();
  const auto& m = values_;
  Scene s;
  s.capsule.shape = choice(m, kCapsuleShapes);
  s.capsule.aspect_ratio = get<double>(m, "capsule.aspect_ratio");
  s.capsule.orientation_deg = get<double>(m, "capsule.orientation_deg");
  s.capsule.reference = choice(m, kReferenceShapes);
  s.capsule.reference_aspect_ratio = get<double>(m, "capsule.reference_aspect_ratio");
  s.capsule.prestress = get<double>(m, "capsule.prestress");
  s.capsule.mesh_file = get<std::string>(m, "capsule.mesh_file");
  s.capsule.mesh_scaling = choice(m, kMeshScalings);
  s.mesh.base = choice(m, kBaseSolids);
  s.mesh.subdivisions = static_cast<int>(get<double>(m, "mesh.subdivisions"));
  s.mesh.element = choice(m, kMeshElements);
  s.wall.model = choice(m, protocol::kWallModels);
  s.wall.law = choice(m, protocol::kWallLaws);
  s.wall.skalak_c = get<double>(m, "wall.skalak_c");
  s.wall.poisson = get<double>(m, "wall.poisson");
  s.wall.thickness = get<double>(m, "wall.thickness");
  s.wall.mass_matrix = choice(m, protocol::kMassMatrices);
  // Row-sum lumping is 5–8× more accurate than the consistent mass in coupled P1 runs and 3.6×
  // less stiff (docs/validation.md, "Mass matrix and shape measure"); P2 needs the consistent one.
  if (s.wall.mass_matrix == protocol::MassMatrix::kDefault)
    s.wall.mass_matrix =
        s.mesh.element == MeshElement::kP2 ? protocol::MassMatrix::kConsistent : protocol::MassMatrix::kRowSum;
  s.flow.kind = choice(m, protocol::kFlowKinds);
  s.flow.capillary = get<double>(m, "flow.capillary");
  s.flow.viscosity_ratio = get<double>(m, "flow.viscosity_ratio");
  s.flow.gradient = get<std::vector<double>>(m, "flow.gradient");
  s.flow.centerline_velocity = get<double>(m, "flow.centerline_velocity");
  s.flow.tube_radius = get<double>(m, "flow.tube_radius");
  s.flow.stop_at = get<double>(m, "flow.stop_at");
  s.flow.capillary_after = get<std::vector<double>>(m, "flow.capillary_after");
  s.time.integrator = choice(m, kIntegrators);
  s.time.dt = get<double>(m, "time.dt");
  s.time.t_end = get<double>(m, "time.t_end");
  s.time.tolerance = get<double>(m, "time.tolerance");
  s.time.on_failure = choice(m, kOnFailures);
  s.time.max_volume_error = get<double>(m, "time.max_volume_error");
  s.time.volume_correction = get<bool>(m, "time.volume_correction");
  s.output.every = get<double>(m, "output.every");
  s.output.vtk_every = get<double>(m, "output.vtk_every");
  s.output.checkpoint_every = get<double>(m, "output.checkpoint_every");
  s.output.progress_every_s = get<double>(m, "output.progress_every_s");
  s.output.shape_measure = choice(m, kShapeMeasures);
  s.solvers.fluid = get<std::string>(m, "solvers.fluid");
  s.solvers.shell = get<std::string>(m, "solvers.shell");
  s.solvers.fluid_model = choice(m, protocol::kFluidModels);
  s.solvers.wall_physics = choice(m, protocol::kWallPhysics);
  s.solvers.fluid_method = choice(m, protocol::kFluidMethods);
  s.solvers.fluid_quadrature = choice(m, protocol::kFluidQuadratures);
  s.solvers.fluid_geometry = choice(m, protocol::kFluidGeometries);
  s.solvers.fluid_tolerance = get<double>(m, "solvers.fluid_tolerance");
  s.solvers.threads = static_cast<int>(get<double>(m, "solvers.threads"));
  s.solvers.timeout_s = get<double>(m, "solvers.timeout_s");
  s.solvers.retries = static_cast<int>(get<double>(m, "solvers.retries"));
  s.solvers.max_restarts = static_cast<int>(get<double>(m, "solvers.max_restarts"));
  s.solvers.fluid_public_key = get<std::string>(m, "solvers.fluid_public_key");
  s.solvers.shell_public_key = get<std::string>(m, "solvers.shell_public_key");
  s.solvers.client_secret_key = get<std::string>(m, "solvers.client_secret_key");
  return s;
}

std::string SceneConfig::to_toml() const {
  std::ostringstream o;
  o << "# Resolved capsim scene: every key, defaults included.\n";
  std::string table;
  for (const auto& k : schema()) {
    const std::string key = k.key, t = key.substr(0, key.find('.'));
    if (t != table) {
      o << (table.empty() ? "" : "\n") << "[" << t << "]\n";
      table = t;
    }
    o << key.substr(key.find('.') + 1) << " = ";
    const SceneValue& v = values_.at(key);
    if (k.type == Type::kInteger)
      o << static_cast<long long>(std::get<double>(v));
    else if (const double* d = std::get_if<double>(&v)) {
      std::string s = format_double(*d);
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
      o << s;
    } else
      o << show(v);
    o << "  # " << k.doc << "\n";
  }
  return o.str();
}

std::string scene_number_text(double d) { return format_double(d); }

std::string SceneConfig::value_text(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw SceneError("unknown scene key '" + key + "'");
  return show(it->second);
}

std::vector<std::string> SceneConfig::keys() const {
  std::vector<std::string> out;
  for (const auto& k : schema()) out.push_back(k.key);
  return out;
}

std::vector<std::pair<std::string, std::string>> SceneConfig::documented_keys() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& k : schema()) {
    std::string doc = std::string(k.doc) + " [default " + show(k.default_value) + "]";
    if (!k.allowed.empty()) doc += " {" + join(k.allowed) + "}";
    out.emplace_back(k.key, doc);
  }
  return out;
}

}  // namespace capsim::orch
