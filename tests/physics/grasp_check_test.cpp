// MJCF generation and the MuJoCo protocol (include/graspmap/physics/grasp_check.hpp).
#include "graspmap/physics/grasp_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "graspmap/core/error.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/mesh.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

namespace graspmap::physics {
namespace {

const hand::HandModel& hand() {
  static const hand::HandModel h = test::dlrHand();
  return h;
}
const ObjectBody& cylinderBody() {
  static const ObjectBody b = makeObjectBody(io::loadObject(test::sourceDir() + "/meshes/cylinder_study.obj", {}), {});
  return b;
}
const Scene& cylinderScene() {
  static const Scene s(hand(), cylinderBody(), {});
  return s;
}
const map::GraspMap& cylinderMap() {
  static const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  return m;
}

/// All fingers at 0 (open), closing without contact normals (no approach, no squeeze), hand frame at
/// `position` (identity rotation).
GraspPose openHandAt(const Eigen::Vector3d& position) {
  GraspPose p;
  p.hand_pose.translation() = position;
  for (const auto& f : hand().fingers) {
    p.q_goal.push_back(Eigen::VectorXd::Zero(f.dofs()));
    p.closes.push_back(true);
    p.contact_normal.push_back(Eigen::Vector3d::Zero());
  }
  return p;
}

/// The pose of highest epsilon of the study cylinder's map.
std::size_t bestCylinderPose() {
  std::size_t best = 0;
  for (std::size_t i = 0; i < cylinderMap().poses.size(); ++i) {
    if (cylinderMap().poses[i].epsilon > cylinderMap().poses[best].epsilon) best = i;
  }
  return best;
}

void expectSameResult(const GraspCheckResult& a, const GraspCheckResult& b) {
  EXPECT_EQ(a.pass, b.pass);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.penetration_start, b.penetration_start);
  EXPECT_EQ(a.penetration_goal, b.penetration_goal);
  EXPECT_EQ(a.closing_displacement, b.closing_displacement);
  EXPECT_EQ(a.closing_rotation, b.closing_rotation);
  EXPECT_EQ(a.contacts_closed, b.contacts_closed);
  EXPECT_EQ(a.steps, b.steps);
  for (std::size_t d = 0; d < 6; ++d) {
    EXPECT_EQ(a.pushes[d].max_displacement, b.pushes[d].max_displacement) << d;
    EXPECT_EQ(a.pushes[d].max_rotation, b.pushes[d].max_rotation) << d;
    EXPECT_EQ(a.pushes[d].settle_time, b.pushes[d].settle_time) << d;
  }
}

TEST(Mjcf, LoadsInMuJoCoWithTheExpectedCounts) {
  const std::string xml = buildMjcf(hand(), cylinderBody(), openHandAt({0.0, 0.0, -0.3}), {});
  const MjcfSummary s = inspectMjcf(xml);
  ASSERT_EQ(s.error, "");
  // world, object, its blocks, hand, and per finger its base and one body per joint (5 x 4 joints).
  EXPECT_EQ(s.bodies, 3 + static_cast<int>(cylinderBody().decomposition.blocks) + 5 * (1 + 4));
  EXPECT_EQ(s.joints, 1 + 5 * 4);  // free joint + hinges
  EXPECT_EQ(s.actuators, 5 * 3);   // abduction, proximal, middle per finger
  EXPECT_EQ(s.equalities, 5);      // distal = middle
  EXPECT_EQ(s.mocap, 1);           // the hand
  EXPECT_EQ(s.keyframes, 1);       // "start"
  EXPECT_GT(s.excludes, 0);        // neighbouring blocks
  // geoms: the boxes, the palm box, per finger four capsules and the tip sphere.
  EXPECT_EQ(s.geoms, static_cast<int>(cylinderBody().decomposition.boxes.size()) + 1 + 5 * 5);
  // Mass: density * volume of the mesh (a cylinder of radius 40 mm, height 120 mm, 500 kg/m^3).
  EXPECT_NEAR(s.object_mass, cylinderBody().mass, 1e-12);
  EXPECT_NEAR(cylinderBody().mass, 500.0 * M_PI * 0.04 * 0.04 * 0.12, 0.01 * cylinderBody().mass);
  EXPECT_NEAR(cylinderScene().objectMass(), cylinderBody().mass, 1e-12);
}

TEST(Mjcf, MuJoCoErrorsAreReported) {
  std::string xml = buildMjcf(hand(), cylinderBody(), openHandAt({0.0, 0.0, -0.3}), {});
  xml.replace(xml.find("<worldbody>"), 11, "<worldbodyy>");
  EXPECT_NE(inspectMjcf(xml).error, "");
  EXPECT_THROW_MSG((void)Scene::fromMjcf(xml, hand(), {}), InputError, "MuJoCo refused the scene");
}

TEST(Physics, OptionsAreValidated) {
  PhysicsOptions o;
  o.density = 0.0;
  EXPECT_THROW_MSG(o.validate(), InputError, "physics.density = 0");
  o = {};
  o.mu = -0.5;
  EXPECT_THROW_MSG(o.validate(), InputError, "physics.mu");
  o = {};
  o.contact_timeconst = 0.003;  // < 2 * 0.002
  EXPECT_THROW_MSG(o.validate(), InputError, "physics.contact_timeconst = 0.003: must be >= 2 * physics.timestep");
  o = {};
  o.solimp = {0.99, 0.9, 0.001};
  EXPECT_THROW_MSG(o.validate(), InputError, "physics.solimp");
}

// Nothing holds the object: a constant force F = 10 m through the centre of mass moves it by
// a t^2 / 2 with a = 10 m/s^2 until it has gone 5 cm. Semi-implicit Euler, positions read one step
// behind the integration: after n steps x = a dt^2 n (n - 1) / 2, first >= 0.05 m at n = 51
// (51 * 50 = 2550 >= 0.05 * 2 / (10 * 0.002^2) = 2500): x = 0.051 m, t = 0.102 s, no rotation.
TEST(Physics, UnheldObjectDriftsAtForceOverMassUntilTheLimit) {
  const ObjectBody sphere = makeObjectBody(io::loadObject(test::sourceDir() + "/meshes/sphere_40mm.obj", {}), {});
  const Scene scene(hand(), sphere, {});
  const GraspPose far = openHandAt({30.0, 30.0, 30.0});
  const GraspCheckResult r = checkGrasp(scene, far);
  EXPECT_TRUE(r.simulated);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.failure, Failure::Moved);
  EXPECT_EQ(r.failure_direction, 0);
  EXPECT_EQ(r.contacts_closed, 0);
  EXPECT_EQ(r.closing_displacement, 0.0);
  for (const PushResult& p : r.pushes) {
    EXPECT_TRUE(p.failed);
    EXPECT_NEAR(p.max_displacement, 0.051, 1e-9);
    EXPECT_NEAR(p.settle_time, 0.102, 1e-12);
    EXPECT_LT(p.max_rotation, 1e-9);
  }
  EXPECT_EQ(r.reason, "moved 0.0510 m under the push along +x (limit 0.050 m)");
}

