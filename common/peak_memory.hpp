// This process's peak resident memory, which a server reports in Pong.peak_rss_bytes and the
// orchestrator in summary.json (common/: every layer may ask; no sockets).
#pragma once

#include <cstdint>

namespace capsim::common {

/// This process's peak resident memory (VmHWM of /proc/self/status), 0 if unknown.
uint64_t peak_rss_bytes();

}  // namespace capsim::common
