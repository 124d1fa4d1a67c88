#include "graspmap/core/geometry.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"

using namespace graspmap;

TEST(Geometry, LeastAlignedAxisIsTheSmallestComponentLowestIndexOnTies) {
  EXPECT_EQ(leastAlignedAxis({0.9, 0.1, 0.4}), 1);
  EXPECT_EQ(leastAlignedAxis({-0.2, 0.5, -0.1}), 2);
  EXPECT_EQ(leastAlignedAxis({1, 0, 0}), 1);     // |y| = |z| = 0: the lower index
  EXPECT_EQ(leastAlignedAxis({0, 0, -1}), 0);    // |x| = |y| = 0
  EXPECT_EQ(leastAlignedAxis({0.3, -0.3, 0.3}), 0);
}

TEST(Geometry, TheTwoCrossOrdersGiveOppositeUnitPerpendiculars) {
  // v = -x: a = y; v x a = -z, a x v = +z.
  EXPECT_TRUE(graspmap::test::eigenNear(leastAlignedPerpendicular(-Eigen::Vector3d::UnitX(), CrossOrder::VectorThenAxis),
                                        Eigen::Vector3d(0, 0, -1), 0));
  EXPECT_TRUE(graspmap::test::eigenNear(leastAlignedPerpendicular(-Eigen::Vector3d::UnitX(), CrossOrder::AxisThenVector),
                                        Eigen::Vector3d(0, 0, 1), 0));
  // Up = +z: a = x, a x up = -y (the fixture's direction on the gravity axis).
  EXPECT_TRUE(graspmap::test::eigenNear(leastAlignedPerpendicular(Eigen::Vector3d::UnitZ(), CrossOrder::AxisThenVector),
                                        Eigen::Vector3d(0, -1, 0), 0));
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(0.3, -0.8, 0.52), Eigen::Vector3d(-2, 0.1, 7), Eigen::Vector3d(1, 1, 1)}) {
    const Eigen::Vector3d p = leastAlignedPerpendicular(v, CrossOrder::VectorThenAxis);
    const Eigen::Vector3d q = leastAlignedPerpendicular(v, CrossOrder::AxisThenVector);
    EXPECT_NEAR(p.norm(), 1.0, 1e-15);
    EXPECT_NEAR(p.dot(v), 0.0, 1e-15);
    EXPECT_TRUE(graspmap::test::eigenNear(p, -q, 0));
  }
}

TEST(Geometry, BoxCornersFollowEigensCornerNumbering) {
  const Eigen::Vector3d lo(-1, -2, -3), hi(4, 5, 6);
  const Eigen::AlignedBox3d box(lo, hi);
  const auto corners = boxCorners(lo, hi);
  for (int c = 0; c < 8; ++c) {
    EXPECT_TRUE(graspmap::test::eigenNear(corners[static_cast<std::size_t>(c)],
                                          box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)), 0))
        << "corner " << c;
  }
  EXPECT_TRUE(graspmap::test::eigenNear(corners[0], lo, 0));
  EXPECT_TRUE(graspmap::test::eigenNear(corners[7], hi, 0));
}
