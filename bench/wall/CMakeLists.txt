# Benchmarks of capsim::wall (needs `add_subdirectory(wall)` in bench/CMakeLists.txt).
add_executable(bench_membrane bench_membrane.cpp)
target_link_libraries(bench_membrane PRIVATE capsim::wall benchmark::benchmark)
target_include_directories(bench_membrane PRIVATE ${PROJECT_SOURCE_DIR})
add_executable(bench_shell_wall bench_shell_wall.cpp)
target_link_libraries(bench_shell_wall PRIVATE capsim::wall benchmark::benchmark)
target_include_directories(bench_shell_wall PRIVATE ${PROJECT_SOURCE_DIR})
