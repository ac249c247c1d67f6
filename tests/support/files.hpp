// Scratch folders and whole-file reads for the tests: one way to do each, shared by every test
// that writes a run folder, a mesh file or a key.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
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

/// The whole file as bytes ("" when it cannot be opened).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace capsim::test
