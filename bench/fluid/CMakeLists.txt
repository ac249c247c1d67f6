# Fluid kernel benchmarks (numbers in docs/performance.md, section "Fluid kernel").
add_executable(capsim_bench_fluid bench_fluid.cpp)
target_link_libraries(capsim_bench_fluid PRIVATE capsim::fluid benchmark::benchmark)
target_include_directories(capsim_bench_fluid PRIVATE ${PROJECT_SOURCE_DIR})
add_executable(capsim_tree_crossover tree_crossover.cpp)
target_link_libraries(capsim_tree_crossover PRIVATE capsim::fluid)
target_include_directories(capsim_tree_crossover PRIVATE ${PROJECT_SOURCE_DIR})
