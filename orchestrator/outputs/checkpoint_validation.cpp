#include "orchestrator/outputs/checkpoint_validation.hpp"

#include <cmath>
#include <sstream>

namespace capsim::orch {
namespace {

bool all_finite(const double* p, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

/// A grid counter (the index k of the next time k·every) as OutputSchedule::pass leaves it at
/// time t: the first k with k·every beyond t, or one before it (a checkpoint written at a grid
/// point before the counter passed it). A counter far behind would make pass() loop for ever,
/// one far ahead would skip outputs.
[[nodiscard]] Status counter_problem(const char* name, long k, double t, double every, long first) {
  if (every <= 0)
    return k == first || k == 0
               ? Status::success()
               : Status::failure(std::string(name) + " = " + std::to_string(k) + " on a grid that is off");
  const double expected = std::floor(t / every) + 1;
  if (k < 0 || std::abs(static_cast<double>(k) - expected) > 1.0)
    return Status::failure(std::string(name) + " = " + std::to_string(k) + " at t = " + num(t) + " on a grid of " +
                           num(every) + " (expected " + num(expected) + ")");
  return Status::success();
}

[[nodiscard]] Status time_problem(const RunState& s, const CheckpointExpectation& e) {
  if (!std::isfinite(s.t) || s.t < 0) return Status::failure("t = " + num(s.t) + " (a run's time is finite and >= 0)");
  if (s.step < 0) return Status::failure("step = " + std::to_string(s.step) + " < 0");
  if (!(s.dt >= e.dt_min && s.dt <= e.dt_max) || !(s.t + s.dt > s.t))
    return Status::failure("dt = " + num(s.dt) + " outside [" + num(e.dt_min) + ", " + num(e.dt_max) +
                           "] (the scene's step range), or too small to advance t = " + num(s.t));
  return Status::success();
}

[[nodiscard]] Status array_problem(const RunState& s, const CheckpointExpectation& e) {
  if (s.X.rows() != e.nodes)
    return Status::failure("positions of " + std::to_string(s.X.rows()) + " nodes, the scene's mesh has " +
                           std::to_string(e.nodes));
  if (!all_finite(s.X.data(), s.X.size())) return Status::failure("a position is not finite");
  if (s.last_velocity.size() != 0 && s.last_velocity.rows() != e.nodes)
    return Status::failure("a warm start of " + std::to_string(s.last_velocity.rows()) + " nodes");
  if (!all_finite(s.last_velocity.data(), s.last_velocity.size()))
    return Status::failure("a warm-start velocity is not finite");
  if (!all_finite(s.wall_state.data(), static_cast<Eigen::Index>(s.wall_state.size())))
    return Status::failure("a value of the wall state is not finite");
  if (!all_finite(s.motion_axis.data(), 3) || std::abs(s.motion_axis.norm() - 1.0) > 1e-9)
    return Status::failure("the motion axis is not a unit vector");
  return Status::success();
}

/// rows_written, last_row_t against the rows timeseries.csv holds (resume keeps exactly the
/// first rows_written of them).
[[nodiscard]] Status rows_problem(const RunState& s, const CheckpointExpectation& e) {
  const long held = e.row_times ? static_cast<long>(e.row_times->size()) : -1;
  if (s.rows_written < 0) return Status::failure("rows_written = " + std::to_string(s.rows_written) + " < 0");
  if (held >= 0 && s.rows_written > held)
    return Status::failure("counts " + std::to_string(s.rows_written) + " timeseries rows, the CSV holds " +
                           std::to_string(held) + " valid ones");
  if (s.rows_written == 0)
    return s.last_row_t == -1.0 ? Status::success()
                                : Status::failure("last_row_t = " + num(s.last_row_t) + " with no row");
  if (!(s.last_row_t >= 0 && s.last_row_t <= s.t))
    return Status::failure("last_row_t = " + num(s.last_row_t) + " after t");
  if (held >= 0 && (*e.row_times)[s.rows_written - 1] != s.last_row_t)
    return Status::failure("its last row at t = " + num(s.last_row_t) + " is not row " +
                           std::to_string(s.rows_written) +
                           " of the CSV (t = " + num((*e.row_times)[s.rows_written - 1]) + ")");
  return Status::success();
}

[[nodiscard]] Status counts_problem(const RunState& s) {
  for (const long v :
       {s.vtk_written, s.fluid_evaluations, s.wall_evaluations, s.rejected_steps, s.good_steps_since_rejection})
    if (v < 0) return Status::failure("a negative count (" + std::to_string(v) + ")");
  if (s.vtk_written > s.next_vtk)
    return Status::failure("vtk_written = " + std::to_string(s.vtk_written) + " > next_vtk");
  if (!std::isfinite(s.wall_time_s) || s.wall_time_s < 0) return Status::failure("wall_time_s = " + num(s.wall_time_s));
  if (!std::isfinite(s.spectral_radius) || s.spectral_radius < 0)
    return Status::failure("spectral_radius = " + num(s.spectral_radius));
  if (s.spectral_radius_step < -1 || s.spectral_radius_step > s.step)
    return Status::failure("spectral_radius_step = " + std::to_string(s.spectral_radius_step));
  return Status::success();
}

/// The W-methods' Jacobian record: none (step −1), or built at a step and time not after the
/// checkpoint's, at positions of the scene's mesh, for a positive step h_f.
[[nodiscard]] Status jacobian_problem(const RunState& s, const CheckpointExpectation& e) {
  if (s.jacobian_rebuilds < 0 || s.jacobian_refactors < 0) return Status::failure("a negative Jacobian count");
  if (s.jacobian_step == -1) return Status::success();
  if (s.jacobian_step < -1 || s.jacobian_step > s.step)
    return Status::failure("jacobian_step = " + std::to_string(s.jacobian_step));
  if (!(std::isfinite(s.jacobian_t) && s.jacobian_t <= s.t))
    return Status::failure("jacobian_t = " + num(s.jacobian_t));
  if (!(std::isfinite(s.jacobian_h) && s.jacobian_h > 0)) return Status::failure("jacobian_h = " + num(s.jacobian_h));
  if (s.jacobian_X.rows() != e.nodes)
    return Status::failure("Jacobian positions of " + std::to_string(s.jacobian_X.rows()) + " nodes");
  if (!all_finite(s.jacobian_X.data(), s.jacobian_X.size()))
    return Status::failure("a Jacobian position is not finite");
  if (!all_finite(s.jacobian_state.data(), static_cast<Eigen::Index>(s.jacobian_state.size())))
    return Status::failure("a value of the Jacobian's wall state is not finite");
  return Status::success();
}

}  // namespace

size_t checkpoint_size_bound(long nodes) {
  constexpr size_t kArrays = 64, kFixed = size_t(1) << 16;
  return kFixed + kArrays * 3 * sizeof(double) * static_cast<size_t>(std::max(nodes, 0L));
}

Status checkpoint_problem(const RunState& s, const CheckpointExpectation& e, const std::string& file_name) {
  if (file_name != checkpoint_name(s.step))
    return Status::failure("holds step " + std::to_string(s.step) + ", its name says otherwise");
  for (const Status& p : {time_problem(s, e), array_problem(s, e), rows_problem(s, e), counts_problem(s),
                          jacobian_problem(s, e), counter_problem("next_output", s.next_output, s.t, e.every, 0),
                          counter_problem("next_vtk", s.next_vtk, s.t, e.vtk_every, 0),
                          counter_problem("next_checkpoint", s.next_checkpoint, s.t, e.checkpoint_every, 1)})
    if (!p.ok()) return p;
  return Status::success();
}

}  // namespace capsim::orch
