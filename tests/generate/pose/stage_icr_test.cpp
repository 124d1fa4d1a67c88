// The ICR stage and the record (lib/generate/pose/stage_icr.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <random>

#include "graspmap/grasp/quality.hpp"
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
      P.trace = nullptr;
      for (const std::uint32_t smp : region) {
        if (smp < t.tip_centres.size()) {  // an object sample: a candidate the finger can take
          EXPECT_TRUE(std::binary_search(sc->candidates[f].begin(), sc->candidates[f].end(), smp));
          EXPECT_TRUE(pose::takeable(t, *sc, P, f, smp));
          continue;
        }
        // A dense sample: its fingertip clear, in Phi, and the finger's IK reaches it with the
        // phalanges clear; q_goal there puts the fingertip centre on the target.
        const Eigen::Vector3d& tip = t.region_tip_centres[smp];
        EXPECT_TRUE(t.region_tip_clear[smp]);
        EXPECT_TRUE(t.workspaces[f].contains(P.to_hand * (tip - P.centre)));
        hand::IkResult ik;
        ASSERT_EQ(pose::takeAt(t, *sc, P, f, tip, ik, nullptr).outcome, pose::TakeVerdict::Clear);
        const auto& finger = t.hand.fingers[static_cast<std::size_t>(t.fingers[f])];
        EXPECT_LE((hand::fingertipPosition(finger, ik.q) - P.to_hand * (tip - P.centre)).norm(),
                  1.01 * pose::kIkTolerance);
      }
      P.trace = &trace;
      std::size_t in_record = 0;
      for (std::size_t g = 0; g < f; ++g) in_record += rec.ricr_samples[g];
      EXPECT_TRUE(
          std::equal(region.begin(), region.end(), rec.region.begin() + static_cast<std::ptrdiff_t>(in_record)));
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

