// VTK XML PolyData reader (surface_files.hpp), for the files capsim writes (orchestrator/
// outputs.cpp write_vtk_snapshot): one <Piece NumberOfPoints NumberOfPolys>, <Points> with one
// ASCII DataArray of three components, <Polys> with ASCII "connectivity" and "offsets" arrays
// of triangles (offsets 3, 6, 9, …), an optional "TimeValue" field. Binary and appended data are
// refused; point data are ignored.
#include <algorithm>
#include <string>

#include "io/surface_files.hpp"
#include "io/text_scanner.hpp"

namespace capsim::io {
namespace {

class VtpText {
 public:
  VtpText(std::string text, std::string path) : s_(std::move(text)), path_(std::move(path)) {}
  [[noreturn]] void fail(size_t at, const std::string& why) const {
    throw MeshFileError(path_ + ":" + std::to_string(line_at(at)) + ": " + why);
  }
  long line_at(size_t at) const { return 1 + std::count(s_.begin(), s_.begin() + static_cast<long>(std::min(at, s_.size())), '\n'); }
  /// The integer attribute `name="…"` of the first tag that has it.
  long attribute(const std::string& name) const {
    const size_t p = s_.find(" " + name + "=\"");
    if (p == std::string::npos) fail(s_.size(), "no " + name + " attribute (not a VTK PolyData file as capsim writes it)");
    try {
      return std::stol(s_.substr(p + name.size() + 3));
    } catch (const std::exception&) {
      fail(p, name + " is not an integer");
    }
  }
  /// A scanner over the ASCII content of the first <DataArray> at or after `from` whose opening tag
  /// contains `mark` (empty: any), stopping at </DataArray>.
  TextScanner data_array(size_t from, const std::string& mark, const std::string& what) const {
    size_t p = s_.find("<DataArray", from);
    while (p != std::string::npos && !mark.empty() && s_.substr(p, s_.find('>', p) - p).find(mark) == std::string::npos)
      p = s_.find("<DataArray", p + 1);
    if (p == std::string::npos) fail(s_.size(), "no " + what + " DataArray");
    const size_t b = s_.find('>', p), e = s_.find("</DataArray>", p);
    if (b == std::string::npos || e == std::string::npos || e < b) fail(p, "the " + what + " DataArray is not closed");
    const std::string tag = s_.substr(p, b - p);
    if (tag.find("format=\"ascii\"") == std::string::npos)
      fail(p, "the " + what + " DataArray is not format=\"ascii\" (binary and appended VTK data are not read)");
    return TextScanner(std::string_view(s_).substr(b + 1, e - b - 1), path_, '\0', line_at(b));
  }
  size_t find(const std::string& what) const {
    const size_t p = s_.find(what);
    if (p == std::string::npos) fail(s_.size(), "no " + what + " (not a VTK PolyData file as capsim writes it)");
    return p;
  }
  const std::string& text() const { return s_; }

 private:
  std::string s_, path_;
};

void read_vtp_points(const VtpText& v, long n, SurfaceFile& f) {
  TextScanner px = v.data_array(v.find("<Points>"), "", "Points");
  f.X.resize(n, 3);
  for (long i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) f.X(i, k) = px.number("coordinate " + std::to_string(k) + " of point " + std::to_string(i));
    f.vertex_line.push_back(px.line());
  }
  std::string_view extra;
  if (px.next(extra)) px.fail("more Points than NumberOfPoints = " + std::to_string(n));
}

void read_vtp_polys(const VtpText& v, long n, long ne, SurfaceFile& f) {
  const size_t polys = v.find("<Polys>");
  TextScanner off = v.data_array(polys, "Name=\"offsets\"", "offsets");
  for (long e = 0; e < ne; ++e)
    if (const long o = off.integer("the offset of polygon " + std::to_string(e)); o != 3 * (e + 1))
      off.fail("polygon " + std::to_string(e) + " ends at offset " + std::to_string(o) + ", not " + std::to_string(3 * (e + 1)) +
               ": capsim reads triangles only");
  TextScanner con = v.data_array(polys, "Name=\"connectivity\"", "connectivity");
  f.T.resize(ne, 3);
  for (long e = 0; e < ne; ++e) {
    for (int k = 0; k < 3; ++k) {
      const long i = con.integer("vertex " + std::to_string(k) + " of triangle " + std::to_string(e));
      if (i < 0 || i >= n) con.fail("point index " + std::to_string(i) + " is outside the " + std::to_string(n) + " points (0 to " + std::to_string(n - 1) + ")");
      f.T(e, k) = static_cast<int>(i);
    }
    f.triangle_line.push_back(con.line());
  }
}

}  // namespace

SurfaceFile read_vtp(const std::string& path) {
  const VtpText v(read_text_file(path), path);
  if (v.text().find("type=\"PolyData\"") == std::string::npos) v.fail(0, "not a VTK PolyData file (no type=\"PolyData\")");
  if (v.text().find("<AppendedData") != std::string::npos) v.fail(v.find("<AppendedData"), "appended VTK data are not read (write the file as ASCII)");
  const long n = v.attribute("NumberOfPoints"), ne = v.attribute("NumberOfPolys");
  if (n <= 0 || ne <= 0) v.fail(v.find("<Piece"), "a piece of " + std::to_string(n) + " points and " + std::to_string(ne) + " polygons");
  SurfaceFile f;
  f.path = path;
  if (v.text().find("Name=\"TimeValue\"") != std::string::npos)
    f.time = v.data_array(0, "Name=\"TimeValue\"", "TimeValue").number("the TimeValue");
  read_vtp_points(v, n, f);
  read_vtp_polys(v, n, ne, f);
  return f;
}

}  // namespace capsim::io
