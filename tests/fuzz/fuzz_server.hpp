// Shared body of the two server fuzz targets: every frame of the input goes through
// protocol::answer_frame_views (the function Server::serve calls for each received message:
// parse, version and framing checks, Ping/Shutdown, then the service) and the reply is checked
// against the protocol's promises (capsim.proto): it serialises and parses back, carries the
// current version and a body, echoes the ids of a parsed request, is never Error{INTERNAL}
// (an untyped failure), and carries no non-finite number (docs/errors.md, "Hostile requests"). A broken promise
// aborts with the frame number and the reason, which libFuzzer reports as a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/transport.hpp"

namespace capsim::fuzz {

/// Feed the frames of `data` (fuzz_frames.hpp) to `handler` as the server loop does; stops
/// after an answered Shutdown. Returns 0 (libFuzzer's "keep going").
int fuzz_server(const uint8_t* data, size_t size, const protocol::Handler& handler, const std::string& name,
                const std::vector<std::string>& capabilities);

/// The first non-finite double anywhere in `message` (all fields, nested), or "" if none.
std::string find_non_finite(const google::protobuf::Message& message);

}  // namespace capsim::fuzz
