// ZeroMQ endpoint strings: validation and the loopback-only default for servers (DESIGN §5:
// "Servers bind to loopback or ipc by default; binding any other address is an explicit choice").
#pragma once

#include <string>

namespace capsim::protocol {

/// True for ipc://…, inproc://…, and tcp:// on 127.0.0.0/8, localhost or [::1].
bool is_local_endpoint(const std::string& endpoint);
/// Throws std::invalid_argument unless `endpoint` is tcp://HOST:PORT (PORT may be * for
/// bind), ipc://PATH or inproc://NAME.
void validate_endpoint(const std::string& endpoint);
/// A fresh private ipc endpoint under $XDG_RUNTIME_DIR or /tmp, unique to this process.
std::string private_ipc_endpoint(const std::string& tag);

}  // namespace capsim::protocol
