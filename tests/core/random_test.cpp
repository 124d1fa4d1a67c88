#include "graspmap/core/random.hpp"

#include <gtest/gtest.h>

TEST(SplitMix64, SeedZeroGivesTheReferenceSequence) {
  // Reference values of splitmix64 seeded with 0 (Vigna's reference implementation).
  graspmap::SplitMix64 r(0);
  EXPECT_EQ(r.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(r.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(r.next(), 0x06C45D188009454Full);
}

TEST(SplitMix64, UniformHasTheMeanAndVarianceOfU01) {
  graspmap::SplitMix64 r(7);
  double s = 0.0, s2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    s += u;
    s2 += u * u;
  }
  EXPECT_NEAR(s / n, 0.5, 0.005);
  EXPECT_NEAR(s2 / n - (s / n) * (s / n), 1.0 / 12.0, 0.002);
}
