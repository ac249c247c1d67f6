add_library(capsim_orch
  scene.cpp
  capsule_shape.cpp
  process.cpp
  remote_side.cpp
  observables.cpp
  atomic_file.cpp
  checkpoint.cpp
  outputs.cpp
  integrator.cpp
  time_stepper.cpp
  volume_constraint.cpp
  output_schedule.cpp
  run_summary.cpp
  run_folder.cpp
  parameter_changes.cpp
  run.cpp
  post_scripts.cpp
)
target_include_directories(capsim_orch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim_orch PUBLIC capsim::geometry capsim::io capsim::analysis capsim::transport tomlplusplus::tomlplusplus spdlog::spdlog)
add_library(capsim::orch ALIAS capsim_orch)
# capsim sweep / plot run the Python scripts of post/ from the source tree when not installed
set_source_files_properties(post_scripts.cpp PROPERTIES COMPILE_DEFINITIONS "CAPSIM_SOURCE_POST_DIR=\"${PROJECT_SOURCE_DIR}/post\"")

add_executable(capsim main.cpp)
target_link_libraries(capsim PRIVATE capsim::orch capsim::analysis CLI11::CLI11)
