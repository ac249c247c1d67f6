# Service (request → kernels/stubs → reply, no sockets) and the thin server executable.
add_library(capsim_wall_service ${CMAKE_CURRENT_SOURCE_DIR}/service.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stub_springs.cpp)
target_link_libraries(capsim_wall_service PUBLIC capsim::wall capsim::wire)
add_executable(capsim-shell ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/benchmark_cli.cpp)
target_link_libraries(capsim-shell PRIVATE capsim_wall_service capsim::wall_verification capsim::server_cli nlohmann_json::nlohmann_json)
