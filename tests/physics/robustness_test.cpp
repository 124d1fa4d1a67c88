// Robustness: K executions of a stored grasp from perturbed hand poses (include/graspmap/physics/robustness.hpp).
#include "graspmap/physics/robustness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "graspmap/core/error.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

namespace graspmap::physics {
namespace {

const hand::HandModel& hand() {
  static const hand::HandModel h = test::dlrHand();
  return h;
}
const Scene& cylinderScene() {
  static const ObjectBody b = makeObjectBody(io::loadObject(test::sourceDir() + "/meshes/cylinder_study.obj", {}), {});
  static const Scene s(hand(), b, {});
  return s;
}
const map::GraspMap& cylinderMap() {
  static const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  return m;
}
std::size_t bestCylinderPose() {
  const auto& p = cylinderMap().poses;
  std::size_t best = 0;
  for (std::size_t i = 0; i < p.size(); ++i) best = p[i].epsilon > p[best].epsilon ? i : best;
  return best;
}

TEST(Robustness, DrawsAreDeterministicBoundedAndUniformInTheBall) {
  RobustnessOptions o;  // 2 mm, 3 deg
  const int n = 20000;
  int inner = 0;
  double angle_sum = 0.0;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero(), t_sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Perturbation p = drawPerturbation(o, static_cast<std::size_t>(k / 8), k % 8);
    ASSERT_LE(p.translation.norm(), o.max_translation * (1 + 1e-12));
    ASSERT_NEAR(p.axis.norm(), 1.0, 1e-12);
    ASSERT_GE(p.angle, 0.0);
    ASSERT_LE(p.angle, o.max_rotation);
    inner += p.translation.norm() <= 0.5 * o.max_translation ? 1 : 0;
    angle_sum += p.angle;
    axis_sum += p.axis;
    t_sum += p.translation;
  }
  // Uniform in the ball: P(|t| <= R/2) = 1/8 (sigma 0.0023 at n = 20000); uniform angle: mean max/2;
  // isotropic axis and translation: means near zero.
  EXPECT_NEAR(static_cast<double>(inner) / n, 0.125, 0.01);
  EXPECT_NEAR(angle_sum / n, 0.5 * o.max_rotation, 0.02 * o.max_rotation);
  EXPECT_LT((axis_sum / n).norm(), 0.03);
  EXPECT_LT((t_sum / n).norm(), 0.03 * o.max_translation);
  // A function of (seed, pose, trial) only.
  const Perturbation a = drawPerturbation(o, 41, 3), b = drawPerturbation(o, 41, 3);
  EXPECT_EQ(a.translation, b.translation);
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.angle, b.angle);
  EXPECT_NE(drawPerturbation(o, 41, 4).translation, a.translation);
  EXPECT_NE(drawPerturbation(o, 42, 3).translation, a.translation);
  RobustnessOptions other = o;
  other.seed = 2;
  EXPECT_NE(drawPerturbation(other, 41, 3).translation, a.translation);
}

TEST(Robustness, PerturbedPoseTurnsAboutTheTcpAndKeepsTheSqueezeInTheHandFrame) {
  const GraspPose pose = graspPoseFromMap(hand(), cylinderMap(), bestCylinderPose());
  Perturbation p;
  p.translation = {0.001, -0.0015, 0.0005};
  p.axis = Eigen::Vector3d(1, 2, -2).normalized();
  p.angle = 0.05;
  const GraspPose moved = perturbedPose(pose, hand().tcp, p);
  EXPECT_FALSE(moved.gate_goal);
  EXPECT_TRUE(pose.gate_goal);
  // The TCP moves by the translation only; the hand turns by the angle about the axis.
  EXPECT_LT(((moved.hand_pose * hand().tcp) - (pose.hand_pose * hand().tcp) - p.translation).norm(), 1e-15);
  const Eigen::AngleAxisd turn(moved.hand_pose.linear() * pose.hand_pose.linear().transpose());
  EXPECT_NEAR(turn.angle(), p.angle, 1e-12);
  EXPECT_LT((turn.axis() - p.axis).norm(), 1e-9);
  // The normals in the hand frame, which set the squeeze and the back-off, are the stored ones.
  for (std::size_t f = 0; f < pose.contact_normal.size(); ++f) {
    const Eigen::Vector3d before = pose.hand_pose.linear().transpose() * pose.contact_normal[f];
    const Eigen::Vector3d after = moved.hand_pose.linear().transpose() * moved.contact_normal[f];
    EXPECT_LT((before - after).norm(), 1e-12) << f;
    EXPECT_EQ(moved.q_goal[f], pose.q_goal[f]);
  }
  // No error: the same pose.
  const GraspPose same = perturbedPose(pose, hand().tcp, Perturbation{});
  EXPECT_LT((same.hand_pose.matrix() - pose.hand_pose.matrix()).norm(), 1e-15);
}

