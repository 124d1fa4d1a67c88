// The search stage (lib/generate/pose/stage_search.cpp): the fast search against the exhaustive one.
#include <gtest/gtest.h>

#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// On every pose the fast search (after dropping the separated candidates) finds a grasp exactly
// when the exhaustive one (over every takeable candidate) does, with the same epsilon to the bit
// and the same contacts (ties go to the first combination in candidate order in both).
TEST(PoseSearchStage, FastSearchFindsTheExhaustiveBest) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto fast = test::stageScratch(), slow = test::stageScratch();
  std::size_t found = 0, none = 0;
  for (const test::StagePose& p : test::bodyClearPoses(120)) {
    pose::PoseState A = test::enterPose(*fast, p);
    pose::PoseState B = test::enterPose(*slow, p);
    grasp::PrototypeResult a, b;
    const bool fa = pose::takeStage(t, *fast, A, true) && pose::fastSearch(t, *fast, A, a);
    const bool fb = pose::takeStage(t, *slow, B, false) && pose::exhaustiveSearch(t, *slow, B, b);
    ASSERT_EQ(fa, fb) << "voxel " << p.voxel << " orientation " << p.orientation;
    if (fa) {
      EXPECT_EQ(a.epsilon, b.epsilon) << "voxel " << p.voxel << " orientation " << p.orientation;
      EXPECT_EQ(a.contacts, b.contacts) << "voxel " << p.voxel << " orientation " << p.orientation;
      EXPECT_GT(a.epsilon, 0.0);
    }
    (fa ? found : none) += 1;
  }
  EXPECT_GT(found, 10u);
  EXPECT_GT(none, 10u);
}
