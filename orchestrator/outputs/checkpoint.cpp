#include "orchestrator/outputs/checkpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "orchestrator/outputs/atomic_file.hpp"
#include "orchestrator/outputs/checkpoint_validation.hpp"

namespace capsim::orch {
namespace {

constexpr char kMagic[8] = {'C', 'A', 'P', 'S', 'I', 'M', 'C', 'K'};

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_doubles(const double* p, size_t n) {
    put<uint64_t>(n);
    bytes.append(reinterpret_cast<const char*>(p), n * sizeof(double));
  }
  std::string bytes;
};

class Reader {
 public:
  explicit Reader(const std::string& b) : b_(b) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::vector<double> get_doubles() {
    const uint64_t n = get<uint64_t>();
    if (n > (b_.size() - pos_) / sizeof(double))
      throw std::runtime_error("truncated (array of " + std::to_string(n) + " doubles)");
    std::vector<double> v(n);
    // An empty vector's data() may be null, and memcpy from or to null is undefined even for 0
    // bytes (UBSan, a checkpoint with an empty array).
    if (n > 0) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
    return v;
  }
  size_t pos() const { return pos_; }

 private:
  void need(size_t n) {
    if (pos_ + n > b_.size()) throw std::runtime_error("truncated");
  }
  const std::string& b_;
  size_t pos_ = 0;
};

geo::Points to_points(const std::vector<double>& v) {
  if (v.size() % 3) throw std::runtime_error("position array length not a multiple of 3");
  geo::Points X(static_cast<Eigen::Index>(v.size() / 3), 3);
  std::copy(v.begin(), v.end(), X.data());
  return X;
}

}  // namespace

