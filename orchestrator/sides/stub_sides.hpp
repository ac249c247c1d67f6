// In-process stubs behind the side interfaces, for tests and quick checks: a fluid that
// ignores the capsule (v = v∞(x)) and a wall that exerts no load. Like the servers, they never
// hand back NaN or Inf: such an output is SideError{kNumerical} (a server's NUMERICAL_FAILURE).
#pragma once

#include <cmath>

#include "orchestrator/sides/sides.hpp"

namespace capsim::orch {

/// Throws SideError{kNumerical} naming `side` and `what` if any of the n values at `v` is NaN/Inf.
inline void require_finite_output(const double* v, Eigen::Index n, const std::string& side, const std::string& what) {
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw SideError(FailureKind::kNumerical, side + ": non-finite " + what + " at index " + std::to_string(i));
}

class FreeFlowFluid : public FluidSide {
 public:
  void setup(const FluidSetupData& data) override {
    if (data.walls) throw SideError(FailureKind::kBadArgument, describe() + " has no rigid walls");
    flow_ = data.flow;
  }
  FluidOutput evaluate(double, const geo::Points& X, const geo::Points&, const geo::Points&) override {
    FluidOutput o;
    o.velocity = flow_.velocity(X);
    require_finite_output(o.velocity.data(), o.velocity.size(), describe(), "velocity");
    return o;
  }
  std::string describe() const override { return "in-process free-flow stub"; }

 private:
  physics::BackgroundFlow flow_;
};

class ZeroLoadWall : public WallSide {
 public:
  void setup(const WallSetupData&) override {}
  WallOutput evaluate(double, const geo::Points& X, const std::vector<double>& state) override {
    WallOutput o;
    o.load = geo::Points::Zero(X.rows(), 3);
    o.state = state;
    require_finite_output(o.state.data(), static_cast<Eigen::Index>(o.state.size()), describe(), "state");
    return o;
  }
  std::string describe() const override { return "in-process zero-load stub"; }
};

}  // namespace capsim::orch
