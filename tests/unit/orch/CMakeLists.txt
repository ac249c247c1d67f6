capsim_add_test(test_orch_scene SOURCES test_scene.cpp LIBS capsim::orch LABELS unit)
capsim_add_test(test_orch_checkpoint SOURCES test_checkpoint.cpp LIBS capsim::orch LABELS unit)
capsim_add_test(test_orch_integrator SOURCES test_integrator.cpp LIBS capsim::orch LABELS unit convergence)
capsim_add_test(test_orch_run SOURCES test_run.cpp LIBS capsim::orch LABELS unit)
