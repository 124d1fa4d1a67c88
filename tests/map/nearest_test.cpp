#include "graspmap/map/nearest.hpp"

#include <gtest/gtest.h>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "test_helpers.hpp"

using namespace graspmap::map;

namespace {
void expectSame(const GridDims& d, const std::vector<char>& valid) {
  const NearestTable fast = nearestValidEdt(d, valid);
  const NearestTable brute = nearestValidBrute(d, valid);
  ASSERT_EQ(fast.distance2.size(), d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    ASSERT_EQ(fast.distance2[i], brute.distance2[i]) << "voxel " << i;
    if (brute.nearest[i] < 0) {
      EXPECT_EQ(fast.nearest[i], -1);
      continue;
    }
    // Ties may pick another voxel: it must be valid and at the same distance.
    const auto n = static_cast<std::size_t>(fast.nearest[i]);
    ASSERT_TRUE(valid[n]);
    const auto a = d.ijk(i), b = d.ijk(n);
    const std::int64_t dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    EXPECT_EQ(dx * dx + dy * dy + dz * dz, fast.distance2[i]);
  }
}
}  // namespace

TEST(Nearest, RandomGridsMatchBruteForce) {
  graspmap::SplitMix64 rng(3);
  for (double density : {0.001, 0.02, 0.3, 0.9}) {
    const GridDims d{17, 11, 13};
    std::vector<char> valid(d.size());
    for (auto& v : valid) v = rng.uniform() < density ? 1 : 0;
    expectSame(d, valid);
  }
}

TEST(Nearest, TheDistanceTransformEqualsBruteForceOnStructuredGrids) {
  const GridDims d{24, 20, 16};
  // A spherical shell of valid voxels (what maps look like), a single voxel, a plane, a line.
  std::vector<char> shell(d.size()), single(d.size()), plane(d.size()), line(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto a = d.ijk(i);
    const double r = std::sqrt((a[0] - 12.0) * (a[0] - 12.0) + (a[1] - 10.0) * (a[1] - 10.0) + (a[2] - 8.0) * (a[2] - 8.0));
    shell[i] = r > 4.0 && r < 6.0;
    single[i] = (a[0] == 3 && a[1] == 19 && a[2] == 0);
    plane[i] = a[2] == 5;
    line[i] = a[0] == 0 && a[1] == 0;
  }
  for (const auto* v : {&shell, &single, &plane, &line}) expectSame(d, *v);
  // Closed form for the single voxel: distance^2 = (i-3)^2 + (j-19)^2 + k^2.
  const NearestTable t = nearestValidEdt(d, single);
  const auto far = d.index(23, 0, 15);
  EXPECT_EQ(t.distance2[far], 20 * 20 + 19 * 19 + 15 * 15);
}

TEST(Nearest, EmptyAndFullGrids) {
  const GridDims d{5, 4, 3};
  const NearestTable none = nearestValidEdt(d, std::vector<char>(d.size(), 0));
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(none.nearest[i], -1);
    EXPECT_EQ(none.distance2[i], -1);
  }
  const NearestTable all = nearestValidEdt(d, std::vector<char>(d.size(), 1));
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(all.nearest[i], static_cast<std::int64_t>(i));
  EXPECT_THROW_MSG((void)nearestValidEdt({0, 1, 1}, {}), graspmap::InputError, "dimensions must be positive");
  EXPECT_THROW_MSG((void)nearestValidEdt(d, std::vector<char>(3)), graspmap::InputError, "does not match");
}
