#include "graspmap/object/point_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "graspmap/core/error.hpp"
#include "graspmap/object/object_model.hpp"
#include "shapes.hpp"
#include "test_helpers.hpp"

using namespace graspmap::object;

TEST(PointCloud, EstimatedNormalsOutwardOnSphere) {
  const SurfaceSamples s = sampleSurface(makeSphere(0.04, 4), {0.003, 2, 24});
  const auto n = estimateOutwardNormals(s.points, {});
  ASSERT_EQ(n.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_GT(n[i].dot(s.points[i].normalized()), 0.95) << i;
}

TEST(PointCloud, EstimatedNormalsOutwardOnNonConvexTorus) {
  // Orientation propagation must keep the inner side of the ring (facing the centroid) outward.
  const double R = 0.05;
  const SurfaceSamples s = sampleSurface(graspmap::test::makeTorus(R, 0.015), {0.002, 3, 24});
  const auto n = estimateOutwardNormals(s.points, {});
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < s.size(); ++i) wrong += n[i].dot(graspmap::test::torusNormal(s.points[i], R)) < 0.8 ? 1 : 0;
  EXPECT_EQ(wrong, 0u);
}

TEST(PointCloud, ModelFromCloudWithoutNormals) {
  const SurfaceSamples s = sampleSurface(makeBox({0.06, 0.06, 0.06}), {0.003, 2, 24});
  PointCloud cloud;
  cloud.points = s.points;
  const ObjectModel m = buildObjectModel(cloud, "cloud", {});
  EXPECT_EQ(m.kind, ObjectKind::PointCloud);
  EXPECT_FALSE(m.watertight);
  EXPECT_FALSE(m.volume.has_value());
  EXPECT_EIGEN_NEAR(m.center_of_mass, Eigen::Vector3d::Zero(), 0.002);
  EXPECT_NEAR(m.surface_area, 6 * 0.06 * 0.06, 0.25 * 6 * 0.06 * 0.06);
  std::size_t outward = 0;
  for (std::size_t i = 0; i < m.samples.size(); ++i) outward += m.samples.normals[i].dot(m.samples.points[i]) > 0 ? 1 : 0;
  EXPECT_EQ(outward, m.samples.size());
}

TEST(PointCloud, RejectsBadClouds) {
  PointCloud empty;
  EXPECT_THROW_MSG(validateCloud(empty, "e.pcd"), graspmap::InputError, "e.pcd: empty point cloud");
  PointCloud nan;
  nan.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, std::nan("")}};
  EXPECT_THROW_MSG(validateCloud(nan, "n.pcd"), graspmap::InputError, "point 3 has a non-finite");
  PointCloud zero;
  zero.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  zero.normals = {{1, 0, 0}, {1, 0, 0}, {0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW_MSG(validateCloud(zero, "z.pcd"), graspmap::InputError, "normal 2 is zero");
}
