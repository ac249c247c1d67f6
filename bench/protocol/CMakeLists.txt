# Cost of the process split: serialisation and ZeroMQ transport of one coupled evaluation
# (numbers in docs/performance.md, section "Server processes: peak memory and the cost of the split").
add_executable(capsim_bench_transport bench_transport.cpp)
target_link_libraries(capsim_bench_transport PRIVATE capsim::transport cppzmq benchmark::benchmark)
target_include_directories(capsim_bench_transport PRIVATE ${PROJECT_SOURCE_DIR})
