// Verify that the OutputSchedule, driven by the TimeStepper with a step that divides none of
// the intervals, writes every row, snapshot and checkpoint at k·interval (bitwise, or within eps
// where two grids meet), each once, ends exactly at an off-grid t_end, stops steps at a
// scheduled change, and treats an interval of 0 as off.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "orchestrator/stepping/output_schedule.hpp"
#include "orchestrator/stepping/time_stepper.hpp"

using namespace capsim;
using namespace capsim::orch;

namespace {
Scene scene() {
  Scene s;
  s.time.integrator = Integrator::kEuler;
  s.time.t_end = 1.05;
  s.output.every = 0.1;
  s.output.vtk_every = 0.25;
  s.output.checkpoint_every = 0.3;
  return s;
}
}  // namespace

TEST(OutputSchedule, StepsLandOnEveryGridTimeAndEachOutputIsWrittenOnce) {
  using Grid = OutputSchedule::Grid;
  const Scene s = scene();
  const OutputSchedule schedule(s);
  const StageFunction still = [](double, const geo::Points& X, const std::vector<double>&, const geo::Points&) {
    Stage st;
    st.velocity = geo::Points::Zero(X.rows(), 3);
    return st;
  };
  TimeStepper stepper(s, still);
  RunState st;
  st.X = geo::Points::Zero(1, 3);
  stepper.adopt_phase(0.07, false, st);
  st.dt = stepper.dt_nominal();
  const double t_change = 0.42;  // a scheduled change: steps stop there too
  std::vector<double> rows, snapshots, checkpoints, stops;
  while (true) {
    const std::pair<Grid, std::vector<double>*> outputs[] = {
        {Grid::kRows, &rows}, {Grid::kSnapshots, &snapshots}, {Grid::kCheckpoints, &checkpoints}};
    for (const auto& [g, times] : outputs)
      if (schedule.due(g, st, stepper.eps())) times->push_back(st.t), schedule.pass(g, st, stepper.eps());
    if (schedule.at_end(st, stepper.eps())) break;
    const double next = schedule.next_stop(st, st.t < t_change ? t_change : 1e9);
    ASSERT_TRUE(stepper.step(st, next));
    if (st.t == next) stops.push_back(st.t);
  }
  ASSERT_EQ(rows.size(), 11u);  // 0, 0.1, …, 1.0
  // Exactly on k·0.1, except where a checkpoint time k'·0.3 is within eps of it and came first
  // (3·0.1 = 0.30000000000000004 > 0.3): the row is written there, in the same state.
  for (size_t k = 0; k < rows.size(); ++k) {
    if (k % 3) {
      EXPECT_EQ(rows[k], k * 0.1) << k;
    } else {
      EXPECT_NEAR(rows[k], k * 0.1, stepper.eps()) << k;
    }
  }
  EXPECT_EQ(snapshots, (std::vector<double>{0, 0.25, 0.5, 0.75, 1.0}));
  ASSERT_EQ(checkpoints.size(), 3u);  // k = 1, 2, 3 (RunState starts at next_checkpoint = 1)
  for (size_t k = 0; k < checkpoints.size(); ++k) EXPECT_EQ(checkpoints[k], (k + 1) * 0.3) << k;
  EXPECT_EQ(st.t, 1.05);  // the end, off every grid, reached exactly
  EXPECT_NE(std::find(stops.begin(), stops.end(), t_change), stops.end());
  EXPECT_EQ(st.next_output, 11);
}

TEST(OutputSchedule, AnIntervalOfZeroIsOffAndDueAllowsEps) {
  using Grid = OutputSchedule::Grid;
  Scene s = scene();
  s.output.vtk_every = 0;
  const OutputSchedule schedule(s);
  RunState st;
  st.t = 0.3 - 1e-12;
  st.next_output = 3;
  EXPECT_FALSE(schedule.due(Grid::kRows, st, 0.0));
  EXPECT_TRUE(schedule.due(Grid::kRows, st, 1e-11));
  EXPECT_FALSE(schedule.due(Grid::kSnapshots, st, 1.0));
  st.t = 0.31;  // the next row at 4·0.1, the next checkpoint at 2·0.3, no snapshots
  st.next_output = 4;
  st.next_checkpoint = 2;
  EXPECT_EQ(schedule.next_stop(st, 10.0), 4 * 0.1);
  st.next_output = 7;
  EXPECT_EQ(schedule.next_stop(st, 10.0), 2 * 0.3);
  EXPECT_EQ(schedule.next_stop(st, 0.5), 0.5);  // a scheduled change first
  st.next_output = 11;
  st.next_checkpoint = 4;
  EXPECT_EQ(schedule.next_stop(st, 10.0), 1.05);  // t_end first
}
