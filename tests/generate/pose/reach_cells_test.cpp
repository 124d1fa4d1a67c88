// The reach stage's tables (lib/generate/pose/reach_cells.cpp) against brute force.
#include <gtest/gtest.h>

#include "graspmap/core/random.hpp"
#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

namespace {

/// The classification by looking at every voxel of the box: the voxels floor(p / resolution) of
/// its points, each asked of the workspace itself.
pose::OccupancyBoxes::Box classifyByEveryVoxel(const hand::FingertipWorkspace& ws, const Eigen::Vector3d& lo,
                                               const Eigen::Vector3d& hi) {
  const double res = ws.resolution();
  long a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = static_cast<long>(std::floor(lo[k] / res));
    b[k] = static_cast<long>(std::floor(hi[k] / res));
  }
  long total = 0, occupied = 0;
  for (long z = a[2]; z <= b[2]; ++z)
    for (long y = a[1]; y <= b[1]; ++y)
      for (long x = a[0]; x <= b[0]; ++x) {
        ++total;
        occupied += ws.contains(res * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5)) ? 1 : 0;
      }
  if (occupied == 0) return pose::OccupancyBoxes::Box::Empty;
  return occupied == total ? pose::OccupancyBoxes::Box::Full : pose::OccupancyBoxes::Box::Partial;
}

}  // namespace

// The summed-volume table says of random boxes (inside, across and outside the workspace's grid,
// from a voxel to a few centimetres) what counting every voxel says.
TEST(PoseReachCells, OccupancyBoxesClassifyAsCountingEveryVoxel) {
  const pose::EvaluatorTables& t = test::stageTables();
  SplitMix64 rng(7);
  int counts[3] = {0, 0, 0};
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const auto& ws = t.workspaces[f];
    const pose::OccupancyBoxes boxes(ws);
    const Eigen::Vector3d lo = ws.boundsMin(), size = ws.boundsMax() - ws.boundsMin();
    for (int i = 0; i < 3000; ++i) {
      Eigen::Vector3d c, e;
      for (int k = 0; k < 3; ++k) {
        c[k] = lo[k] - 0.1 * size[k] + 1.2 * size[k] * rng.uniform();
        e[k] = ws.resolution() * (0.1 + 6.0 * rng.uniform() * rng.uniform());
      }
      const auto got = boxes.classify(c - e, c + e);
      EXPECT_EQ(got, classifyByEveryVoxel(ws, c - e, c + e)) << "finger " << f << " box " << i;
      ++counts[static_cast<int>(got)];
    }
  }
  EXPECT_GT(counts[0], 100);  // every answer is asked for
  EXPECT_GT(counts[1], 100);
  EXPECT_GT(counts[2], 100);
}

// A voxel that prepareVoxel refuses reaches nothing at any orientation (every sample tested).
TEST(PoseReachCells, RefusedVoxelsReachNothingAtAnyOrientation) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  std::size_t refused = 0, accepted = 0;
  for (std::size_t k = 0; k < t.near_voxels.size(); k += 2) {
    if (pose::prepareVoxel(t, *sc, t.near_voxels[k])) {
      ++accepted;
      continue;
    }
    ++refused;
    for (std::size_t oi = 0; oi < t.orientations.size(); ++oi) {
      pose::PoseState P = pose::beginPose(t, *sc, oi, nullptr, "test");
      EXPECT_FALSE(pose::reachStage(t, *sc, P, true)) << "voxel " << t.near_voxels[k] << " orientation " << oi;
    }
  }
  EXPECT_GT(refused, 10u);
  EXPECT_GT(accepted, 10u);
}
