// The take stage (lib/generate/pose/stage_take.cpp): takeability by its definition, the work
// lists, and the separated candidates against every combination.
#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/grasp/quality.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// After the take stage, each finger's work list is its live candidates that it can take, in
// their order; each takeable contact's q_goal lies within the joint limits and puts the fingertip
// on the contact's fingertip centre within the IK tolerance (forward kinematics). A refused pose
// has a finger that can take none of its candidates.
TEST(PoseTakeStage, WorkListsAreTheTakeableCandidatesReachedByForwardKinematics) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  std::size_t taken = 0, refused = 0, checked = 0;
  for (const test::StagePose& p : test::bodyClearPoses(150)) {
    pose::PoseState P = test::enterPose(*sc, p);
    const bool ok = pose::takeStage(t, *sc, P, false);
    bool some_finger_takes_none = false;
    for (std::size_t f = 0; f < t.finger_count; ++f) {
      std::vector<std::uint32_t> expected;
      for (const std::uint32_t smp : sc->live[f])
        if (pose::takeable(t, *sc, P, f, smp)) expected.push_back(smp);
      some_finger_takes_none = some_finger_takes_none || expected.empty();
      if (!ok) continue;
      EXPECT_EQ(sc->work[f], expected) << "voxel " << p.voxel << " orientation " << p.orientation;
      const auto& finger = t.hand.fingers[static_cast<std::size_t>(t.fingers[f])];
      for (const std::uint32_t smp : expected) {
        const Eigen::VectorXd& q = sc->take_q[f][smp];
        EXPECT_TRUE((q.array() >= finger.lowerLimits().array() - 1e-12).all());
        EXPECT_TRUE((q.array() <= finger.upperLimits().array() + 1e-12).all());
        const Eigen::Vector3d target = P.to_hand * (t.tip_centres[smp] - P.centre);
        EXPECT_LE((hand::fingertipPosition(finger, q) - target).norm(), pose::kIkTolerance);
        ++checked;
      }
    }
    EXPECT_EQ(ok, !some_finger_takes_none) << "voxel " << p.voxel << " orientation " << p.orientation;
    (ok ? taken : refused) += 1;
  }
  EXPECT_GT(taken, 20u);
  EXPECT_GT(refused, 5u);
  EXPECT_GT(checked, 1000u);
}

// A candidate dropped as separated from the origin is in no force-closure combination of the
// reachable candidates (every combination with it tested), and a pose refused for it has none.
TEST(PoseTakeStage, DroppedCandidatesAreInNoForceClosureCombination) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  std::size_t dropped_checked = 0, poses_dropping = 0;
  for (const test::StagePose& p : test::bodyClearPoses(400, 2)) {
    pose::PoseState P = test::enterPose(*sc, p);
    const auto cand = sc->candidates;
    std::size_t combos = 1;
    for (const auto& c : cand) combos *= c.size();
    if (combos > 6000) continue;
    for (std::size_t f = 0; f < t.finger_count; ++f) sc->live[f] = cand[f];
    const bool kept = pose::dropSeparated(t, *sc, P);
    bool any = false;
    for (std::size_t f = 0; f < t.finger_count; ++f) {
      EXPECT_TRUE(std::includes(cand[f].begin(), cand[f].end(), sc->live[f].begin(), sc->live[f].end()));
      std::vector<std::uint32_t> dropped;
      std::set_difference(cand[f].begin(), cand[f].end(), sc->live[f].begin(), sc->live[f].end(),
                          std::back_inserter(dropped));
      if (!kept) dropped = cand[f];  // a refused pose: no combination at all may be force closure
      any = any || !dropped.empty();
      for (std::size_t d = 0; d < dropped.size() && d < 4; ++d) {
        // Every combination of the other fingers' reachable candidates with this one.
        std::vector<std::size_t> idx(t.finger_count, 0);
        std::vector<std::uint32_t> combo(t.finger_count);
        while (true) {
          for (std::size_t g = 0; g < t.finger_count; ++g) combo[g] = g == f ? dropped[d] : cand[g][idx[g]];
          const grasp::WrenchSet W = grasp::sampleWrenches(t.problem, combo, t.contact);
          ASSERT_NE(grasp::forceClosure(W), grasp::FcStatus::ForceClosure)
              << "voxel " << p.voxel << " orientation " << p.orientation << " finger " << f << " sample " << dropped[d];
          std::size_t g = t.finger_count;
          while (g > 0 && (g - 1 == f || ++idx[g - 1] == cand[g - 1].size())) {
            if (g - 1 != f) idx[g - 1] = 0;
            --g;
          }
          if (g == 0) break;
        }
        ++dropped_checked;
      }
    }
    poses_dropping += any ? 1 : 0;
  }
  EXPECT_GT(poses_dropping, 5u);
  EXPECT_GT(dropped_checked, 20u);
}
