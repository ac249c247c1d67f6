// Shared by test_mitc3_sze_published.cpp and test_mitc3_sze_slow.cpp: the check of a computed
// Sze, Liu & Lo 2004 load path against the published one at every tabulated point.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"

namespace capsim::wall {

// Every path quantity at every tabulated load fraction is below the published value (plain
// MITC3 converges from below) by less than `tolerance` (relative); returns the number of
// tabulated points compared.
inline int expect_below_published_path(const BenchmarkResult& r, double tolerance) {
  int compared = 0;
  for (const PathPoint& pt : r.path) {
    if (pt.reference.empty()) continue;
    EXPECT_EQ(pt.reference.size(), pt.values.size());
    if (pt.reference.size() != pt.values.size()) continue;
    for (size_t q = 0; q < pt.values.size(); ++q) {
      const double dev = pt.values[q] / pt.reference[q] - 1.0;
      std::printf("  N = %d lambda %.2f %s: %.4f, Sze %.3f, %+.2f %%\n", r.n, pt.load_fraction, r.path_names[q].c_str(),
                  pt.values[q], pt.reference[q], 100 * dev);
      EXPECT_LT(dev, 0.0) << r.path_names[q] << " at " << pt.load_fraction;
      EXPECT_GT(dev, -tolerance) << r.path_names[q] << " at " << pt.load_fraction;
    }
    ++compared;
  }
  return compared;
}

}  // namespace capsim::wall
