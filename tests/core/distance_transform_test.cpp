#include "graspmap/core/distance_transform.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

// A 2-D grid (nz = 1, as the reach bounds use it) with random sites: every cell's squared distance
// and nearest site equal a brute force over the sites (ties: any site at the same distance).
TEST(DistanceTransform, TwoDimensionalGridEqualsBruteForce) {
  SplitMix64 rng(3);
  const int nx = 37, ny = 23;
  std::vector<char> site(static_cast<std::size_t>(nx * ny), 0);
  for (int k = 0; k < 20; ++k) site[rng.next() % site.size()] = 1;
  const DistanceTransform t = exactDistanceTransform(nx, ny, 1, site);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      std::int64_t best = std::numeric_limits<std::int64_t>::max();
      for (int v = 0; v < ny; ++v)
        for (int u = 0; u < nx; ++u)
          if (site[static_cast<std::size_t>(v * nx + u)])
            best = std::min<std::int64_t>(best, (i - u) * (i - u) + (j - v) * (j - v));
      const auto c = static_cast<std::size_t>(j * nx + i);
      ASSERT_EQ(t.distance2[c], best) << i << "," << j;
      const auto s = t.nearest[c];
      const std::int64_t du = i - s % nx, dv = j - s / nx;
      ASSERT_EQ(du * du + dv * dv, best);
    }
}

// Without sites every cell is -1; bad dimensions and a mask of the wrong size are refused.
TEST(DistanceTransform, NoSitesAndBadInput) {
  const DistanceTransform t = exactDistanceTransform(4, 3, 2, std::vector<char>(24, 0));
  for (std::size_t k = 0; k < 24; ++k) {
    EXPECT_EQ(t.distance2[k], -1);
    EXPECT_EQ(t.nearest[k], -1);
  }
  EXPECT_THROW_MSG((void)exactDistanceTransform(0, 3, 2, {}), InputError,
                   "distance transform: grid dimensions must be positive");
  EXPECT_THROW_MSG((void)exactDistanceTransform(4, 3, 2, std::vector<char>(23, 0)), InputError,
                   "distance transform: the site mask does not match the grid");
}
