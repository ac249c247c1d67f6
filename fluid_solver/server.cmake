# Service (request → kernels → reply, no sockets) and the thin server executable.
add_library(capsim_fluid_service ${CMAKE_CURRENT_SOURCE_DIR}/service.cpp)
target_link_libraries(capsim_fluid_service PUBLIC capsim::fluid capsim::wire)
add_executable(capsim-fluid ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(capsim-fluid PRIVATE capsim_fluid_service capsim::server_cli)
