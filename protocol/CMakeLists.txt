# Wire format (capsim.proto → C++), array/mesh conversions, request validation, and the
# ZeroMQ transport (ROUTER server loop, DEALER lazy-pirate client, CURVE keys and ZAP).
protobuf_generate_cpp(CAPSIM_PROTO_SRCS CAPSIM_PROTO_HDRS capsim.proto)
add_library(capsim_protocol
  ${CAPSIM_PROTO_SRCS}
  envelope.cpp
  convert.cpp
  request_limits.cpp
  transport.cpp
  endpoint.cpp
  curve.cpp
)

# Command line and main loop shared by the two server executables.
add_library(capsim_server_cli server_cli.cpp)
target_link_libraries(capsim_server_cli PUBLIC capsim::protocol CLI11::CLI11 spdlog::spdlog)
add_library(capsim::server_cli ALIAS capsim_server_cli)
# Generated headers land in the build tree as capsim.pb.h; include them as "capsim.pb.h".
target_include_directories(capsim_protocol PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(capsim_protocol PUBLIC capsim::geometry protobuf::libprotobuf cppzmq Threads::Threads)
add_library(capsim::protocol ALIAS capsim_protocol)