TEST(Physics, DeepPenetrationAtTheStartIsAFailureWithThatReason) {
  // The open hand's palm box in the middle of the cylinder.
  const GraspPose inside = openHandAt({-0.012, 0.0, -0.047});
  const GraspCheckResult r = checkGrasp(cylinderScene(), inside);
  EXPECT_FALSE(r.pass);
  EXPECT_FALSE(r.simulated);
  EXPECT_EQ(r.failure, Failure::PenetrationStart);
  EXPECT_GT(r.penetration_start, 0.01);
  EXPECT_EQ(r.steps, 0);
  EXPECT_NE(r.reason.find("penetration"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("at the start"), std::string::npos) << r.reason;
}

TEST(Physics, BestStoredCylinderGraspHoldsAndIsDeterministic) {
  const GraspPose pose = graspPoseFromMap(hand(), cylinderMap(), bestCylinderPose());
  const GraspCheckResult a = checkGrasp(cylinderScene(), pose);
  Workspace w(cylinderScene());
  const GraspCheckResult b = checkGrasp(cylinderScene(), w, pose);
  const GraspCheckResult c = checkGrasp(cylinderScene(), w, pose);  // a reused workspace
  EXPECT_TRUE(a.simulated);
  // The generator keeps the hand out of the object at q_goal: no more than the voxel bound here.
  EXPECT_LT(a.penetration_goal, 0.002);
  EXPECT_GE(a.contacts_closed, 3);
  EXPECT_TRUE(a.pass) << a.reason;
  EXPECT_LT(a.worstDisplacement(), 0.005);
  EXPECT_LT(a.worstRotation(), 3.0 * M_PI / 180.0);
  for (const PushResult& p : a.pushes) {
    EXPECT_TRUE(p.settled);
    EXPECT_LT(p.settle_time, 0.5);
  }
  expectSameResult(a, b);
  expectSameResult(a, c);
}

TEST(Physics, SceneFromTheWrittenMjcfGivesTheSameResult) {
  // The MJCF a user loads (hand placed at the pose, keyframe "start") is the simulated scene. The
  // run compiles the scene once with the hand elsewhere and moves the mocap body: compile-time
  // constants computed at the compiled hand pose (MuJoCo's body_invweight0) differ in the last bits,
  // which the 700 steps amplify to ~1e-9 m.
  const GraspPose pose = graspPoseFromMap(hand(), cylinderMap(), bestCylinderPose());
  const Scene written = Scene::fromMjcf(buildMjcf(hand(), cylinderBody(), pose, {}), hand(), {});
  const GraspCheckResult a = checkGrasp(written, pose), b = checkGrasp(cylinderScene(), pose);
  EXPECT_EQ(a.pass, b.pass);
  EXPECT_EQ(a.contacts_closed, b.contacts_closed);
  EXPECT_NEAR(a.closing_displacement, b.closing_displacement, 1e-6);
  for (std::size_t d = 0; d < 6; ++d) {
    EXPECT_NEAR(a.pushes[d].max_displacement, b.pushes[d].max_displacement, 1e-6) << d;
    EXPECT_NEAR(a.pushes[d].max_rotation, b.pushes[d].max_rotation, 1e-5) << d;
  }
}

TEST(Physics, MidphaseFilterChangesNothingButTheTime) {
  PhysicsOptions off;
  off.midphase_filter = false;
  const Scene plain(hand(), cylinderBody(), off);
  for (const std::size_t i : {bestCylinderPose(), std::size_t{17}}) {
    const GraspPose pose = graspPoseFromMap(hand(), cylinderMap(), i);
    Trajectory ta, tb;
    const GraspCheckResult a = checkGrasp(cylinderScene(), pose, &ta);
    const GraspCheckResult b = checkGrasp(plain, pose, &tb);
    expectSameResult(a, b);
    ASSERT_EQ(ta.samples.size(), tb.samples.size());
    for (std::size_t k = 0; k < ta.samples.size(); k += 97) {
      EXPECT_EQ(ta.samples[k].object_position, tb.samples[k].object_position) << k;
      EXPECT_EQ(ta.samples[k].q, tb.samples[k].q) << k;
    }
  }
}

TEST(Physics, ResultsAreTheSameForAnyThreadCount) {
  std::vector<GraspPose> poses;
  for (const std::size_t i :
       {std::size_t{17}, bestCylinderPose(), std::size_t{835}, std::size_t{1434}, std::size_t{5320}}) {
    poses.push_back(graspPoseFromMap(hand(), cylinderMap(), i));
  }
  std::size_t calls = 0;
  const auto one = checkGrasps(cylinderScene(), poses, 1, [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(total, poses.size());
    EXPECT_LE(done, total);
  });
  EXPECT_EQ(calls, poses.size());
  const auto two = checkGrasps(cylinderScene(), poses, 2);
  const auto three = checkGrasps(cylinderScene(), poses, 3);
  ASSERT_EQ(one.size(), poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    expectSameResult(one[k], two[k]);
    expectSameResult(one[k], three[k]);
    expectSameResult(one[k], checkGrasp(cylinderScene(), poses[k]));
  }
  EXPECT_THROW_MSG((void)checkGrasps(cylinderScene(), poses, 0), InputError, "--threads = 0");
}

TEST(Physics, TrajectoryRecordsEveryPhaseForReplay) {
  const GraspPose pose = graspPoseFromMap(hand(), cylinderMap(), bestCylinderPose());
  Trajectory t;
  const GraspCheckResult r = checkGrasp(cylinderScene(), pose, &t);
  ASSERT_EQ(t.joint_names.size(), 20u);
  EXPECT_EQ(t.joint_names.front(), "thumb_abduction");
  // The start sample, then one sample per step.
  ASSERT_EQ(static_cast<long>(t.samples.size()), r.steps + 1);
  EXPECT_EQ(t.samples.front().phase, "start");
  EXPECT_EQ(t.samples.front().object_position, Eigen::Vector3d::Zero());
  std::vector<std::string> phases;
  for (const auto& s : t.samples) {
    if (phases.empty() || phases.back() != s.phase) phases.push_back(s.phase);
  }
  EXPECT_EQ(phases, (std::vector<std::string>{"start", "close", "squeeze", "settle", "push+x", "push-x", "push+y",
                                              "push-y", "push+z", "push-z"}));
  const std::string csv = trajectoryCsv(t);
  EXPECT_EQ(
      csv.rfind(
          "phase,time,object_x,object_y,object_z,object_qw,object_qx,object_qy,object_qz,contacts,thumb_abduction,", 0),
      0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), t.samples.size() + 1);
}

