// How a fuzz input of the server targets becomes a sequence of request frames, so that one
// input can hold a setup and then evaluates against that session: each frame is a 4-byte
// little-endian length followed by that many bytes; a length running past the end takes the
// rest of the input. join_frames writes the same format (the seed corpus).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::fuzz {

inline constexpr size_t kMaxFrames = 8;  ///< frames read from one input, the rest ignored

inline std::vector<std::string_view> split_frames(const uint8_t* data, size_t size) {
  std::vector<std::string_view> frames;
  size_t at = 0;
  while (at + 4 <= size && frames.size() < kMaxFrames) {
    const size_t n =
        size_t{data[at]} | size_t{data[at + 1]} << 8 | size_t{data[at + 2]} << 16 | size_t{data[at + 3]} << 24;
    at += 4;
    const size_t len = n < size - at ? n : size - at;
    frames.emplace_back(reinterpret_cast<const char*>(data + at), len);
    at += len;
  }
  return frames;
}

inline std::string join_frames(const std::vector<std::string>& frames) {
  std::string out;
  for (const auto& f : frames) {
    const auto n = static_cast<uint32_t>(f.size());
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((n >> (8 * b)) & 0xff));
    out += f;
  }
  return out;
}

}  // namespace capsim::fuzz
