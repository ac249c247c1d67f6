# Kernel sources of capsim::fluid (no I/O, no Protobuf, no ZeroMQ).
set(CAPSIM_FLUID_SOURCES
  bim_solver.cpp
  element_map.cpp
  surface_quadrature.cpp
  near_field.cpp
  adaptive_quadrature.cpp
  single_layer.cpp
  double_layer.cpp
  gmres.cpp
  relaxation.cpp
  kernels/stokeslet_batch.cpp
  kernels/correction_entries.cpp
  quadrature/reference_rule.cpp
  quadrature/singular.cpp
)
