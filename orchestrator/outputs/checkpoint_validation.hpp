// What a checkpoint must satisfy before a resume trusts it (docs/errors.md, "Checkpoints"): its
// checksum only proves that the file is whole, not that a person did not write it. Every field is
// held to the scene and the run folder as strictly as a scene value, so that no state it carries
// makes the loop spin without progress (dt = 0, a counter far behind t) or removes rows
// (rows_written < 0); and the file is read only when it is a regular file no larger than the
// scene's mesh allows (a FIFO or a link to /dev/zero is skipped, not read).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "orchestrator/outputs/checkpoint.hpp"
#include "orchestrator/outputs/status.hpp"

namespace capsim::orch {

/// The scene and run folder a checkpoint is read for.
struct CheckpointExpectation {
  long nodes = 0;                                         ///< the scene's mesh (rows of X and of the warm start)
  double every = 0, vtk_every = 0, checkpoint_every = 0;  ///< the output grids (0: off)
  double dt_min = 0, dt_max = 0;                          ///< the range a stored step size may take
  const std::vector<double>* row_times = nullptr;         ///< t of each valid row of timeseries.csv
};

/// The largest checkpoint a mesh of `nodes` nodes can have: every array of the state a
/// generous multiple of 3·nodes doubles (positions, wall state, warm start, integrator state).
size_t checkpoint_size_bound(long nodes);

/// Why the decoded state `s` of the file named `file_name` cannot be resumed, or success when
/// every field is consistent with `e`.
[[nodiscard]] Status checkpoint_problem(const RunState& s, const CheckpointExpectation& e,
                                        const std::string& file_name);

}  // namespace capsim::orch
