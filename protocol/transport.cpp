// The pieces of the transport that server and client share: the opaque Context, the copy-free
// frame and the heap policy.
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "protocol/zmq_transport.hpp"

namespace capsim::protocol {

Context::Context() : impl_(std::make_unique<Impl>()) {}
Context::~Context() = default;

zmq::message_t to_frame(const Envelope& envelope) {
  zmq::message_t frame(envelope.ByteSizeLong());
  // ByteSizeLong() above cached the sizes, as SerializeAsString() does before the same call.
  envelope.SerializeWithCachedSizesToArray(static_cast<uint8_t*>(frame.data()));
  return frame;
}

void keep_heap_between_messages() {
#if defined(__GLIBC__)
  // Why (docs/performance.md, "the cost of the split"): with glibc's default 128 KiB trim
  // threshold, freeing the arrays of one evaluation (2562 nodes: 61 KB per array, 123 KB per
  // request frame) hands the top of the heap back to the kernel, and the next request faults
  // every page in again: ~90-120 minor faults per exchange at 2562 nodes, 2.6-4.3 ms of
  // encoding + decoding on the virtualised build machine against 0.05 ms without them.
  // Keep up to 64 MiB free at the top of the heap and serve blocks below 32 MiB (glibc's own
  // dynamic maximum) from it; peak memory is unchanged within 1.5 MB (s = 5).
  static const bool done = [] {
    if (std::getenv("MALLOC_TRIM_THRESHOLD_") || std::getenv("MALLOC_MMAP_THRESHOLD_")) return false;
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    return true;
  }();
  (void)done;
#endif
}

}  // namespace capsim::protocol
