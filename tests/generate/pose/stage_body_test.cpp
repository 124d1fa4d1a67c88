// The body stage (lib/generate/pose/stage_body.cpp) against the collider's exact tests alone.
#include <gtest/gtest.h>

#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// A pose the body stage refuses for a palm box has that box penetrating by the exact test (no
// grid); a pose it passes has no palm box penetrating by the exact test.
TEST(PoseBodyStage, PalmVerdictsAreTheExactTests) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  std::size_t clear = 0, palm = 0, other = 0;
  for (std::size_t k = 0; k < t.near_voxels.size(); k += 4) {
    if (!pose::prepareVoxel(t, *sc, t.near_voxels[k])) continue;
    for (std::size_t oi = 0; oi < t.orientations.size(); oi += 2) {
      generate::PoseTrace trace;
      pose::PoseState P = pose::beginPose(t, *sc, oi, &trace, "test");
      if (!pose::reachStage(t, *sc, P, false)) continue;
      const bool passed = pose::bodyStage(t, *sc, P);
      EXPECT_TRUE(trace.palm_checked);
      EXPECT_EQ(trace.palm_clear, passed);
      std::size_t first_hit = t.hand.palm.size();
      for (std::size_t b = 0; b < t.hand.palm.size() && first_hit == t.hand.palm.size(); ++b)
        if (t.collider->boxHitsExact(P.hand_pose * t.hand.palm[b].pose, t.hand.palm[b].half_extents)) first_hit = b;
      if (passed) {
        EXPECT_EQ(first_hit, t.hand.palm.size()) << "voxel " << t.near_voxels[k] << " orientation " << oi;
        ++clear;
      } else if (trace.collision_part.rfind("palm[", 0) == 0) {
        EXPECT_EQ(trace.collision_part, "palm[" + std::to_string(first_hit) + "]");
        ++palm;
      } else {
        EXPECT_EQ(first_hit, t.hand.palm.size());  // a finger at rest or a knuckle, after a clear palm
        ++other;
      }
    }
  }
  EXPECT_GT(clear, 100u);
  EXPECT_GT(palm, 100u);
}