// ---- Box pinch between thumb and index (issue 11's tests) --------------------------------------

/// A 40 mm cube (1000 kg/m^3: 64 g, push 0.64 N) pinched between the thumb and the index fingertips
/// on the centres of its -x and +x faces: joint values found by a grid search and IK (the fingertip
/// centres 40 mm + 2 fingertip radii apart); the hand placed so that the tips lie on the x axis
/// of the box, its z axis as close to the hand's z as possible. Squeeze 2 N per finger: friction can
/// hold mu * 2 * 2 N = 2 N at mu = 0.5 (3 x the push) but 0.2 N at mu = 0.05 (a third of it).
struct Pinch {
  ObjectBody body;
  GraspPose pose;
  PhysicsOptions options;
};
Pinch boxPinch(bool thumb_closes = true) {
  Pinch p;
  p.options.density = 1000.0;
  p.options.squeeze_force = 2.0;
  const double w = 0.04;
  p.body = makeObjectBody(object::buildObjectModel(object::makeBox({w, w, w}), "box40", {}), p.options);
  const int th = hand().fingerIndex("thumb"), ix = hand().fingerIndex("index");
  Eigen::VectorXd q_th(3), q_ix(3);
  q_th << -0.23683914719589097, 0.0080967080063312543, 0.19877491078038781;
  q_ix << -0.17453292520000002, 0.43633231300000003, 0.17453292519999999;
  const Eigen::Vector3d t_th = hand::fingertipPosition(hand().fingers[static_cast<std::size_t>(th)], q_th);
  const Eigen::Vector3d t_ix = hand::fingertipPosition(hand().fingers[static_cast<std::size_t>(ix)], q_ix);
  EXPECT_NEAR((t_ix - t_th).norm(), w + 2.0 * hand().fingertip_radius, 1e-7);
  const Eigen::Vector3d x = (t_ix - t_th).normalized();
  const Eigen::Vector3d z = (Eigen::Vector3d::UnitZ() - x * x.z()).normalized();
  Eigen::Isometry3d box_in_hand = Eigen::Isometry3d::Identity();
  box_in_hand.linear() << x, z.cross(x), z;
  box_in_hand.translation() = 0.5 * (t_th + t_ix);
  p.pose.hand_pose = box_in_hand.inverse();
  for (const auto& f : hand().fingers) {
    p.pose.q_goal.push_back(f.restConfiguration());
    p.pose.closes.push_back(false);
    p.pose.contact_normal.push_back(Eigen::Vector3d::Zero());
  }
  p.pose.q_goal[static_cast<std::size_t>(ix)] = q_ix;
  p.pose.closes[static_cast<std::size_t>(ix)] = true;
  p.pose.contact_normal[static_cast<std::size_t>(ix)] = Eigen::Vector3d::UnitX();
  if (thumb_closes) {
    p.pose.q_goal[static_cast<std::size_t>(th)] = q_th;
    p.pose.closes[static_cast<std::size_t>(th)] = true;
    p.pose.contact_normal[static_cast<std::size_t>(th)] = -Eigen::Vector3d::UnitX();
  }
  return p;
}

