capsim_add_test(test_services SOURCES test_services.cpp LIBS capsim_fluid_service capsim_wall_service LABELS unit)
capsim_add_test(test_hostile_requests SOURCES test_hostile_requests.cpp LIBS capsim_fluid_service capsim_wall_service LABELS unit)
# no-asan (docs/testing.md): every case solves the boundary integral and the wall several times;
# under the sanitizers its first case alone ran past 300 s.
capsim_add_test(test_parameter_round_trip SOURCES test_parameter_round_trip.cpp
  LIBS capsim::orch capsim_fluid_service capsim_wall_service LABELS unit no-asan)
