// VTK XML PolyData with appended raw data, and the .pvd collection (vtk_writer.hpp).
#include "io/vtk_writer.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <sstream>

namespace capsim::io {
namespace {

static_assert(std::endian::native == std::endian::little, "the .vtp files say byte_order=\"LittleEndian\"");

/// Appends array blocks (UInt64 byte count, then the bytes) and hands out their offsets.
class AppendedData {
 public:
  template <class T>
  uint64_t add(const T* values, size_t count) {
    const uint64_t offset = bytes_.size();
    const uint64_t size = count * sizeof(T);
    append(&size, sizeof size);
    append(values, size);
    return offset;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void append(const void* p, size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

std::string array_tag(const char* type, const std::string& name, int components, uint64_t offset) {
  std::ostringstream o;
  o << "<DataArray type=\"" << type << "\"";
  if (!name.empty()) o << " Name=\"" << name << "\"";
  if (components > 1) o << " NumberOfComponents=\"" << components << "\"";
  o << " format=\"appended\" offset=\"" << offset << "\"/>\n";
  return o.str();
}

}  // namespace

std::string vtp_bytes(double t, const geo::Points& X, const geo::Triangles& T,
                      const std::vector<VtpPointArray>& point_data) {
  const long n = X.rows(), ne = T.rows();
  std::vector<int32_t> connectivity(static_cast<size_t>(3 * ne)), offsets(static_cast<size_t>(ne));
  for (long e = 0; e < ne; ++e) {
    for (int k = 0; k < 3; ++k) connectivity[static_cast<size_t>(3 * e + k)] = T(e, k);
    offsets[static_cast<size_t>(e)] = static_cast<int32_t>(3 * (e + 1));
  }
  AppendedData data;
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\">\n<PolyData>\n";
  o << "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">" << t
    << "</DataArray></FieldData>\n";
  o << "<Piece NumberOfPoints=\"" << n << "\" NumberOfPolys=\"" << ne << "\">\n<Points>\n";
  o << array_tag("Float64", "", 3, data.add(X.data(), static_cast<size_t>(3 * n))) << "</Points>\n<Polys>\n";
  o << array_tag("Int32", "connectivity", 1, data.add(connectivity.data(), connectivity.size()));
  o << array_tag("Int32", "offsets", 1, data.add(offsets.data(), offsets.size())) << "</Polys>\n<PointData>\n";
  for (const auto& a : point_data)
    o << array_tag("Float64", a.name, a.components, data.add(a.values, static_cast<size_t>(a.components * n)));
  o << "</PointData>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  std::string out = o.str();
  out += data.bytes();
  out += "\n</AppendedData>\n</VTKFile>\n";
  return out;
}

std::string pvd_text(const std::vector<std::pair<double, std::string>>& datasets) {
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, file] : datasets)
    o << "  <DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << file << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  return o.str();
}

}  // namespace capsim::io
