// Verify that the Dunavant triangle rules integrate every monomial up to their degree exactly
// and not beyond, and that the Gauss–Legendre rules on [0, 1] are exact to degree 2n − 1.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "geometry/quadrature/dunavant.hpp"
#include "geometry/quadrature/gauss_legendre.hpp"

namespace capsim::geo {
namespace {

double factorial(int n) { return std::tgamma(n + 1.0); }

// ∫ ξ^a η^b dξ dη over the reference triangle (area 1/2) = a! b!/(a + b + 2)!: what a rule in the
// reference measure (triangle_rule.hpp, Σ w = 1/2) returns.
double triangle_integral(int a, int b) { return factorial(a) * factorial(b) / factorial(a + b + 2); }

double apply(const TriangleRule& r, int a, int b) {
  double s = 0;
  for (int k = 0; k < r.size(); ++k) s += r.w[k] * std::pow(r.xi[k], a) * std::pow(r.eta[k], b);
  return s;
}

TEST(Dunavant, PointCountsWeightsAndDomain) {
  const int degrees[] = {1, 2, 4, 5, 6}, points[] = {1, 3, 6, 7, 12};
  for (int i = 0; i < 5; ++i) {
    const TriangleRule& r = dunavant(degrees[i]);
    EXPECT_EQ(r.degree, degrees[i]);
    ASSERT_EQ(r.size(), points[i]);
    ASSERT_EQ(r.xi.size(), r.w.size());
    ASSERT_EQ(r.eta.size(), r.w.size());
    double sum = 0;
    for (int k = 0; k < r.size(); ++k) {
      EXPECT_GT(r.w[k], 0.0);
      EXPECT_GT(r.xi[k], 0.0);
      EXPECT_GT(r.eta[k], 0.0);
      EXPECT_LT(r.xi[k] + r.eta[k], 1.0);
      sum += r.w[k];
    }
    EXPECT_NEAR(sum, 0.5, 1e-14);  // the reference triangle's area
  }
}

TEST(Dunavant, ExactUpToDegreeAndNotBeyond) {
  for (const int d : {1, 2, 4, 5, 6}) {
    const TriangleRule& r = dunavant(d);
    for (int n = 0; n <= d; ++n)
      for (int a = 0; a <= n; ++a)
        EXPECT_NEAR(apply(r, a, n - a), triangle_integral(a, n - a), 1e-13)
            << "degree " << d << ", ξ^" << a << " η^" << n - a;
    double worst = 0;
    for (int a = 0; a <= d + 1; ++a)
      worst = std::max(worst, std::abs(apply(r, a, d + 1 - a) - triangle_integral(a, d + 1 - a)));
    EXPECT_GT(worst, 1e-6) << "degree " << d << " rule is exact at degree " << d + 1;
  }
}

TEST(Dunavant, RejectsUnavailableDegree) {
  EXPECT_THROW(dunavant(3), std::invalid_argument);
  EXPECT_THROW(dunavant(7), std::invalid_argument);
}

TEST(GaussLegendre, ExactToDegreeTwoNMinusOne) {
  for (int n = 1; n <= 12; ++n) {
    const LineRule r = gauss_legendre(n);
    ASSERT_EQ(r.size(), n);
    for (int k = 0; k < n; ++k) {
      EXPECT_GT(r.x[k], 0.0);
      EXPECT_LT(r.x[k], 1.0);
      EXPECT_GT(r.w[k], 0.0);
      if (k > 0) {
        EXPECT_GT(r.x[k], r.x[k - 1]);
      }
      EXPECT_NEAR(r.x[k] + r.x[n - 1 - k], 1.0, 1e-15);  // symmetric about 1/2
      EXPECT_NEAR(r.w[k], r.w[n - 1 - k], 1e-15);
    }
    // Monomials x^p, and t^p with t = 2x − 1 centred (exact mean (1 + (−1)^p)/(2(p + 1))):
    // the latter shows the degree-2n failure well above round-off (Gauss error for t^(2n) is
    // 2^(2n) (n!)^4 / ((2n + 1) ((2n)!)^2) ≈ 1e-7 at n = 12, x^(2n)'s is 2^(−2n) of that).
    auto moment = [&](int p, bool centred) {
      double s = 0;
      for (int k = 0; k < n; ++k) s += r.w[k] * std::pow(centred ? 2 * r.x[k] - 1 : r.x[k], p);
      return s;
    };
    auto centred_mean = [](int p) { return p % 2 ? 0.0 : 1.0 / (p + 1); };
    for (int p = 0; p <= 2 * n - 1; ++p) {
      EXPECT_NEAR(moment(p, false), 1.0 / (p + 1), 1e-14) << "n = " << n << ", x^" << p;
      EXPECT_NEAR(moment(p, true), centred_mean(p), 1e-14) << "n = " << n << ", t^" << p;
    }
    EXPECT_GT(std::abs(moment(2 * n, true) - centred_mean(2 * n)), 1e-9) << "n = " << n;
  }
}

TEST(GaussLegendre, RejectsNonPositiveN) { EXPECT_THROW(gauss_legendre(0), std::invalid_argument); }

}  // namespace
}  // namespace capsim::geo
