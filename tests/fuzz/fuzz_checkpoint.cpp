// libFuzzer target: checkpoint bytes → decode_checkpoint, then checkpoint_problem against a fixed
// scene (12 nodes, rows every 0.1, a checkpoint every 1.0). The checksum is recomputed over the
// input, as the audit forged it, so that the fuzzer reaches every field rather than the checksum
// test alone; the scene hash is the one the input carries. Every refusal must be a
// std::runtime_error (anything else escapes and libFuzzer reports it), and a state that passes
// the validation must hold what it claims: finite, of the scene's mesh, and re-encode to the
// very bytes it came from (an input of the current format), or (format 5, still read) re-encode to
// a current checkpoint that decodes and re-encodes to itself.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "orchestrator/outputs/checkpoint.hpp"
#include "orchestrator/outputs/checkpoint_validation.hpp"

namespace {
void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_checkpoint: a validated checkpoint %s\n", what);
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace capsim::orch;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.size() < 28) return 0;
  const uint64_t sum = fnv1a64(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  uint64_t hash = 0;
  std::memcpy(&hash, bytes.data() + 12, 8);
  static const std::vector<double> times = [] {
    std::vector<double> t;
    for (int k = 0; k <= 40; ++k) t.push_back(0.1 * k);
    return t;
  }();
  CheckpointExpectation e;
  e.nodes = 12, e.every = 0.1, e.checkpoint_every = 1.0, e.dt_min = 1e-9, e.dt_max = 10, e.row_times = &times;
  RunState s;
  try {
    s = decode_checkpoint(bytes, hash);
  } catch (const std::runtime_error&) {
    return 0;
  }
  if (!checkpoint_problem(s, e, checkpoint_name(s.step)).ok()) return 0;
  require(s.X.rows() == 12 && s.X.allFinite(), "has positions of another mesh or not finite");
  require(std::isfinite(s.t) && s.t >= 0 && s.dt > 0 && s.t + s.dt > s.t, "cannot advance");
  require(s.rows_written >= 0 && s.rows_written <= static_cast<long>(times.size()), "counts rows the CSV lacks");
  uint32_t format = 0;
  std::memcpy(&format, bytes.data() + 8, 4);
  const std::string again = encode_checkpoint(s, hash);
  if (format == kCheckpointFormat)
    require(again == bytes, "does not re-encode to its bytes");
  else
    require(encode_checkpoint(decode_checkpoint(again, hash), hash) == again,
            "of an older format does not re-encode to a stable current one");
  return 0;
}
