// The reach stage (lib/generate/pose/stage_reach.cpp): the cell lists against testing every sample.
#include <gtest/gtest.h>

#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// Per pose and finger, the candidates from the cell lists are the very samples that testing every
// clear sample against the workspace finds, in the same (ascending) order.
TEST(PoseReachStage, CellListsGiveTheSamplesOfTestingEverySample) {
  const pose::EvaluatorTables& t = test::stageTables();
  ASSERT_TRUE(t.cell_lists);
  auto sc = test::stageScratch();
  std::size_t compared = 0, nonempty = 0;
  for (std::size_t k = 0; k < t.near_voxels.size(); k += 5) {
    if (!pose::prepareVoxel(t, *sc, t.near_voxels[k])) continue;
    for (std::size_t oi = 0; oi < t.orientations.size(); oi += 3) {
      generate::PoseTrace a, b;  // a trace asks every finger, also after one without candidates
      pose::PoseState P = pose::beginPose(t, *sc, oi, &a, "test");
      const bool by_cells = pose::reachStage(t, *sc, P, false);
      const auto cells = sc->candidates;
      P = pose::beginPose(t, *sc, oi, &b, "test");
      const bool by_samples = pose::reachStage(t, *sc, P, true);
      ASSERT_EQ(by_cells, by_samples) << "voxel " << t.near_voxels[k] << " orientation " << oi;
      if (!a.workspaces_reach_object) continue;
      ASSERT_EQ(cells, sc->candidates) << "voxel " << t.near_voxels[k] << " orientation " << oi;
      ++compared;
      for (const auto& c : cells) nonempty += c.empty() ? 0 : 1;
    }
  }
  EXPECT_GT(compared, 500u);
  EXPECT_GT(nonempty, 500u);
}
