// The set-up stage's tables against brute force (lib/generate/pose/setup.cpp, reach_cells.cpp).
#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/core/geometry.hpp"
#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// The near voxels are exactly the grid's voxels whose centre lies within the reach of the
// object's box, ascending.
TEST(PoseSetup, NearVoxelsAreEveryVoxelWithinReach) {
  const pose::EvaluatorTables& t = test::stageTables();
  std::vector<std::size_t> expected;
  for (std::size_t v = 0; v < t.empty_map.dims.size(); ++v)
    if (t.object->bbox.exteriorDistance(t.empty_map.voxelCenter(v)) <= t.reach) expected.push_back(v);
  EXPECT_EQ(t.near_voxels, expected);
  EXPECT_GT(expected.size(), 100u);
  EXPECT_LT(expected.size(), t.empty_map.dims.size());
}

// The reach bounds every workspace corner plus the fingertip; each finger's shell holds each of
// its workspace voxels whole; each orientation's workspace box holds the rotated voxel centres.
TEST(PoseSetup, ReachShellsAndBoxesHoldEveryWorkspaceVoxel) {
  const pose::EvaluatorTables& t = test::stageTables();
  ASSERT_EQ(t.finger_count, 3u);
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const auto& ws = t.workspaces[f];
    const double hd = 0.5 * std::sqrt(3.0) * ws.resolution();
    const std::vector<Eigen::Vector3d> centres = ws.occupiedCentres();
    ASSERT_FALSE(centres.empty());
    for (const Eigen::Vector3d& c : centres) {
      EXPECT_LE(t.shell_min[f], c.norm() - hd + 1e-12);
      EXPECT_GE(t.shell_max[f], c.norm() + hd - 1e-12);
      EXPECT_LE(c.norm() + t.hand.fingertip_radius, t.reach + 1e-12);
    }
    for (std::size_t oi = 0; oi < t.orientations.size(); oi += 7)
      for (std::size_t k = 0; k < centres.size(); k += 11) {
        const Eigen::Vector3d p = t.rotations[oi] * centres[k];
        EXPECT_TRUE(t.workspace_boxes[oi * t.finger_count + f].exteriorDistance(p) <= 1e-12)
            << "finger " << f << " orientation " << oi;
      }
  }
}

// Every sample whose fingertip clears the object (decided again by the exact test alone) is in
// exactly one cell's list, the cell holding its fingertip centre; blocked samples in none.
TEST(PoseSetup, FingertipCellsPartitionTheClearSamples) {
  const pose::EvaluatorTables& t = test::stageTables();
  const double r = t.hand.fingertip_radius - t.check_options.contact_tolerance + pose::kIkTolerance;
  std::size_t blocked = 0;
  std::vector<int> seen(t.tip_centres.size(), 0);
  for (std::size_t c = 0; c + 1 < t.cell_first.size(); ++c)
    for (std::uint32_t x = t.cell_first[c]; x < t.cell_first[c + 1]; ++x) {
      const std::uint32_t smp = t.cell_samples[x];
      ++seen[smp];
      EXPECT_EQ(t.cellIndex(t.cellOf(t.tip_centres[smp])), c);
      if (x > t.cell_first[c]) {
        EXPECT_LT(t.cell_samples[x - 1], smp);
      }
    }
  for (std::size_t i = 0; i < t.tip_centres.size(); ++i) {
    const bool clear = !t.collider->sphereHitsExact(t.tip_centres[i], r);
    EXPECT_EQ(t.tip_clear[i] != 0, clear) << "sample " << i;
    EXPECT_EQ(seen[i], clear ? 1 : 0) << "sample " << i;
    blocked += clear ? 0 : 1;
    EXPECT_NEAR((t.tip_centres[i] - t.object->samples.points[i]).norm(), t.hand.fingertip_radius, 1e-12);
  }
  EXPECT_LT(blocked, t.tip_centres.size() / 2);
}