uint64_t fnv1a64(const void* data, size_t size, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string encode_checkpoint(const RunState& s, uint64_t scene_hash) {
  Writer w;
  w.bytes.append(kMagic, 8);
  w.put(kCheckpointFormat);
  w.put(scene_hash);
  w.put(s.t);
  w.put<int64_t>(s.step);
  w.put(s.dt);
  w.put_doubles(s.X.data(), static_cast<size_t>(s.X.size()));
  w.put_doubles(s.wall_state.data(), s.wall_state.size());
  w.put_doubles(s.last_velocity.data(), static_cast<size_t>(s.last_velocity.size()));
  for (long v : {s.rows_written, s.next_output, s.next_vtk, s.next_checkpoint, s.vtk_written, s.fluid_evaluations,
                 s.wall_evaluations, s.rejected_steps, s.good_steps_since_rejection})
    w.put<int64_t>(v);
  w.put(s.wall_time_s);
  w.put(s.last_row_t);
  w.put(s.spectral_radius);
  w.put<int64_t>(s.spectral_radius_step);
  for (int k = 0; k < 3; ++k) w.put(s.motion_axis(k));
  w.put<int64_t>(s.jacobian_step);
  w.put(s.jacobian_t);
  w.put(s.jacobian_h);
  w.put_doubles(s.jacobian_X.data(), static_cast<size_t>(s.jacobian_X.size()));
  w.put_doubles(s.jacobian_state.data(), s.jacobian_state.size());
  w.put<int64_t>(s.jacobian_rebuilds);
  w.put<int64_t>(s.jacobian_refactors);
  const uint64_t sum = fnv1a64(w.bytes.data(), w.bytes.size());
  w.put(sum);
  return w.bytes;
}

RunState decode_checkpoint(const std::string& bytes, const SceneIdentity& scene) {
  if (bytes.size() < 8 + 4 + 8 + 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw std::runtime_error("not a capsim checkpoint (bad magic or truncated)");
  if (bytes.size() < 16) throw std::runtime_error("truncated");
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a64(bytes.data(), bytes.size() - 8) != stored)
    throw std::runtime_error("checksum mismatch (corrupt or truncated)");
  Reader r(bytes);
  for (int i = 0; i < 8; ++i) (void)r.get<char>();
  const auto format = r.get<uint32_t>();
  if (format == 4)
    throw std::runtime_error(
        "format version 4, written before the tracked motion axis (format 5): its run cannot resume to the same rows; "
        "rerun it");
  if (format != kCheckpointFormat && format != 5)
    throw std::runtime_error("format version " + std::to_string(format) + " (expected " +
                             std::to_string(kCheckpointFormat) + ")");
  if (!scene.matches(r.get<uint64_t>())) throw std::runtime_error("written for a different scene");
  RunState s;
  s.t = r.get<double>();
  s.step = static_cast<long>(r.get<int64_t>());
  s.dt = r.get<double>();
  s.X = to_points(r.get_doubles());
  s.wall_state = r.get_doubles();
  const auto v = r.get_doubles();
  if (!v.empty()) s.last_velocity = to_points(v);
  for (long* p : {&s.rows_written, &s.next_output, &s.next_vtk, &s.next_checkpoint, &s.vtk_written,
                  &s.fluid_evaluations, &s.wall_evaluations, &s.rejected_steps, &s.good_steps_since_rejection})
    *p = static_cast<long>(r.get<int64_t>());
  s.wall_time_s = r.get<double>();
  s.last_row_t = r.get<double>();
  s.spectral_radius = r.get<double>();
  s.spectral_radius_step = static_cast<long>(r.get<int64_t>());
  for (int k = 0; k < 3; ++k) s.motion_axis(k) = r.get<double>();
  if (format >= 6) {
    s.jacobian_step = static_cast<long>(r.get<int64_t>());
    s.jacobian_t = r.get<double>();
    s.jacobian_h = r.get<double>();
    const auto jx = r.get_doubles();
    if (!jx.empty()) s.jacobian_X = to_points(jx);
    s.jacobian_state = r.get_doubles();
    s.jacobian_rebuilds = static_cast<long>(r.get<int64_t>());
    s.jacobian_refactors = static_cast<long>(r.get<int64_t>());
  }
  if (r.pos() + 8 != bytes.size()) throw std::runtime_error("unexpected trailing bytes");
  return s;
}

std::string checkpoint_name(long step) {
  char name[64];
  std::snprintf(name, sizeof(name), "step_%010ld.ckpt", step);
  return name;
}

std::string write_checkpoint(const std::string& dir, const RunState& s, uint64_t scene_hash, int keep) {
  namespace fs = std::filesystem;
  create_folders(dir);
  const std::string path = (fs::path(dir) / checkpoint_name(s.step)).string();
  write_file_atomic(path, encode_checkpoint(s, scene_hash));
  std::vector<fs::path> all;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".ckpt") all.push_back(it->path());
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i + keep < all.size(); ++i) fs::remove(all[i], ec);
  return path;
}

std::optional<RunState> latest_checkpoint(const std::string& dir, const SceneIdentity& scene,
                                          std::vector<std::string>* skipped, long max_rows,
                                          const CheckpointExpectation* expect) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir, ec))) return std::nullopt;
  std::vector<fs::path> all;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".ckpt") all.push_back(it->path());
  std::sort(all.rbegin(), all.rend());
  const size_t max_bytes = expect ? checkpoint_size_bound(expect->nodes) : size_t(1) << 30;
  for (const auto& p : all) {
    try {
      RunState s = decode_checkpoint(read_file(p.string(), max_bytes), scene);  // regular files only
      const Status problem = expect ? checkpoint_problem(s, *expect, p.filename().string()) : Status::success();
      if (!problem.ok()) throw std::runtime_error(problem.message());
      if (max_rows < 0 || s.rows_written <= max_rows) return s;
      if (skipped)
        skipped->push_back(p.string() + ": counts " + std::to_string(s.rows_written) +
                           " timeseries rows, the CSV holds " + std::to_string(max_rows) +
                           " (falling back to an older checkpoint)");
    } catch (const std::exception& e) {
      if (skipped) skipped->push_back(p.string() + ": " + e.what());
    }
  }
  return std::nullopt;
}

}  // namespace capsim::orch
