# tests of capsim::io (the orchestrator's VTK writer makes the .vtp the reader reads back)
capsim_add_test(test_io_surface_files SOURCES test_surface_files.cpp LIBS capsim::io capsim::orch LABELS unit)
# the writer read back by VTK's own reader (python3-vtk9, installed by scripts/setup.sh --test)
capsim_add_test(test_io_vtk_writer SOURCES test_vtk_writer.cpp LIBS capsim::io nlohmann_json::nlohmann_json LABELS unit)