TEST(Robustness, NoPerturbationRepeatsTheStoredVerdictAndOpenedFingersHoldInNoTrial) {
  RobustnessOptions none;
  none.trials = 2;
  none.max_translation = 0.0;
  none.max_rotation = 0.0;
  const std::size_t best = bestCylinderPose();
  const GraspPose pose = graspPoseFromMap(hand(), cylinderMap(), best);
  const GraspCheckResult stored = checkGrasp(cylinderScene(), pose);
  ASSERT_TRUE(stored.pass) << stored.reason;
  // The control that must fail: every closing finger's flexions opened by 0.1 rad.
  GraspPose opened = pose;
  for (std::size_t f = 0; f < opened.q_goal.size(); ++f) {
    if (!opened.closes[f]) continue;
    for (Eigen::Index k = 1; k < opened.q_goal[f].size(); ++k)
      opened.q_goal[f][k] = std::max(hand().fingers[f].lowerLimits()[k], opened.q_goal[f][k] - 0.1);
  }
  const auto r = checkRobustness(cylinderScene(), {pose, opened}, {best, best}, none, 2);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].trials, 2);
  EXPECT_EQ(r[0].held, 2);
  EXPECT_EQ(r[0].steps, 2 * stored.steps);  // the same run twice
  EXPECT_DOUBLE_EQ(r[0].fraction(), 1.0);
  EXPECT_EQ(r[1].held, 0);
  for (const Failure f : r[1].failures) EXPECT_TRUE(f == Failure::Moved || f == Failure::Turned) << toString(f);
}

TEST(Robustness, PerturbedExecutionsAreTheSameForAnyThreadCount) {
  RobustnessOptions o;
  o.trials = 3;
  std::vector<GraspPose> poses;
  std::vector<std::size_t> ids{bestCylinderPose(), 17};
  for (const std::size_t i : ids) poses.push_back(graspPoseFromMap(hand(), cylinderMap(), i));
  std::size_t calls = 0;
  const auto one = checkRobustness(cylinderScene(), poses, ids, o, 1, [&](std::size_t, std::size_t total) {
    ++calls;
    EXPECT_EQ(total, 6u);
  });
  EXPECT_EQ(calls, 6u);
  const auto two = checkRobustness(cylinderScene(), poses, ids, o, 2);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(one[i].held, two[i].held) << i;
    EXPECT_EQ(one[i].failures, two[i].failures) << i;
    EXPECT_EQ(one[i].steps, two[i].steps) << i;
  }
  // Each trial is the check of its own perturbed pose.
  const GraspCheckResult t1 =
      checkGrasp(cylinderScene(), perturbedPose(poses[1], hand().tcp, drawPerturbation(o, ids[1], 1)));
  EXPECT_EQ(one[1].failures[1], t1.failure);
}

TEST(Robustness, OptionsAreValidated) {
  RobustnessOptions o;
  o.trials = 0;
  EXPECT_THROW_MSG(o.validate(), InputError, "--robustness-trials = 0: must be 1 to 255");
  o.trials = 256;
  EXPECT_THROW_MSG(o.validate(), InputError, "--robustness-trials = 256: must be 1 to 255");
  o = {};
  o.max_translation = std::nan("");
  EXPECT_THROW_MSG(o.validate(), InputError, "--perturb-position = nan: must be 0 to 0.05 m");
  o = {};
  o.max_rotation = -0.1;
  EXPECT_THROW_MSG(o.validate(), InputError, "--perturb-angle");
  EXPECT_THROW_MSG((void)checkRobustness(cylinderScene(), {}, {1}, {}, 1), std::logic_error, "one pose index per pose");
}

}  // namespace
}  // namespace graspmap::physics
