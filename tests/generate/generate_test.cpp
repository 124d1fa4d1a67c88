#include "graspmap/generate/generate.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <iostream>

#include "graspmap/core/error.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/map/nearest.hpp"
#include "graspmap/object/object_model.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

generate::GenerateOptions coarse(int threads) {
  generate::GenerateOptions o;
  o.sigma = 0.03;
  o.orientations = 100;
  o.threads = threads;
  return o;
}

const object::ObjectModel& cylinder() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.004;
    return object::buildObjectModel(object::makeCylinder(0.03, 0.1, 48), "cylinder", opt);
  }();
  return m;
}

const object::ObjectModel& box() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.005;
    return object::buildObjectModel(object::makeBox(Eigen::Vector3d(0.06, 0.05, 0.08)), "box", opt);
  }();
  return m;
}

const map::GraspMap& coarseMap() {
  static const map::GraspMap m = [] {
    generate::GenerateStats st;
    return generate::generateMap(cylinder(), test::dlrHand(), coarse(2), st);
  }();
  return m;
}

}  // namespace

TEST(Generate, ProducesValidPosesThatTouchTheSurface) {
  const map::GraspMap& m = coarseMap();
  const hand::HandModel h = test::dlrHand();
  ASSERT_GT(m.poses.size(), 0u);
  EXPECT_EQ(m.fingers, (std::vector<std::string>{"thumb", "index", "middle"}));
  for (const auto& p : m.poses) {
    EXPECT_GT(p.epsilon, 0.0f);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = p.orientation.cast<double>().toRotationMatrix();
    T.translation() = p.position.cast<double>();
    std::size_t q0 = 0;
    for (std::size_t f = 0; f < m.fingers.size(); ++f) {
      const auto& finger = h.fingers[static_cast<std::size_t>(h.fingerIndex(m.fingers[f]))];
      Eigen::VectorXd q(finger.dofs());
      for (int k = 0; k < finger.dofs(); ++k) q[k] = p.q_goal[q0 + static_cast<std::size_t>(k)];
      q0 += static_cast<std::size_t>(finger.dofs());
      for (int k = 0; k < finger.dofs(); ++k) {
        EXPECT_GE(q[k], finger.lowerLimits()[k] - 1e-6);
        EXPECT_LE(q[k], finger.upperLimits()[k] + 1e-6);
      }
      // Independent check with the exact (CGAL) distance: the fingertip sphere touches the surface.
      const Eigen::Vector3d tip = T * hand::fingertipPosition(finger, q);
      EXPECT_NEAR(cylinder().signedDistance(tip), h.fingertip_radius, 1e-3) << m.fingers[f];
      EXPECT_GE(p.ricr_samples[f], 1u);
      // The stored contact: the fingertip centre is the sample pushed out by the radius.
      ASSERT_LT(p.contacts[f], m.object.sample_points.size());
      const Eigen::Vector3d expect = m.object.sample_points[p.contacts[f]].cast<double>() +
                                     h.fingertip_radius * m.object.sample_normals[p.contacts[f]].cast<double>();
      EXPECT_LT((tip - expect).norm(), 2e-4) << m.fingers[f];
    }
    // The palm centre is outside the object.
    EXPECT_FALSE(cylinder().inside(T * h.palm[0].pose.translation()));
  }
}

TEST(Generate, SameBytesForOneAndTwoThreads) {
  generate::GenerateStats s1, s2;
  const map::GraspMap a = generate::generateMap(cylinder(), test::dlrHand(), coarse(1), s1);
  const map::GraspMap b = generate::generateMap(cylinder(), test::dlrHand(), coarse(2), s2);
  EXPECT_EQ(map::serializeMap(a), map::serializeMap(b));
  EXPECT_EQ(s1.poses_valid, s2.poses_valid);
  EXPECT_EQ(s1.poses_evaluated, s2.poses_evaluated);
}

