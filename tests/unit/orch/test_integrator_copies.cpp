// Verify that a step copies no stage it does not use: in RKC2 and ROS2 steps from a first stage
// whose wall state is large (of a size nothing else in the step has), the only allocation of
// that size is RKC2's one working copy of the state it hands to its stages. Counted by replacing
// the global operator new in this test binary (std::vector allocates through it; Eigen does not).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "orchestrator/stepping/integrator.hpp"
#include "orchestrator/stepping/stage_system.hpp"
#include "orchestrator/stepping/w_method.hpp"

namespace {
std::atomic<size_t> watched_size{0};
std::atomic<long> watched_allocations{0};
}  // namespace

void* operator new(size_t n) {
  if (n != 0 && n == watched_size.load()) ++watched_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

using namespace capsim;
using namespace capsim::orch;

namespace {
constexpr size_t kStateSize = 4099;  // the first stage's wall state: no other array of the step has this size

Stage first_stage(const geo::Points& X) {
  Stage s;
  s.velocity = -X;
  s.wall.state.assign(kStateSize, 1.0);
  return s;
}
// Returns no wall state (a copy of `state` here would be an allocation of the watched size).
const StageFunction decay = [](double, const geo::Points& X, const std::vector<double>&, const geo::Points&) {
  Stage s;
  s.velocity = -X;
  return s;
};
}  // namespace

TEST(IntegratorCopies, Rkc2StepCopiesNoStage) {
  const geo::Points X = geo::Points::Ones(5, 3);
  const Stage first = first_stage(X);
  watched_size = sizeof(double) * kStateSize;
  watched_allocations = 0;
  const StepResult r = advance(Integrator::kAdaptiveRkc2, decay, 0.0, 0.1, X, first, 5);
  watched_size = 0;
  EXPECT_EQ(watched_allocations.load(), 1);  // the stages' working copy of the state
  EXPECT_TRUE(r.acceptable);
}

TEST(IntegratorCopies, Ros2StepCopiesNoStage) {
  const geo::Points X = geo::Points::Ones(5, 3);
  const Stage first = first_stage(X);
  DenseStageSystem sys(-Eigen::MatrixXd::Identity(15, 15));
  ASSERT_TRUE(sys.factor(kRos2Gamma * 0.1).ok());
  watched_size = sizeof(double) * kStateSize;
  watched_allocations = 0;
  const StepResult r = advance_ros2(decay, sys, 0.0, 0.1, X, first);
  watched_size = 0;
  EXPECT_EQ(watched_allocations.load(), 0);
  EXPECT_TRUE(r.acceptable);
}
