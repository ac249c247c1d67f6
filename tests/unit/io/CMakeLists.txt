# tests of capsim::io (the orchestrator's VTK writer makes the .vtp the reader reads back)
capsim_add_test(test_io_surface_files SOURCES test_surface_files.cpp LIBS capsim::io capsim::orch LABELS unit)
