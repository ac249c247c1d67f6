// The actionable fold message (see fold_report.hpp).
#include "orchestrator/outputs/fold_report.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

#include "geometry/orientation.hpp"

namespace capsim::orch {
namespace {

/// The smallest node tension over element e's corners, NaN when the wall sent none.
double element_tension_min(const geo::Triangles& T, int e, const Eigen::VectorXd& node) {
  if (e < 0 || e >= T.rows() || node.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const int i = T(e, k);
    if (i < 0 || i >= node.size()) return std::numeric_limits<double>::quiet_NaN();
    m = std::min(m, node(i));
  }
  return m;
}

/// What a user can change, for this scene, with the evidence for each (docs/validation.md). Not
/// offered: a thicker shell, which did not avoid a fold that follows the capsule's own squeeze
/// (C3SK Ca_s = 1.3: alpha = 0.02 and 0.05 fold within 2.2 gamma_dot t of alpha = 0.01).
std::vector<std::string> remedies(const Scene& s) {
  std::vector<std::string> r;
  const bool membrane = s.wall.model == protocol::WallModel::kMembrane;
  const bool relaxed = s.wall.wrinkling == protocol::WallWrinkling::kTensionField;
  if (membrane && !relaxed)
    r.push_back(
        "wall.wrinkling = \"tension-field\" (a membrane that carries no compression, so no wrinkle grows; it "
        "avoided most of the phase-diagram folds it was tried on, not all, and changes the answer where the "
        "plain wall is compressed: docs/validation.md \"Folds on the phase diagrams\")");
  if (membrane && s.mesh.element == MeshElement::kP1)
    r.push_back(
        relaxed ? "mesh.element = \"p2\" (with the tension field, P2 s = 2 ran a C3SK point that P1 s = 3 and s = 2 "
                  "fold to gamma_dot t 250, one point measured: docs/validation.md \"Folds on the phase diagrams\")"
                : "mesh.element = \"p2\" (curved elements on the same mesh fold less often, not never: "
                  "docs/validation.md \"Folds on the phase diagrams\")");
  if (s.mesh.element == MeshElement::kP1 && s.mesh.subdivisions > 2)
    r.push_back(fmt::format("a coarser flat mesh, mesh.subdivisions = {} (it admits no wrinkles as short)",
                            s.mesh.subdivisions - 1));
  if (membrane && !relaxed)
    r.push_back(
        "wall.model = \"shell\" with a small wall.thickness (bending stiffness gives the wrinkles a length; a "
        "different wall, docs/validation.md \"Capsule with a bending wall\")");
  return r;
}

void append_remedies(std::string& out, const std::vector<std::string>& r) {
  if (r.empty()) {
    out += " No remedy of docs/errors.md applies to this scene.";
    return;
  }
  out += " Remedies:";
  for (size_t i = 0; i < r.size(); ++i) out += fmt::format(" ({}) {}{}", i + 1, r[i], i + 1 < r.size() ? ";" : ".");
}

std::string compression_text(const geo::Triangles& T, int e, const WallCompression& c) {
  if (!c.known) return "the wall's tensions before the step are not known";
  const double at_element = element_tension_min(T, e, c.node_tension_min);
  std::string text = fmt::format("at t = {:.6g}, the last accepted state, the smallest principal tension", c.t);
  if (at_element == at_element) text += fmt::format(" at the element's nodes was {:.4g},", at_element);
  text += fmt::format(" over the wall {:.4g} (the tension_min column)", c.tension_min);
  text += c.tension_min < 0 ? ": the wall was under compression" : ": the wall was not under compression";
  return text;
}

}  // namespace

std::string explain_fold(const std::string& cause, const Scene& scene, const geo::Triangles& T,
                         const WallCompression& c, double t, double dt) {
  const std::optional<int> e = geo::folded_element_of(cause);
  if (!e) return cause;
  std::string out = fmt::format(
      "{}. The wall folded at element {} in the step from t = {:.6g} (dt = {:.3g}, the "
      "smallest step tried); {}.",
      cause, *e, t, dt, compression_text(T, *e, c));
  const std::vector<std::string> r = remedies(scene);
  const bool relaxed = scene.wall.model == protocol::WallModel::kMembrane &&
                       scene.wall.wrinkling == protocol::WallWrinkling::kTensionField;
  if (relaxed) {
    // Measured (C3SK Ca_s = 1.3): the folding element is fully wrinkled and flattens across its
    // tension; a 10x smaller step tolerance folds the same element at the same time.
    out +=
        " A tension-field membrane carries no compression, but where it is wrinkled or slack nothing resists "
        "squeezing an element across its tension, so the flow can flatten one until it turns over; a smaller "
        "time step does not prevent it.";
    append_remedies(out, r);
  } else if (c.known && c.tension_min < 0) {
    out += scene.wall.model == protocol::WallModel::kMembrane
               ? " A membrane without bending stiffness wrinkles at the mesh scale under compression until an element "
                 "turns over."
               : " A compressed wall wrinkles; wrinkles shorter than the mesh resolves end in a fold.";
    append_remedies(out, r);
  } else {
    out += " Remedies: a smaller time.tolerance (or time.dt), or the remedies of docs/errors.md.";
  }
  out += " See docs/errors.md, \"A membrane that folds\".";
  return out;
}

}  // namespace capsim::orch
