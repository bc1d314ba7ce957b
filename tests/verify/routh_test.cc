// Routh-Hurwitz against polynomials with known roots, and the linear limit's polynomial.

#include "chaintune/verify/routh.h"

#include <gtest/gtest.h>

namespace chaintune::verify {
namespace {

TEST(RouthHurwitz, StablePolynomialsWithKnownRoots) {
  // (s+1)(s+2)(s+3)
  RouthResult r = routh_hurwitz({1, 6, 11, 6});
  EXPECT_TRUE(r.hurwitz);
  EXPECT_NEAR(r.max_real_root, -1.0, 1e-9);
  // (s+1)^4
  r = routh_hurwitz({1, 4, 6, 4, 1});
  EXPECT_TRUE(r.hurwitz);
  EXPECT_NEAR(r.max_real_root, -1.0, 1e-3);  // a quadruple root: eigenvalues spread as eps^(1/4)
  EXPECT_EQ(r.first_column.size(), 5u);
}

TEST(RouthHurwitz, UnstableAndMarginalPolynomials) {
  // (s+1)(s^2+1): roots -1, +-i; the Routh array has a zero row.
  RouthResult r = routh_hurwitz({1, 1, 1, 1});
  EXPECT_FALSE(r.hurwitz);
  EXPECT_NEAR(r.max_real_root, 0.0, 1e-9);
  // (s-1)(s+2)
  r = routh_hurwitz({1, 1, -2});
  EXPECT_FALSE(r.hurwitz);
  EXPECT_NEAR(r.max_real_root, 1.0, 1e-12);
  // (s^2+s+1)(s^2-0.5s+2): a pair at 0.25 +- i 1.39
  r = routh_hurwitz({1, 0.5, 2.5, 1.5, 2});
  EXPECT_FALSE(r.hurwitz);
  EXPECT_NEAR(r.max_real_root, 0.25, 1e-9);
}

TEST(LinearLimit, PolynomialOfTheChainAndTheL3GreaterThanL1Rule) {
  EXPECT_EQ(linear_limit_polynomial({1, 2, 3}), (std::vector<double>{1, 3, 6, 6}));
  EXPECT_EQ(linear_limit_polynomial({2, 5}), (std::vector<double>{1, 5, 10}));
  // n = 3: s^3 + l3 s^2 + l2 l3 s + l1 l2 l3 is Hurwitz iff l3 * l2 l3 > l1 l2 l3, i.e. l3 > l1.
  EXPECT_FALSE(routh_hurwitz(linear_limit_polynomial({1, 1, 1})).hurwitz);
  EXPECT_FALSE(routh_hurwitz(linear_limit_polynomial({2, 1, 1.5})).hurwitz);
  EXPECT_TRUE(routh_hurwitz(linear_limit_polynomial({1, 1, 1.01})).hurwitz);
}

}  // namespace
}  // namespace chaintune::verify