TEST(Generate, NearestTableAndCountsConsistent) {
  const map::GraspMap& m = coarseMap();
  std::vector<char> valid(m.dims.size());
  for (std::size_t v = 0; v < valid.size(); ++v) valid[v] = m.voxel_count[v] > 0;
  const map::NearestTable brute = map::nearestValidBrute(m.dims, valid);
  for (std::size_t v = 0; v < valid.size(); ++v) {
    EXPECT_NEAR(m.nearest_distance[v], m.sigma * std::sqrt(static_cast<double>(brute.distance2[v])), 1e-6);
    if (valid[v]) {
      EXPECT_EQ(m.nearest[v], static_cast<std::int32_t>(v));
    }
  }
  EXPECT_GT(m.zone_circumscribed, m.zone_inscribed);
  EXPECT_GT(m.zone_inscribed, 0.0);
}

TEST(Generate, RejectsBadOptions) {
  generate::GenerateStats st;
  auto o = coarse(1);
  o.fingers = {"thumb", "pinky"};
  EXPECT_THROW_MSG((void)generate::generateMap(cylinder(), test::dlrHand(), o, st), InputError,
                   "has no finger 'pinky'");
  o = coarse(1);
  o.sigma = 0.0;
  EXPECT_THROW_MSG((void)generate::generateMap(cylinder(), test::dlrHand(), o, st), InputError, "generate.sigma = 0");
  o = coarse(1);
  o.fingers = {"thumb"};
  EXPECT_THROW_MSG((void)generate::generateMap(cylinder(), test::dlrHand(), o, st), InputError, "at least two fingers");
  // More fingers than a grasp's per-pose bookkeeping holds: refused by name, before any work.
  hand::HandModel many = test::dlrHand();
  o = coarse(1);
  o.fingers.clear();
  for (int k = 0; k < 17; ++k) {
    hand::Finger f = many.fingers[1];
    f.name = "f" + std::to_string(k);
    many.fingers.push_back(f);
    o.fingers.push_back(f.name);
  }
  EXPECT_THROW_MSG((void)generate::generateMap(cylinder(), many, o, st), InputError,
                   "generate.fingers: at most 16 fingers take part in a grasp");
  o = coarse(1);
  o.prototype_tries = 1000000;
  EXPECT_THROW_MSG((void)generate::generateMap(cylinder(), test::dlrHand(), o, st), InputError,
                   "must be in [0, 10000]");
  EXPECT_EQ(generate::parseSearchMode("exhaustive", "search"), generate::SearchMode::Exhaustive);
  EXPECT_THROW_MSG((void)generate::parseSearchMode("broad", "cfg.yaml:3: generate.search"), InputError,
                   "cfg.yaml:3: generate.search = 'broad': must be fast or exhaustive");
}

TEST(Generate, ShardsMergeToTheSingleRunBytes) {
  generate::GenerateStats st;
  const std::string single = map::serializeMap(coarseMap());
  for (int n : {2, 3}) {
    std::vector<map::GraspMap> shards;
    std::vector<std::string> names;
    for (int i = n - 1; i >= 0; --i) {  // any order
      generate::RunControl rc;
      rc.shard_index = i;
      rc.shard_count = n;
      shards.push_back(generate::generateMap(cylinder(), test::dlrHand(), coarse(2), st, {}, {}, rc));
      names.push_back("shard" + std::to_string(i));
    }
    EXPECT_EQ(map::serializeMap(generate::mergeShards(shards, names)), single) << n << " shards";
    // Missing, repeated and foreign shards are refused.
    EXPECT_THROW_MSG((void)generate::mergeShards({shards[0]}, {"a"}), InputError, "is missing");
    EXPECT_THROW_MSG((void)generate::mergeShards({shards[0], shards[0]}, {"a", "b"}), InputError, "given twice");
    EXPECT_THROW_MSG((void)generate::mergeShards({coarseMap()}, {"full"}), InputError, "not a shard");
  }
}