namespace {

/// The reachable region of finger f by brute force: the unrestricted ICR on the region surface
/// (every sample passing the wrench test connected to the contact), each of its samples tested
/// for reach and takeability, then the component of the takeable ones holding the contact.
std::vector<std::uint32_t> bruteReachableRegion(const pose::EvaluatorTables& t, pose::PoseScratch& sc,
                                                pose::PoseState& P, const grasp::PrototypeResult& proto,
                                                std::size_t f) {
  const grasp::IcrResult all =
      grasp::computeIcr(t.region_problem, proto.contacts, {t.options.quality_fraction, t.contact});
  EXPECT_TRUE(all.ok);
  const std::vector<std::uint32_t>& U = all.regions[f];
  std::vector<char> ok(t.region_samples.size(), 0);
  for (const std::uint32_t s : U) {
    const Eigen::Vector3d& tip = t.region_tip_centres[s];
    hand::IkResult ik;
    ok[s] = t.region_tip_clear[s] && t.workspaces[f].contains(P.to_hand * (tip - P.centre)) &&
            pose::takeAt(t, sc, P, f, tip, ik, nullptr).outcome == pose::TakeVerdict::Clear;
  }
  ok[proto.contacts[f]] = 1;
  std::vector<char> seen(ok.size(), 0);
  std::deque<std::uint32_t> queue{proto.contacts[f]};
  seen[proto.contacts[f]] = 1;
  std::vector<std::uint32_t> out;
  const object::NeighbourGraph& g = t.region_neighbours;
  while (!queue.empty()) {
    const std::uint32_t s = queue.front();
    queue.pop_front();
    out.push_back(s);
    for (auto k = g.offsets[s]; k < g.offsets[s + 1]; ++k)
      if (!seen[g.ids[k]] && ok[g.ids[k]]) {
        seen[g.ids[k]] = 1;
        queue.push_back(g.ids[k]);
      }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// The regions grown on the dense surface are the brute-force ones (every sample of the unrestricted
// region tested, then the component of the contact), and they are dense: most hold more samples
// than the coarse surface gives, on far smaller samples (the coarse ones are 4 mm apart).
TEST(PoseIcrStage, DenseRegionsAreTheBruteForceOnes) {
  const pose::EvaluatorTables& t = test::stageTables();
  ASSERT_GT(t.region_samples.size(), 5 * t.tip_centres.size());
  auto sc = test::stageScratch();
  std::size_t checked = 0, dense_points = 0, region_points = 0;
  for (const test::StagePose& p : test::bodyClearPoses(80, 5)) {
    pose::PoseState P = test::enterPose(*sc, p);
    grasp::PrototypeResult proto;
    if (!pose::takeStage(t, *sc, P, true) || !pose::fastSearch(t, *sc, P, proto)) continue;
    map::PoseRecord rec;
    ASSERT_EQ(pose::icrStage(t, *sc, P, proto, &rec, false), generate::PoseStatus::Valid);
    std::size_t at = 0;
    for (std::size_t f = 0; f < t.finger_count; ++f) {
      const std::vector<std::uint32_t> region(
          rec.region.begin() + static_cast<std::ptrdiff_t>(at),
          rec.region.begin() + static_cast<std::ptrdiff_t>(at + rec.ricr_samples[f]));
      at += rec.ricr_samples[f];
      EXPECT_EQ(region, bruteReachableRegion(t, *sc, P, proto, f))
          << "voxel " << p.voxel << " orientation " << p.orientation << " finger " << f;
      double area = 0.0;
      for (const auto s : region) {
        area += t.region_samples.areas[s];
        dense_points += s >= t.tip_centres.size() ? 1 : 0;
      }
      region_points += region.size();
      EXPECT_NEAR(rec.ricr_area[f], area, 1e-6 * area + 1e-12);
    }
    ++checked;
  }
  EXPECT_GT(checked, 10u);
  EXPECT_GT(dense_points, region_points / 2);  // the dense samples carry the regions
}

// Roa and Suarez's guarantee on the dense regions: any grasp with one contact in each finger's
// region keeps epsilon >= rho = q epsilon_0, checked with the exact hull quality on random
// combinations.
TEST(PoseIcrStage, EveryGraspFromTheDenseRegionsKeepsTheQualityFloor) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  std::mt19937 rng(7);
  std::size_t combos = 0;
  for (const test::StagePose& p : test::bodyClearPoses(60, 7)) {
    pose::PoseState P = test::enterPose(*sc, p);
    grasp::PrototypeResult proto;
    if (!pose::takeStage(t, *sc, P, true) || !pose::fastSearch(t, *sc, P, proto)) continue;
    map::PoseRecord rec;
    ASSERT_EQ(pose::icrStage(t, *sc, P, proto, &rec, false), generate::PoseStatus::Valid);
    const double rho = t.options.quality_fraction * proto.epsilon;
    for (int k = 0; k < 20; ++k) {
      std::vector<std::uint32_t> combo;
      std::size_t at = 0;
      for (std::size_t f = 0; f < t.finger_count; ++f) {
        combo.push_back(rec.region[at + rng() % rec.ricr_samples[f]]);
        at += rec.ricr_samples[f];
      }
      const grasp::QualityResult q =
          grasp::epsilon(grasp::sampleWrenches(t.region_problem, combo, t.contact), grasp::QualityMethod::Hull);
      EXPECT_TRUE(q.forceClosure());
      EXPECT_GE(q.epsilon, rho * (1.0 - 1e-9));
      ++combos;
    }
  }
  EXPECT_GT(combos, 100u);
}

// With icr_spacing 0 the regions grow on the object's samples: the region surface is theirs.
TEST(PoseIcrStage, ZeroIcrSpacingGrowsOnTheObjectSamples) {
  generate::GenerateOptions o = test::stageOptions();
  o.icr_spacing = 0.0;
  pose::EvaluatorTables t;
  pose::setUp(t, test::stageCylinder(), test::dlrHand(), o);
  EXPECT_EQ(t.region_samples.points, test::stageCylinder().samples.points);
  EXPECT_EQ(t.region_tip_clear, t.tip_clear);
  EXPECT_EQ(t.empty_map.object.region_points.size(), t.tip_centres.size());
}
