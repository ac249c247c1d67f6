# Kernel sources of capsim::wall (no I/O, no Protobuf, no ZeroMQ).
set(CAPSIM_WALL_SOURCES
  elements/p1_membrane.cpp
  elements/p2_membrane.cpp
  mass_matrix.cpp
  sparse/cholmod_solver.cpp
  membrane_solver.cpp
  elements/mitc3.cpp
  linear_shell.cpp
  benchmarks/linear_benchmarks.cpp
  nonlinear_shell.cpp
  benchmarks/rollup_benchmark.cpp
  benchmarks/load_stepping.cpp
  benchmarks/sze_benchmarks.cpp
  shell_wall_solver.cpp
)