// The per-orientation cell lists only prune: testing every surface sample at every pose (the
// brute-force candidate search) gives the same map, byte for byte.
TEST(Generate, CellPruningEqualsTestingEverySample) {
  generate::GenerateStats st;
  generate::RunControl brute;
  brute.brute_candidates = true;
  generate::GenerateOptions o = coarse(2);
  o.orientations = 60;
  const map::GraspMap fast = generate::generateMap(cylinder(), test::dlrHand(), o, st);
  const std::size_t valid = fast.poses.size();
  const map::GraspMap slow = generate::generateMap(cylinder(), test::dlrHand(), o, st, {}, {}, brute);
  ASSERT_GT(valid, 0u);
  EXPECT_TRUE(map::serializeMap(fast) == map::serializeMap(slow));
}

// The cell lists (and the cells they pass untested, lying in the workspace whole) find exactly the
// samples the workspace holds: per pose and finger, the same count of reachable samples as testing
// every sample, at every pose that gets that far.
TEST(Generate, CellListsReachTheSamplesTestingEverySampleReaches) {
  generate::GenerateOptions o = coarse(1);
  o.sigma = 0.025;
  o.orientations = 30;
  const generate::PoseEvaluator ev(cylinder(), test::dlrHand(), o);
  auto scratch = ev.makeScratch();
  std::size_t compared = 0, reaching = 0;
  for (const std::size_t v : ev.nearVoxels()) {
    if (!ev.prepareVoxel(*scratch, v)) continue;
    for (std::size_t oi = 0; oi < ev.orientationCount(); ++oi) {
      generate::PoseTrace fast, slow;
      (void)ev.evaluate(*scratch, oi, nullptr, &fast, false);
      (void)ev.evaluate(*scratch, oi, nullptr, &slow, true);
      ASSERT_EQ(fast.reachable, slow.reachable) << "voxel " << v << ", orientation " << oi;
      if (fast.reachable.empty()) continue;
      ++compared;
      bool all = true;
      for (const std::size_t n : fast.reachable) all = all && n > 0;
      reaching += all ? 1 : 0;
    }
  }
  EXPECT_GT(compared, 2000u);
  EXPECT_GT(reaching, 200u);
}

// `graspmap pose` and the generator share one per-pose function: re-evaluating every (voxel,
// orientation) of the coarse map's grid one at a time gives exactly the stored records, and no
// record where the map has none.
TEST(Generate, PoseEvaluatorAgreesWithTheGeneratorOnEveryPose) {
  const map::GraspMap& m = coarseMap();
  const generate::PoseEvaluator ev(cylinder(), test::dlrHand(), coarse(1));
  auto scratch = ev.makeScratch();
  std::size_t valid = 0;
  for (const std::size_t v : ev.nearVoxels()) {
    if (!ev.prepareVoxel(*scratch, v)) {
      EXPECT_EQ(m.voxel_count[v], 0u);
      continue;
    }
    std::uint32_t k = 0;
    for (std::size_t oi = 0; oi < ev.orientationCount(); ++oi) {
      map::PoseRecord rec;
      generate::PoseTrace trace;
      const generate::PoseStatus st = ev.evaluate(*scratch, oi, &rec, &trace);
      if (st != generate::PoseStatus::Valid) continue;
      ASSERT_LT(k, m.voxel_count[v]) << "voxel " << v << " orientation " << oi << ": valid here, not in the map";
      EXPECT_TRUE(rec == m.poses[m.voxel_first[v] + k]) << "voxel " << v << " orientation " << oi;
      EXPECT_EQ(trace.contacts, rec.contacts);
      EXPECT_TRUE(trace.palm_clear);
      EXPECT_EQ(trace.collision.verdict, collision::Verdict::Clear);
      // The same grasp given by the caller passes the same checks to the same record.
      map::PoseRecord given;
      generate::PoseTrace gt;
      EXPECT_EQ(ev.evaluateGrasp(*scratch, oi, rec.contacts, &given, &gt), generate::PoseStatus::Valid);
      EXPECT_TRUE(given == rec) << "voxel " << v << " orientation " << oi;
      EXPECT_EQ(gt.epsilon, trace.epsilon);
      EXPECT_FALSE(gt.parts.empty());
      for (const auto& part : gt.parts) EXPECT_FALSE(part.collides) << part.name;
      ++k;
      ++valid;
    }
    EXPECT_EQ(k, m.voxel_count[v]) << "voxel " << v;
  }
  EXPECT_EQ(valid, m.poses.size());
  EXPECT_GT(valid, 0u);
}

