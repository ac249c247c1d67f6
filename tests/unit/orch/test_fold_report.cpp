// Verify that the failure of a folded membrane is made actionable (docs/errors.md, "A membrane
// that folds"): it keeps the server's cause and adds the element, the time, the compressive
// tension at the element's nodes and over the wall, and only the remedies that apply to the
// scene; that any other failure is passed on unchanged; and that only a fold's message yields an
// element (geo_orientation checks it on the messages geo::find_folded_element writes).
#include <gtest/gtest.h>

#include "geometry/orientation.hpp"
#include "orchestrator/outputs/fold_report.hpp"

using namespace capsim;
using namespace capsim::orch;

namespace {
const std::string kFold =
    "capsim-shell: NUMERICAL_FAILURE: positions: element 1 is folded over its neighbours: signed area ratio "
    "J = -4.6e-08 <= 0 (its normal points against theirs; 1 element(s) with J <= 0)";

geo::Triangles two_elements() {
  geo::Triangles T(2, 3);
  T << 0, 1, 2, 1, 3, 2;
  return T;
}

WallCompression compressed() {
  WallCompression c{true, 26.428, -0.5598, Eigen::VectorXd(4)};
  c.node_tension_min << -0.5598, -0.10, 0.30, -0.2332;  // element 1: nodes 1, 3, 2 -> min -0.2332
  return c;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST(FoldReport, ReadsTheElementFromTheMessageOnly) {
  // geo_orientation reads it back from real FoldCheck messages of a folded icosphere.
  EXPECT_EQ(geo::folded_element_of(kFold), 1);
  EXPECT_EQ(geo::folded_element_of("element 573 is folded over its neighbours: J = -1"), 573);
  EXPECT_FALSE(geo::folded_element_of("the wall is turned inside out (mirrored): element 0 faces inward"));
  EXPECT_FALSE(geo::folded_element_of("element x is folded over its neighbours"));
  EXPECT_FALSE(geo::folded_element_of("element -3 is folded over its neighbours"));
  EXPECT_FALSE(geo::folded_element_of("adaptive step size fell below dt_min = 1e-6"));
}

TEST(FoldReport, NamesElementTimeTensionsAndTheRemediesOfAFlatMembrane) {
  Scene s;  // the defaults: membrane, P1, s = 3
  const std::string m = explain_fold(kFold, s, two_elements(), compressed(), 26.428, 2.44e-5);
  EXPECT_TRUE(m.starts_with(kFold)) << m;  // the server's cause first, as it was
  EXPECT_TRUE(has(m, "folded at element 1 in the step from t = 26.428 (dt = 2.44e-05")) << m;
  EXPECT_TRUE(has(m, "at the element's nodes was -0.2332")) << m;  // the min over nodes 1, 3, 2
  EXPECT_TRUE(has(m, "over the wall -0.5598")) << m;
  EXPECT_TRUE(has(m, "the wall was under compression")) << m;
  EXPECT_TRUE(has(m, "Remedies: (1) wall.wrinkling = \"tension-field\"")) << m;  // the one measured to work most
  EXPECT_TRUE(has(m, "mesh.element = \"p2\"")) << m;
  EXPECT_TRUE(has(m, "mesh.subdivisions = 2")) << m;
  EXPECT_TRUE(has(m, "wall.model = \"shell\"")) << m;
  EXPECT_TRUE(has(m, "docs/errors.md")) << m;
}

TEST(FoldReport, OffersOnlyTheRemediesThatChangeSomething) {
  Scene p2;
  p2.mesh.element = MeshElement::kP2;
  const std::string a = explain_fold(kFold, p2, two_elements(), compressed(), 1.0, 0.1);
  EXPECT_FALSE(has(a, "mesh.element = \"p2\"")) << a;
  EXPECT_FALSE(has(a, "mesh.subdivisions")) << a;
  EXPECT_TRUE(has(a, "wall.model = \"shell\"")) << a;
  Scene coarse;
  coarse.mesh.subdivisions = 2;
  EXPECT_FALSE(has(explain_fold(kFold, coarse, two_elements(), compressed(), 1.0, 0.1), "mesh.subdivisions"));
  // A compressed shell: the coarser mesh, not a thicker shell (measured: C3SK Ca_s = 1.3 folds as
  // a shell of alpha = 0.01, 0.02 and 0.05 on P1 s = 3 alike, docs/validation.md "Folds on the
  // phase diagrams"), and no membrane remedy.
  Scene shell;
  shell.wall.model = protocol::WallModel::kShell;
  const std::string b = explain_fold(kFold, shell, two_elements(), compressed(), 1.0, 0.1);
  EXPECT_FALSE(has(b, "wall.model = \"shell\"")) << b;
  EXPECT_FALSE(has(b, "mesh.element = \"p2\"")) << b;
  EXPECT_FALSE(has(b, "wall.wrinkling")) << b;
  EXPECT_FALSE(has(b, "thicker")) << b;
  EXPECT_TRUE(has(b, "Remedies: (1) a coarser flat mesh, mesh.subdivisions = 2")) << b;
  // Where nothing applies (a shell on P1 s = 2) the message says so rather than listing nothing.
  Scene coarse_shell = shell;
  coarse_shell.mesh.subdivisions = 2;
  EXPECT_TRUE(has(explain_fold(kFold, coarse_shell, two_elements(), compressed(), 1.0, 0.1), "No remedy"));
  // A wall that was not compressed: the fold is not a wrinkle, the step is suspect.
  WallCompression taut = compressed();
  taut.tension_min = 0.2;
  taut.node_tension_min.setConstant(0.2);
  const std::string c = explain_fold(kFold, Scene{}, two_elements(), taut, 1.0, 0.1);
  EXPECT_TRUE(has(c, "not under compression")) << c;
  EXPECT_FALSE(has(c, "mesh.element = \"p2\"")) << c;
  EXPECT_TRUE(has(c, "time.tolerance")) << c;
  // Without node tensions (or before any state was accepted) it says what it does not know.
  WallCompression no_nodes = compressed();
  no_nodes.node_tension_min.resize(0);
  const std::string d = explain_fold(kFold, Scene{}, two_elements(), no_nodes, 1.0, 0.1);
  EXPECT_FALSE(has(d, "element's nodes")) << d;
  EXPECT_TRUE(has(d, "over the wall -0.5598")) << d;
  EXPECT_TRUE(has(explain_fold(kFold, Scene{}, two_elements(), WallCompression{}, 1.0, 0.1), "not known"));
}

TEST(FoldReport, ATensionFieldMembraneIsNotSentToTheTimeStepOrToItself) {
  // Its tension_min is 0 at the fold (it carries no compression), which for a plain wall would
  // point at the step; measured on C3SK Ca_s = 1.3, a 10x smaller tolerance folds the same
  // element at the same time, so the message names the wrinkled element's flattening instead.
  Scene tf;
  tf.wall.wrinkling = protocol::WallWrinkling::kTensionField;
  WallCompression relaxed = compressed();
  relaxed.tension_min = 0.0;
  relaxed.node_tension_min.setZero();
  const std::string m = explain_fold(kFold, tf, two_elements(), relaxed, 54.4, 1e-5);
  EXPECT_TRUE(has(m, "folded at element 1 in the step from t = 54.4")) << m;
  EXPECT_TRUE(has(m, "not under compression")) << m;
  EXPECT_TRUE(has(m, "tension-field membrane carries no compression")) << m;
  EXPECT_FALSE(has(m, "time.tolerance")) << m;
  EXPECT_FALSE(has(m, "wall.wrinkling")) << m;
  EXPECT_TRUE(has(m, "Remedies: (1) mesh.element = \"p2\" (with the tension field")) << m;
  EXPECT_TRUE(has(m, "(2) a coarser flat mesh, mesh.subdivisions = 2")) << m;
  tf.mesh.element = MeshElement::kP2;  // P2 already: nothing measured is left to offer
  EXPECT_TRUE(has(explain_fold(kFold, tf, two_elements(), relaxed, 54.4, 1e-5), "No remedy")) << m;
}

TEST(FoldReport, PassesEveryOtherFailureOnUnchanged) {
  for (const std::string cause : {"adaptive step size fell below dt_min = 0.001",
                                  "capsim-shell: NUMERICAL_FAILURE: positions: the wall is turned inside out",
                                  "relative volume error 0.06 > 0.05: reduce time.dt"})
    EXPECT_EQ(explain_fold(cause, Scene{}, two_elements(), compressed(), 1.0, 0.1), cause);
}
