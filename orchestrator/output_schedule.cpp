#include "orchestrator/output_schedule.hpp"

#include <algorithm>

namespace capsim::orch {

using Grid = OutputSchedule::Grid;

OutputSchedule::OutputSchedule(const Scene& scene)
    : every_(scene.output.every),
      vtk_every_(scene.output.vtk_every),
      checkpoint_every_(scene.output.checkpoint_every),
      t_end_(scene.time.t_end) {}

double OutputSchedule::interval(Grid g) const {
  return g == Grid::kRows ? every_ : g == Grid::kSnapshots ? vtk_every_ : checkpoint_every_;
}

long RunState::*OutputSchedule::counter(Grid g) {
  return g == Grid::kRows        ? &RunState::next_output
         : g == Grid::kSnapshots ? &RunState::next_vtk
                                 : &RunState::next_checkpoint;
}

bool OutputSchedule::due(Grid g, const RunState& st, double eps) const {
  const double every = interval(g);
  return every > 0 && st.*counter(g) * every <= st.t + eps;
}

void OutputSchedule::pass(Grid g, RunState& st, double eps) const {
  while (due(g, st, eps)) ++(st.*counter(g));
}

bool OutputSchedule::at_end(const RunState& st, double eps) const { return st.t >= t_end_ - eps; }

double OutputSchedule::next_stop(const RunState& st, double t_change) const {
  double t = std::min(t_end_, t_change);
  for (const Grid g : {Grid::kRows, Grid::kSnapshots, Grid::kCheckpoints})
    if (interval(g) > 0) t = std::min(t, st.*counter(g) * interval(g));
  return t;
}

}  // namespace capsim::orch
