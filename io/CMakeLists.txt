# Mesh and VTK file I/O (closed triangle surfaces: OFF, OBJ, STL, VTP). Depends on geometry/ only;
# the orchestrator and analysis/ link it, the solvers never do.
add_library(capsim_io surface_files.cpp off_obj.cpp stl.cpp vtp_reader.cpp vtk_writer.cpp)
target_include_directories(capsim_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim_io PUBLIC capsim::geometry)
add_library(capsim::io ALIAS capsim_io)
