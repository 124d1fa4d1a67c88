// The ICR stage and the record (lib/generate/pose/stage_icr.cpp).
#include <gtest/gtest.h>

#include <algorithm>

#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// Each region holds its finger's prototype contact and only samples that finger reaches and can
// take at the pose; the record says the pose, the prototype's epsilon, the regions' sizes, the
// contacts and each finger's q_goal.
TEST(PoseIcrStage, RegionsHoldTheirContactAndOnlyTakeableSamples) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  std::size_t records = 0, region_samples = 0;
  for (const test::StagePose& p : test::bodyClearPoses(150)) {
    generate::PoseTrace trace;
    pose::PoseState P = test::enterPose(*sc, p);
    P.trace = &trace;
    grasp::PrototypeResult proto;
    if (!pose::takeStage(t, *sc, P, true) || !pose::fastSearch(t, *sc, P, proto)) continue;
    map::PoseRecord rec;
    ASSERT_EQ(pose::icrStage(t, *sc, P, proto, &rec, false), generate::PoseStatus::Valid);
    EXPECT_EQ(P.trace, &trace);  // the stage hides its own takeability tests from the trace only while it runs
    ASSERT_EQ(trace.icr_regions.size(), t.finger_count);
    std::size_t dofs = 0;
    for (std::size_t f = 0; f < t.finger_count; ++f) {
      const auto& region = trace.icr_regions[f];
      EXPECT_TRUE(std::binary_search(region.begin(), region.end(), proto.contacts[f]));
      for (const std::uint32_t smp : region) {
        EXPECT_TRUE(std::binary_search(sc->candidates[f].begin(), sc->candidates[f].end(), smp));
        EXPECT_TRUE(pose::takeable(t, *sc, P, f, smp));
      }
      region_samples += region.size();
      EXPECT_EQ(rec.ricr_samples[f], region.size());
      EXPECT_EQ(rec.ricr_area[f], static_cast<float>(trace.icr_area[f]));
      const auto& q = sc->take_q[f][proto.contacts[f]];
      for (int k = 0; k < q.size(); ++k)
        EXPECT_EQ(rec.q_goal[dofs + static_cast<std::size_t>(k)], static_cast<float>(q[k]));
      dofs += static_cast<std::size_t>(q.size());
    }
    EXPECT_EQ(rec.q_goal.size(), dofs);
    EXPECT_EQ(rec.contacts, proto.contacts);
    EXPECT_EQ(rec.epsilon, static_cast<float>(proto.epsilon));
    EXPECT_EQ(rec.position, t.empty_map.voxelCenter(p.voxel).cast<float>());
    EXPECT_GE(rec.orientation.w(), 0.0f);
    EXPECT_LT(rec.orientation.angularDistance(t.orientations[p.orientation].cast<float>()), 1e-6f);
    ++records;
  }
  EXPECT_GT(records, 10u);
  EXPECT_GT(region_samples, records * t.finger_count);
}
