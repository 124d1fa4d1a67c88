#include "graspmap/map/orientations.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using namespace graspmap::map;

TEST(Orientations, SuperFibonacciGivesTheSameUnitQuaternionsWithWNonNegative) {
  const auto a = superFibonacci(500), b = superFibonacci(500);
  ASSERT_EQ(a.size(), 500u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].norm(), 1.0, 1e-15);
    EXPECT_GE(a[i].w(), 0.0);
    EXPECT_EQ(a[i].coeffs(), b[i].coeffs());
  }
}

TEST(Orientations, UniformOnSO3) {
  // Haar-uniform rotations: the rotation angle theta has density (1 - cos theta) / pi on [0, pi],
  // so E[cos theta] = (1/pi) int cos (1 - cos) = -1/2; and the rotated z axis is uniform on S^2 (mean 0).
  const auto q = superFibonacci(4000);
  double mean_cos = 0.0;
  Eigen::Vector3d mean_z = Eigen::Vector3d::Zero();
  for (const auto& r : q) {
    mean_cos += std::cos(2.0 * std::acos(std::min(1.0, std::abs(r.w()))));
    mean_z += r * Eigen::Vector3d::UnitZ();
  }
  mean_cos /= static_cast<double>(q.size());
  mean_z /= static_cast<double>(q.size());
  EXPECT_NEAR(mean_cos, -0.5, 0.01);
  EXPECT_LT(mean_z.norm(), 0.01);
}

TEST(Orientations, TheSpacingSearchCoversRotationsWithinTheAskedAngle) {
  const int n = orientationsForSpacing(20.0 * std::numbers::pi / 180.0);
  EXPECT_LE(maxNearestNeighbourAngle(superFibonacci(n)), 20.0 * std::numbers::pi / 180.0);
  // Volume argument: balls of radius 10 deg cannot pack more than 1 / fraction of SO(3); the set
  // covers within ~20 deg with a few hundred orientations.
  EXPECT_GT(n, 100);
  EXPECT_LT(n, 2000);
  EXPECT_THROW_MSG((void)orientationsForSpacing(0.01), graspmap::InputError, "must be >= 5 degrees");
  EXPECT_THROW_MSG((void)superFibonacci(0), graspmap::InputError, "orientations = 0");
}