TEST(Generate, EvaluateGraspNamesWhyAGivenGraspIsRefused) {
  const map::GraspMap& m = coarseMap();
  ASSERT_FALSE(m.poses.empty());
  const generate::PoseEvaluator ev(cylinder(), test::dlrHand(), coarse(1));
  auto scratch = ev.makeScratch();
  // The first stored pose, with its thumb contact moved to a sample the thumb cannot reach there.
  std::size_t v = 0;
  while (m.voxel_count[v] == 0) ++v;
  const map::PoseRecord& rec = m.poses[m.voxel_first[v]];
  const auto oi = ev.findOrientation(rec.orientation.cast<double>(), 1e-4);
  ASSERT_TRUE(oi.has_value());
  ASSERT_TRUE(ev.prepareVoxel(*scratch, v));
  generate::PoseTrace trace;
  ASSERT_EQ(ev.evaluate(*scratch, *oi, nullptr, &trace), generate::PoseStatus::Valid);
  std::vector<std::uint32_t> contacts = rec.contacts;
  const std::size_t samples = cylinder().samples.size();
  std::uint32_t far = 0;  // the sample farthest from the stored thumb contact
  for (std::uint32_t s = 0; s < samples; ++s)
    if ((cylinder().samples.points[s] - cylinder().samples.points[rec.contacts[0]]).norm() >
        (cylinder().samples.points[far] - cylinder().samples.points[rec.contacts[0]]).norm())
      far = s;
  contacts[0] = far;
  generate::PoseTrace gt;
  const generate::PoseStatus st = ev.evaluateGrasp(*scratch, *oi, contacts, nullptr, &gt);
  EXPECT_NE(st, generate::PoseStatus::Valid);
  ASSERT_FALSE(gt.rejections.empty());
  EXPECT_NE(gt.rejections[0].find("thumb sample " + std::to_string(far)), std::string::npos) << gt.rejections[0];
  EXPECT_FALSE(gt.parts.empty());  // every part's clearance, also for a refused grasp
  // Bad calls are refused.
  EXPECT_THROW((void)ev.evaluateGrasp(*scratch, *oi, {rec.contacts[0], rec.contacts[1]}, nullptr, nullptr), InputError);
  EXPECT_THROW((void)ev.evaluateGrasp(*scratch, *oi, {0, 0, static_cast<std::uint32_t>(samples)}, nullptr, nullptr),
               InputError);
}

// Zone radii come from the box of the stored poses' TCPs (the end-effector point).
TEST(Generate, ZoneRadiiFromTheTcpBox) {
  const map::GraspMap& m = coarseMap();
  EXPECT_EQ(m.hand.tcp, test::dlrHand().tcp);
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < m.poses.size(); ++i) box.extend(m.poseTcp(i));
  EXPECT_NEAR(m.zone_inscribed, 0.5 * box.sizes().minCoeff(), 1e-12);
  EXPECT_NEAR(m.zone_circumscribed, 0.5 * box.sizes().norm(), 1e-12);
  EXPECT_FALSE(m.hand.proxy_spheres.empty());
}

