// Verify that `capsim-shell benchmark NAME [--n N] [--thickness T] --json` runs the
// real executable and prints one JSON object with name, n, thickness, value, reference,
// normalized, dofs and seconds (and a path for the nonlinear rollup), and that an unknown
// benchmark is refused with a nonzero exit status.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct CliRun {
  std::string out;
  int status = -1;
};

CliRun run(const std::string& args) {
  const char* bin = std::getenv("CAPSIM_BIN_DIR");
  const std::string cmd = std::string(bin ? bin : "bin") + "/capsim-shell " + args + " 2>/dev/null";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  r.status = pclose(p);
  return r;
}

TEST(BenchmarkCli, PrintsOneJsonObjectWithTheContractFields) {
  const CliRun r = run("benchmark clamped-plate --n 8 --thickness 0.001 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line";
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("name"), "clamped-plate");
  EXPECT_EQ(j.at("n"), 8);
  EXPECT_EQ(j.at("thickness"), 0.001);
  for (const char* key : {"value", "reference", "normalized", "seconds"}) EXPECT_TRUE(j.at(key).is_number()) << key;
  EXPECT_GT(j.at("dofs").get<int>(), 0);
  // normalized is value/reference, as the contract says
  EXPECT_NEAR(j.at("normalized").get<double>(), j.at("value").get<double>() / j.at("reference").get<double>(), 1e-12);
}

TEST(BenchmarkCli, RollupPrintsItsLoadPath) {
  const CliRun r = run("benchmark rollup --n 8 --steps 4 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& path = j.at("path");
  ASSERT_TRUE(path.is_array());
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.back().at("load_fraction"), 1.0);
  EXPECT_FALSE(path.back().at("values").empty());
}

TEST(BenchmarkCli, RejectsAnUnknownBenchmark) {
  const CliRun r = run("benchmark no-such-problem --json");
  EXPECT_NE(r.status, 0);
}

}  // namespace
