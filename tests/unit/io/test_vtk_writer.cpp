// Verify the VTK writer (io/vtk_writer.hpp) against an independent reader: VTK's own
// vtkXMLPolyDataReader (Debian's python3-vtk9, through tests/python/vtp_to_json.py) reads back
// the TimeValue, every point, every triangle and every point array of a file with appended raw
// data bit for bit (values with 17 digits, -0 and a denormal included), and capsim's own reader
// (read_vtp) gives back the same points and triangles exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "geometry/icosphere.hpp"
#include "io/surface_files.hpp"
#include "io/vtk_writer.hpp"

namespace capsim::io {
namespace {

std::string run_reader(const std::string& vtp) {
  const char* src = std::getenv("CAPSIM_SOURCE_DIR");
  const std::string cmd = "/usr/bin/python3 " + std::string(src ? src : ".") + "/tests/python/vtp_to_json.py " + vtp;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return "";
  std::string out;
  char buf[65536];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int rc = ::pclose(p);
  EXPECT_EQ(rc, 0) << cmd;
  return out;
}

TEST(VtkWriter, VtkReadsBackEveryValueExactly) {
  const geo::Mesh m = geo::make_sphere(geo::BaseSolid::kIcosahedron, 2);
  const long n = m.num_nodes();
  geo::Points v = 0.37 * m.X;
  v(0, 0) = -0.0;
  v(1, 1) = std::numeric_limits<double>::denorm_min();
  Eigen::VectorXd s(n);
  for (long i = 0; i < n; ++i) s(i) = std::sqrt(2.0 + i) / 3.0;
  const double t = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  const std::string path =
      (std::filesystem::temp_directory_path() / ("capsim-vtk-" + std::to_string(::getpid()) + ".vtp")).string();
  std::ofstream(path, std::ios::binary) << vtp_bytes(t, m.X, m.T,
                                                     {{"velocity", 3, v.data()}, {"tension", 1, s.data()}});

  const nlohmann::json j = nlohmann::json::parse(run_reader(path));
  EXPECT_EQ(j.at("time").get<double>(), t);
  ASSERT_EQ(j.at("points").size(), static_cast<size_t>(n));
  ASSERT_EQ(j.at("triangles").size(), static_cast<size_t>(m.T.rows()));
  const auto& pd = j.at("point_data");
  ASSERT_EQ(pd.size(), 2u);
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(j["points"][i][k].get<double>(), m.X(i, k)) << i << "," << k;
      EXPECT_EQ(pd["velocity"][i][k].get<double>(), v(i, k)) << i << "," << k;
    }
  EXPECT_TRUE(std::signbit(pd["velocity"][0][0].get<double>()));
  for (long i = 0; i < n; ++i) EXPECT_EQ(pd["tension"][i][0].get<double>(), s(i)) << i;
  for (long e = 0; e < m.T.rows(); ++e)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(j["triangles"][e][k].get<int>(), m.T(e, k)) << e;

  const SurfaceFile f = read_vtp(path);
  EXPECT_EQ(f.X, m.X);
  EXPECT_EQ(f.T, m.T);
  EXPECT_EQ(f.time, t);
  std::filesystem::remove(path);
}

TEST(VtkWriter, PvdListsTheSnapshotsWithExactTimes) {
  const std::string pvd = pvd_text({{0.0, "vtk/step_00000000.vtp"}, {0.1 + 0.2, "vtk/step_00000001.vtp"}});
  EXPECT_NE(pvd.find("<DataSet timestep=\"0\" part=\"0\" file=\"vtk/step_00000000.vtp\"/>"), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("<DataSet timestep=\"0.30000000000000004\" part=\"0\" file=\"vtk/step_00000001.vtp\"/>"),
            std::string::npos)
      << pvd;
}

}  // namespace
}  // namespace capsim::io
