// PoseEvaluator::preparePose and evaluatePose: a hand pose anywhere, not only the grid's voxel
// centres and the set's orientations (`graspmap pose --position --orientation`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/generate/generate.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/object/mesh.hpp"
#include "graspmap/object/object_model.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

// generate_test.cpp's cylinder and coarse options.
generate::GenerateOptions coarse(int threads) {
  generate::GenerateOptions o;
  o.sigma = 0.03;
  o.orientations = 100;
  o.threads = threads;
  return o;
}

object::ObjectOptions cylinderOptions() {
  object::ObjectOptions opt;
  opt.sampling.spacing = 0.004;
  return opt;
}

const object::ObjectModel& cylinder() {
  static const object::ObjectModel m =
      object::buildObjectModel(object::makeCylinder(0.03, 0.1, 48), "cylinder", cylinderOptions());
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

// A pose anywhere (PoseEvaluator::preparePose): at a voxel centre and an orientation of the set it
// is the grid's pose, evaluated to the same verdict, contacts, epsilon and record, for the search
// and for a given grasp.
TEST(Generate, AnyPoseAtAGridPoseIsTheGridsEvaluation) {
  const generate::PoseEvaluator ev(cylinder(), test::dlrHand(), coarse(1));
  auto grid = ev.makeScratch(), any = ev.makeScratch();
  const map::GraspMap& m = ev.emptyMap();
  std::size_t compared = 0, valid = 0, refused = 0;
  for (std::size_t k = 0; k < ev.nearVoxels().size(); k += 2) {
    const std::size_t v = ev.nearVoxels()[k];
    const bool in_reach = ev.prepareVoxel(*grid, v);
    for (std::size_t oi = k % 3; oi < ev.orientationCount(); oi += 3) {
      map::PoseRecord a, b;
      generate::PoseTrace ta, tb;
      const generate::PoseStatus sa = in_reach ? ev.evaluate(*grid, oi, &a, &ta) : generate::PoseStatus::Unreachable;
      ev.preparePose(*any, m.voxelCenter(v), ev.orientation(oi));
      const generate::PoseStatus sb = ev.evaluatePose(*any, &b, &tb);
      ASSERT_EQ(sa, sb) << "voxel " << v << " orientation " << oi;
      ++compared;
      if (sa != generate::PoseStatus::Valid) {
        refused += 1;
        continue;
      }
      ++valid;
      EXPECT_TRUE(a == b) << "voxel " << v << " orientation " << oi;
      EXPECT_EQ(a.region, b.region);
      EXPECT_EQ(ta.contacts, tb.contacts);
      EXPECT_EQ(ta.epsilon, tb.epsilon);
      EXPECT_EQ(ta.reachable, tb.reachable);
      map::PoseRecord ga, gb;
      EXPECT_EQ(ev.evaluateGrasp(*grid, oi, a.contacts, &ga, nullptr),
                ev.evaluatePoseGrasp(*any, a.contacts, &gb, nullptr));
      EXPECT_TRUE(ga == gb);
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(valid, 50u);
  EXPECT_GT(refused, 50u);
}

namespace {

/// The rotation of `angle` rad about a fixed oblique axis, then q.
Eigen::Quaterniond tilted(const Eigen::Quaterniond& q, double angle) {
  return (Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()) * q).normalized();
}

}  // namespace

// A pose off the grid next to a valid grid pose. Epsilon is a function of the contacts alone, and a
// pose moved by 1e-6 m and turned by 1e-6 rad reaches and takes the same contacts but for the
// rare sample on a boundary: the same grasp and epsilon (continuity at the grid's poses). Moved by
// 2 mm and turned by 1 degree (half a sample spacing), most stay valid, with the pose as given in
// the record. Moving the object and the hand together (a translation) gives the same grasp.
TEST(Generate, AnyPoseOffTheGridIsEvaluatedLikeItsNeighbour) {
  const generate::PoseEvaluator ev(cylinder(), test::dlrHand(), coarse(1));
  const map::GraspMap& m = coarseMap();
  auto sc = ev.makeScratch();
  const auto offGrid = [&](double step, double angle, std::size_t& tried, std::size_t& valid, std::size_t& same) {
    tried = valid = same = 0;
    const Eigen::Vector3d shift = step * Eigen::Vector3d(1.0, -0.5, 0.75);
    for (std::size_t i = 0; i < m.poses.size() && tried < 40; i += std::max<std::size_t>(1, m.poses.size() / 40)) {
      const map::PoseRecord& near = m.poses[i];
      const Eigen::Vector3d p = near.position.cast<double>() + shift;
      const Eigen::Quaterniond q = tilted(near.orientation.cast<double>(), angle);
      ev.preparePose(*sc, p, q);
      map::PoseRecord rec;
      ++tried;
      if (ev.evaluatePose(*sc, &rec, nullptr) != generate::PoseStatus::Valid) continue;
      ++valid;
      EXPECT_TRUE(rec.position == p.cast<float>());
      EXPECT_LT(rec.orientation.angularDistance(q.cast<float>()), 1e-6f);
      EXPECT_GT(rec.epsilon, 0.0f);
      if (rec.contacts == near.contacts) {
        EXPECT_EQ(rec.epsilon, near.epsilon) << "pose " << i << ": the same contacts, another epsilon";
        ++same;
      }
    }
  };
  std::size_t tried = 0, valid = 0, same = 0;
  offGrid(1e-6, 1e-6, tried, valid, same);
  ASSERT_EQ(tried, 40u);
  EXPECT_GE(valid, 38u);
  EXPECT_GE(same, 36u);
  offGrid(0.002, M_PI / 180.0, tried, valid, same);
  ASSERT_EQ(tried, 40u);
  EXPECT_GE(valid, 26u);  // 30 of 40 when written

  // The same cylinder 0.25 m along x (exact in binary) and the same poses moved with it.
  object::TriangleMesh moved = object::makeCylinder(0.03, 0.1, 48);
  const Eigen::Vector3d t(0.25, 0.0, 0.0);
  for (auto& vtx : moved.vertices) vtx += t;
  const object::ObjectModel moved_model = object::buildObjectModel(moved, "moved", cylinderOptions());
  ASSERT_EQ(moved_model.samples.size(), cylinder().samples.size());
  const generate::PoseEvaluator ev_moved(moved_model, test::dlrHand(), coarse(1));
  auto sm = ev_moved.makeScratch();
  same = 0;
  for (std::size_t i = 0; i < m.poses.size() && i < 400; i += 20) {
    const Eigen::Vector3d p = m.poses[i].position.cast<double>() + Eigen::Vector3d(0.002, -0.001, 0.0015);
    const Eigen::Quaterniond q = tilted(m.poses[i].orientation.cast<double>(), 0.01);
    map::PoseRecord a, b;
    ev.preparePose(*sc, p, q);
    ev_moved.preparePose(*sm, p + t, q);
    const generate::PoseStatus sa = ev.evaluatePose(*sc, &a, nullptr), sb = ev_moved.evaluatePose(*sm, &b, nullptr);
    ASSERT_EQ(sa, sb) << "pose " << i;
    if (sa != generate::PoseStatus::Valid) continue;
    EXPECT_EQ(a.contacts, b.contacts) << "pose " << i;
    EXPECT_NEAR(a.epsilon, b.epsilon, 1e-5 * a.epsilon) << "pose " << i;
    ++same;
  }
  EXPECT_GT(same, 5u);
}

// A bad pose is refused with an InputError, and a scratch prepared for one entry point is refused
// by the other.
TEST(Generate, AnyPoseRefusesBadPosesAndTheWrongEntryPoint) {
  const generate::PoseEvaluator ev(cylinder(), test::dlrHand(), coarse(1));
  auto sc = ev.makeScratch();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_MSG(ev.preparePose(*sc, Eigen::Vector3d(0, nan, 0), Eigen::Quaterniond::Identity()), InputError,
                   "the hand position must be finite");
  EXPECT_THROW_MSG(ev.preparePose(*sc, Eigen::Vector3d::Zero(), Eigen::Quaterniond(1, 0.1, 0, 0)), InputError,
                   "must be a unit quaternion");
  EXPECT_THROW_MSG(ev.preparePose(*sc, Eigen::Vector3d::Zero(), Eigen::Quaterniond(nan, 0, 0, 0)), InputError,
                   "must be a unit quaternion");
  ev.preparePose(*sc, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  EXPECT_THROW((void)ev.evaluate(*sc, 0, nullptr), std::logic_error);
  ASSERT_TRUE(ev.prepareVoxel(*sc, ev.nearVoxels()[ev.nearVoxels().size() / 2]));
  EXPECT_THROW((void)ev.evaluatePose(*sc, nullptr), std::logic_error);
}
