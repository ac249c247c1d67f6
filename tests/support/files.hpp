// Scratch folders and whole-file reads for the tests: one way to do each, shared by every test
// that writes a run folder, a mesh file or a key.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace capsim::test {

/// A path under the system's temporary directory, named for `name` and this process (parallel
/// CTest runs do not share it), with nothing there: whatever an earlier run left is removed.
/// For a folder that the code under test must create itself (a run's --out).
inline std::string fresh_path(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("capsim-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}

/// fresh_path(name), created as an empty folder.
inline std::string fresh_dir(const std::string& name) {
  const std::string d = fresh_path(name);
  std::filesystem::create_directories(d);
  return d;
}

/// `rel` under the source tree, from CAPSIM_SOURCE_DIR (CTest sets it). Throws
/// std::runtime_error when it is unset, so that a bare run of a test binary fails that test
/// instead of building a string from a null pointer.
inline std::string source_path(const std::string& rel) {
  const char* src = std::getenv("CAPSIM_SOURCE_DIR");
  if (src == nullptr) throw std::runtime_error("CAPSIM_SOURCE_DIR is not set (ctest sets it)");
  return std::string(src) + "/" + rel;
}

/// The whole file as bytes ("" when it cannot be opened).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace capsim::test
