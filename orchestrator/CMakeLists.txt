add_library(capsim_orch
  scene.cpp
  process.cpp
  remote_side.cpp
  observables.cpp
  atomic_file.cpp
  checkpoint.cpp
  outputs.cpp
  integrator.cpp
  run_folder.cpp
  run.cpp
)
target_include_directories(capsim_orch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim_orch PUBLIC capsim::geometry capsim::analysis capsim::protocol tomlplusplus::tomlplusplus spdlog::spdlog)
add_library(capsim::orch ALIAS capsim_orch)

add_executable(capsim main.cpp)
target_link_libraries(capsim PRIVATE capsim::orch capsim::analysis CLI11::CLI11)
