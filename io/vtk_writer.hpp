// VTK XML writers for capsim's snapshots (docs/outputs.md, "VTK"): a PolyData file of one piece
// of triangles whose arrays are binary, appended raw (little-endian Float64 values and Int32
// triangles, UInt64 block headers: each array's byte count, then its bytes), so that values go
// out exactly and without number formatting, in 0.59x the bytes of the former 12-digit ASCII
// (a default-scene snapshot at s = 3 with all five fields: 142117 -> 83272); and the ParaView collection
// (.pvd) that lists the snapshots with their times. read_vtp (surface_files.hpp) reads both the
// appended files and ASCII ones; Debian's python3-vtk9 reads them back in tests/python.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "geometry/mesh.hpp"

namespace capsim::io {

/// One point-data array: `components` doubles per point, point-major (a row-major #points×c
/// matrix, e.g. geo::Points, or a vector for c = 1). `values` must outlive the call.
struct VtpPointArray {
  std::string name;
  int components = 1;
  const double* values = nullptr;
};

/// The bytes of a .vtp file: the TimeValue `t` (ASCII field data, 17 digits), points X
/// (#points×3), triangles T (#triangles×3, 0-based) and the point arrays, in this order.
std::string vtp_bytes(double t, const geo::Points& X, const geo::Triangles& T,
                      const std::vector<VtpPointArray>& point_data);

/// The text of a .pvd collection: one DataSet (timestep = time to 17 digits, file = the path
/// relative to the .pvd) per entry, in the order given.
std::string pvd_text(const std::vector<std::pair<double, std::string>>& datasets);

}  // namespace capsim::io