TEST(Physics, BoxPinchHoldsAtMu05) {
  const Pinch p = boxPinch();
  const GraspCheckResult r = checkGrasp(Scene(hand(), p.body, p.options), p.pose);
  EXPECT_TRUE(r.simulated);
  EXPECT_LT(r.penetration_goal, 1e-4);  // the fingertips touch the faces at q_goal
  EXPECT_GE(r.contacts_closed, 2);
  EXPECT_TRUE(r.pass) << r.reason;
  EXPECT_LT(r.worstDisplacement(), 0.002);
  EXPECT_LT(r.worstRotation(), 3.0 * M_PI / 180.0);
}

TEST(Physics, BoxPinchSlipsAtMu005) {
  Pinch p = boxPinch();
  p.options.mu = 0.05;
  const GraspCheckResult r = checkGrasp(Scene(hand(), p.body, p.options), p.pose);
  EXPECT_TRUE(r.simulated);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.failure, Failure::Moved);
  // Along the pinch axis (+-x) the normal forces hold; across it (y, z) friction gives way.
  EXPECT_LT(r.pushes[0].max_displacement, 0.002);
  EXPECT_LT(r.pushes[1].max_displacement, 0.002);
  for (std::size_t d = 2; d < 6; ++d) {
    EXPECT_TRUE(r.pushes[d].failed) << d;
    EXPECT_GE(r.pushes[d].max_displacement, 0.05) << d;
  }
}