// The exhaustive search (every combination, no support bounds, its own enumeration order) is the
// oracle of the fast one (the opposition sweep, draws and ascent, then the enumeration the support
// bounds prune): on a sample of poses that reach the grasp search, both store a grasp at the same
// poses, with the same epsilon (ties between equal epsilons may pick different contacts).
TEST(Generate, FastSearchFindsTheExhaustiveOptimum) {
  generate::GenerateOptions fast_opt = coarse(1);
  generate::GenerateOptions ex_opt = fast_opt;
  ex_opt.search = generate::SearchMode::Exhaustive;
  const hand::HandModel hand = test::dlrHand();
  for (const object::ObjectModel* obj : {&cylinder(), &box()}) {
    const generate::PoseEvaluator fast(*obj, hand, fast_opt), ex(*obj, hand, ex_opt);
    auto sf = fast.makeScratch();
    auto se = ex.makeScratch();
    std::size_t sampled = 0, ex_valid = 0;
    const auto& near = fast.nearVoxels();
    for (std::size_t k = 0; k < near.size() * fast.orientationCount() && sampled < 600 && ex_valid < 10; k += 7) {
      const std::size_t v = near[k / fast.orientationCount()], oi = k % fast.orientationCount();
      if (!fast.prepareVoxel(*sf, v)) continue;
      map::PoseRecord rf, re;
      const generate::PoseStatus a = fast.evaluate(*sf, oi, &rf);
      if (a == generate::PoseStatus::Unreachable || a == generate::PoseStatus::PalmCollision) continue;
      ++sampled;
      ASSERT_TRUE(ex.prepareVoxel(*se, v));
      const generate::PoseStatus b = ex.evaluate(*se, oi, &re);
      // The statuses of refused poses may differ (the fast search proves some poses without force
      // closure before asking which contacts the fingers can take); validity may not.
      EXPECT_EQ(a == generate::PoseStatus::Valid, b == generate::PoseStatus::Valid)
          << obj->name << " voxel " << v << " orientation " << oi;
      if (a == generate::PoseStatus::Valid && b == generate::PoseStatus::Valid) {
        ++ex_valid;
        // The same grasp, ties included (both take the first of the best in candidate order): the
        // same contacts, epsilon and joints to the bit.
        EXPECT_EQ(rf.epsilon, re.epsilon) << obj->name << " voxel " << v << " orientation " << oi;
        EXPECT_EQ(rf.contacts, re.contacts) << obj->name << " voxel " << v << " orientation " << oi;
        EXPECT_EQ(rf.q_goal, re.q_goal) << obj->name << " voxel " << v << " orientation " << oi;
      }
    }
    EXPECT_GE(sampled, 30u) << obj->name;
    EXPECT_GE(ex_valid, 10u) << obj->name;  // the sample holds valid poses to compare
  }
}

