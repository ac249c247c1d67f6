// The three far-field rules (see far_field.hpp). Their quadratures are built at the first
// evaluation (they need the positions) and updated in place after it: no allocation then.
#include "fluid_solver/far_field.hpp"

#include <optional>
#include <utility>
#include <vector>

#include "fluid_solver/adaptive_quadrature.hpp"
#include "fluid_solver/double_layer.hpp"
#include "fluid_solver/single_layer.hpp"
#include "fluid_solver/surface_quadrature.hpp"
#include "fluid_solver/tree_quadrature.hpp"
#include "geometry/quadrature/dunavant.hpp"

namespace capsim::fluid {

namespace {

/// Builds the quadrature of `slot` for d the first time, updates it for d afterwards.
template <class Q, class... Args>
Q& prepare(std::optional<Q>& slot, const Discretization& d, const Args&... args) {
  if (slot)
    slot->update(d);
  else
    slot.emplace(d, args...);
  return *slot;
}

// kFull: the seed's 12-point rule (Dunavant degree 6) on every element.
class FullRule final : public FarField {
 public:
  void update(const LayerSurfaces& s) override {
    s_.emplace(s);
    prepare(sq_, s.single, regular_);
    if (s.separate) prepare(sq_dl_, s.dl, regular_);
  }
  geo::Points single_layer(const geo::Points& q) override { return apply_single_layer(*sq_, s_->near, s_->X, q); }
  geo::Points single_layer_at(const geo::Points& targets, const NearField& near, const geo::Points& q) override {
    return apply_single_layer(*sq_, near, targets, q);
  }
  geo::Points double_layer(const geo::Points& v) override {
    return apply_double_layer(s_->separate ? *sq_dl_ : *sq_, s_->near_dl, s_->X, v);
  }

 private:
  geo::TriangleRule regular_ = geo::dunavant(6);
  std::optional<LayerSurfaces> s_;
  std::optional<SurfaceQuadrature> sq_, sq_dl_;
};

// What the adaptive rule and the treecode are built from (the reference wall's).
struct AdaptiveSetup {
  PatchLayout patches;  ///< referenced by the quadratures: lives as long as the rule
  double tolerance;
  bool single_far;
  ProxyOptions proxies;
  std::vector<int> target_order;  ///< kTree: Morton order of the reference nodes
};

AdaptiveQuadrature& emplace_or_update(std::optional<AdaptiveQuadrature>& slot, const Discretization& d,
                                      const AdaptiveSetup& a) {
  return prepare(slot, d, a.patches, a.tolerance, a.single_far);
}
TreeQuadrature& emplace_or_update(std::optional<TreeQuadrature>& slot, const Discretization& d,
                                  const AdaptiveSetup& a) {
  return prepare(slot, d, a.patches, a.tolerance, a.proxies, a.target_order, a.single_far);
}
AdaptiveQuadrature& adaptive_part(AdaptiveQuadrature& aq) { return aq; }
AdaptiveQuadrature& adaptive_part(TreeQuadrature& tq) { return tq.adaptive(); }

// kAdaptive (Q = AdaptiveQuadrature) and kTree (Q = TreeQuadrature): the single layer sums Q,
// the double layer the adaptive rule: Q's own levels, or on a separate surface its own
// adaptive quadrature in double precision. λ ≠ 1: the runs of the double layer depend on the
// geometry alone and serve every iteration, so they are computed once per evaluation.
template <class Q>
class AdaptiveRule final : public FarField {
 public:
  explicit AdaptiveRule(AdaptiveSetup setup) : a_(std::move(setup)) {}
  void update(const LayerSurfaces& s) override {
    s_.emplace(s);
    Q& q = emplace_or_update(q_, s.single, a_);
    if (s.double_layer && !s.separate) adaptive_part(q).cache_runs(s.X);
    if (s.separate) prepare(dl_, s.dl, a_.patches, a_.tolerance).cache_runs(s.X);
  }
  geo::Points single_layer(const geo::Points& q) override { return apply_single_layer(*q_, s_->near, s_->X, q); }
  geo::Points single_layer_at(const geo::Points& targets, const NearField& near, const geo::Points& q) override {
    return apply_single_layer_at(adaptive_part(*q_), near, targets, q);
  }
  geo::Points double_layer(const geo::Points& v) override {
    AdaptiveQuadrature& aq = s_->separate ? *dl_ : adaptive_part(*q_);
    return apply_double_layer(aq, s_->near_dl, s_->X, v);
  }

 private:
  AdaptiveSetup a_;
  std::optional<LayerSurfaces> s_;
  std::optional<Q> q_;
  std::optional<AdaptiveQuadrature> dl_;
};

}  // namespace

NearFieldOptions near_field_options(const QuadratureOptions& o) {
  NearFieldOptions nfo;
  nfo.near_ratio = o.near_ratio;
  nfo.max_depth = o.max_subdivision;
  nfo.duffy_radial = o.singular_radial;
  nfo.duffy_angular = o.singular_angular;
  return nfo;
}

std::unique_ptr<FarField> make_far_field(const QuadratureOptions& o, const geo::Mesh& reference) {
  if (o.quadrature == QuadratureMode::kFull) return std::make_unique<FullRule>();
  AdaptiveSetup a{PatchLayout(reference.X, reference.T),
                  o.adaptive_tolerance,
                  o.single_precision_far,
                  ProxyOptions{o.tree_degree, o.tree_theta},
                  {}};
  if (o.quadrature == QuadratureMode::kAdaptive)
    return std::make_unique<AdaptiveRule<AdaptiveQuadrature>>(std::move(a));
  std::vector<Eigen::Vector3d> nodes(reference.num_nodes());
  for (int i = 0; i < reference.num_nodes(); ++i) nodes[i] = reference.X.row(i).transpose();
  a.target_order = morton_order(nodes);
  return std::make_unique<AdaptiveRule<TreeQuadrature>>(std::move(a));
}

}  // namespace capsim::fluid