TEST(Physics, ContactsOnOneSideOnlyFail) {
  // Only the index closes: it pushes the box away and nothing opposes it.
  const Pinch p = boxPinch(/*thumb_closes=*/false);
  const GraspCheckResult r = checkGrasp(Scene(hand(), p.body, p.options), p.pose);
  EXPECT_TRUE(r.simulated);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.failure, Failure::Moved);
  EXPECT_GT(r.closing_displacement, 0.005);  // shoved while the finger closed
}

TEST(Physics, TorqueTestIsReportedApartFromThePassVerdict) {
  // Two fingertip contacts resist a torque about the pinch axis only by torsional friction
  // (0.005 m * 2 N = 0.01 N m), far below 10 m L = 10 * 0.064 * 0.0346 = 0.022 N m: the box turns
  // about x (and about nothing else more than the limit).
  Pinch p = boxPinch();
  p.options.torque_test = true;
  const GraspCheckResult r = checkGrasp(Scene(hand(), p.body, p.options), p.pose);
  EXPECT_TRUE(r.pass) << r.reason;
  EXPECT_TRUE(r.torque_tested);
  EXPECT_FALSE(r.torque_pass);
  EXPECT_EQ(r.torque_failure, Failure::TurnedByTorque);
  EXPECT_TRUE(r.torques[0].failed);
  EXPECT_TRUE(r.torques[1].failed);
  EXPECT_NE(r.torque_reason.find("under the torque about"), std::string::npos) << r.torque_reason;
}

TEST(Physics, FailureNamesAreTheResultsFileCodes) {
  EXPECT_STREQ(toString(Failure::None), "none");
  EXPECT_STREQ(toString(Failure::PenetrationStart), "penetration at the start");
  EXPECT_STREQ(toString(Failure::BuffersFull), "contact buffers full");
  EXPECT_STREQ(toString(Failure::Moved), "moved under a push");
  EXPECT_STREQ(toString(Failure::TurnedByTorque), "turned under a torque");
  EXPECT_EQ(static_cast<int>(Failure::TurnedByTorque), 8);
}

TEST(Physics, PoseRecordSizesAreChecked) {
  map::GraspMap m = cylinderMap();
  m.poses[0].q_goal.pop_back();
  EXPECT_THROW_MSG((void)graspPoseFromMap(hand(), m, 0), InputError, "q_goal holds");
  m.fingers[0] = "pinky";
  EXPECT_THROW_MSG((void)graspPoseFromMap(hand(), m, 1), InputError, "not a finger");
  EXPECT_THROW_MSG((void)graspPoseFromMap(hand(), cylinderMap(), cylinderMap().poses.size()), InputError,
                   "out of range");
  GraspPose bad = openHandAt({0, 0, 1});
  bad.q_goal.pop_back();
  EXPECT_THROW_MSG((void)checkGrasp(cylinderScene(), bad), InputError, "the grasp pose has 4 fingers");
}

}  // namespace
}  // namespace graspmap::physics