// Every sample of a stored pose's reachable ICR is one its finger can take: IK reaches its
// fingertip centre and the finger, at that solution, clears the object (checked here with the
// exact collision tests directly, not through the evaluator's cache).
TEST(Generate, ReachableIcrHoldsOnlyContactsTheFingerCanTake) {
  const map::GraspMap& m = coarseMap();
  const hand::HandModel hand = test::dlrHand();
  const generate::PoseEvaluator ev(cylinder(), hand, coarse(1));
  const collision::ObjectCollider collider(cylinder());
  auto scratch = ev.makeScratch();
  std::size_t checked = 0;
  for (std::size_t v = 0; v < m.dims.size() && checked < 60; ++v) {
    if (m.voxel_count[v] == 0) continue;
    ASSERT_TRUE(ev.prepareVoxel(*scratch, v));
    for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) {
      const auto& rec = m.poses[m.voxel_first[v] + k];
      const auto oi = ev.findOrientation(rec.orientation.cast<double>(), 1e-5);
      ASSERT_TRUE(oi.has_value());
      generate::PoseTrace tr;
      ASSERT_EQ(ev.evaluate(*scratch, *oi, nullptr, &tr), generate::PoseStatus::Valid);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = rec.orientation.cast<double>().toRotationMatrix();
      T.translation() = rec.position.cast<double>();
      for (std::size_t f = 0; f < tr.icr_regions.size(); ++f) {
        const std::size_t hf = static_cast<std::size_t>(hand.fingerIndex(m.fingers[f]));
        EXPECT_EQ(tr.icr_regions[f].size(), rec.ricr_samples[f]);
        for (const std::uint32_t smp : tr.icr_regions[f]) {
          // The map's region surface: the object's samples, then the dense ones.
          ASSERT_LT(smp, m.object.region_points.size());
          const Eigen::Vector3d tip = m.object.region_points[smp].cast<double>() +
                                      hand.fingertip_radius * m.object.region_normals[smp].cast<double>();
          const hand::IkResult ik = hand::solvePositionIk(hand.fingers[hf], T.inverse() * tip, {1e-4, 400, 9});
          ASSERT_EQ(ik.status, hand::IkStatus::Converged) << "finger " << f << " sample " << smp;
          std::vector<collision::Part> parts;
          collision::placeFinger(hand, T, hf, ik.q, true, parts);
          for (const auto& p : parts) {
            const bool hit = p.kind == collision::PartKind::Fingertip ? collider.sphereHitsExact(p.a, p.radius - 0.0005)
                                                                      : collider.capsuleHitsExact(p.a, p.b, p.radius);
            EXPECT_FALSE(hit) << p.name(hand) << " at region sample " << smp;
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 10u);
}

// A stop request (what the CLI's SIGINT/SIGTERM handler raises) ends the run within a voxel per
// worker, saves the finished prefix to the checkpoint although its interval has not elapsed, and
// throws Interrupted; the rerun resumes from it and gives the uninterrupted map, byte for byte.
TEST(Generate, StopSavesTheCheckpointAndTheRerunGivesTheSameMap) {
  test::TempDir dir;
  std::atomic<bool> stop{false};
  generate::RunControl rc;
  rc.checkpoint_path = dir.file("m.gmap.ckpt");
  rc.checkpoint_seconds = 1e9;  // no periodic checkpoint: only the stop writes one
  rc.stop = &stop;
  generate::GenerateOptions o = coarse(2);
  o.sigma = 0.05;
  o.orientations = 8;
  generate::GenerateStats st;
  const std::string uninterrupted = map::serializeMap(generate::generateMap(box(), test::dlrHand(), o, st));
  const generate::Progress stop_after_40 = [&stop](std::size_t done, std::size_t) {
    if (done >= 40) stop = true;
  };
  std::size_t done = 0;
  try {
    (void)generate::generateMap(box(), test::dlrHand(), o, st, stop_after_40, {}, rc);
    ADD_FAILURE() << "the run was not stopped";
  } catch (const Interrupted& e) {
    done = e.done;
    EXPECT_EQ(e.checkpoint, rc.checkpoint_path);
    EXPECT_NE(std::string(e.what()).find("checkpoint " + rc.checkpoint_path + " holds"), std::string::npos) << e.what();
  }
  EXPECT_GE(done, 1u);
  EXPECT_LT(done, 256u);  // stopped within the first chunk, not at its end
  ASSERT_TRUE(std::filesystem::exists(rc.checkpoint_path));
  bool recorded = false;
  for (const auto& [k, v] : map::loadMap(rc.checkpoint_path).provenance)
    recorded |= k == "checkpoint.done_near" && v == std::to_string(done);
  EXPECT_TRUE(recorded) << "the checkpoint holds the prefix the exception reports";

  stop = false;
  generate::GenerateStats resumed;
  const map::GraspMap m = generate::generateMap(box(), test::dlrHand(), o, resumed, {}, {}, rc);
  EXPECT_EQ(map::serializeMap(m), uninterrupted);
  EXPECT_EQ(resumed.poses_evaluated, (resumed.voxels_near - done) * static_cast<std::size_t>(o.orientations));
  // The checkpoint outlives the run: only the caller, once the map is stored, removes it.
  EXPECT_TRUE(std::filesystem::exists(rc.checkpoint_path));

  // Without a checkpoint path nothing is saved, and the exception says so.
  generate::RunControl bare;
  bare.stop = &stop;
  stop = true;
  EXPECT_THROW_MSG((void)generate::generateMap(box(), test::dlrHand(), o, st, {}, {}, bare), Interrupted,
                   "nothing saved");
}
