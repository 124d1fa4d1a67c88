// MJCF generation and the MuJoCo protocol (include/graspmap/physics/grasp_check.hpp).
#include "graspmap/physics/grasp_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "graspmap/core/error.hpp"
#include "graspmap/io/hand_yaml.hpp"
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
const ObjectBody& cylinderBody() {
  static const ObjectBody b = makeObjectBody(io::loadObject(test::sourceDir() + "/meshes/cylinder_study.obj", {}), {});
  return b;
}
const map::GraspMap& cylinderMap() {
  static const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  return m;
}

/// All fingers open (actuated joints at 0), hand frame at `position` (identity rotation).
GraspPose openHandAt(const Eigen::Vector3d& position) {
  GraspPose p;
  p.hand_pose.translation() = position;
  for (const auto& f : hand().fingers) {
    p.q_goal.push_back(Eigen::VectorXd::Zero(f.dofs()));
    p.closes.push_back(true);
  }
  return p;
}

GraspPose storedPose(std::size_t i) {
  const map::PoseRecord& r = cylinderMap().poses[i];
  return graspPoseFromRecord(hand(), cylinderMap().fingers, r.orientation.cast<double>(), r.position.cast<double>(),
                             r.q_goal);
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
  // geoms: the boxes, the palm box, per finger four capsules and the tip sphere.
  EXPECT_EQ(s.geoms, static_cast<int>(cylinderBody().decomposition.boxes.size()) + 1 + 5 * 5);
  // Mass: density * volume of the mesh (a cylinder of radius 40 mm, height 120 mm, 500 kg/m^3).
  EXPECT_NEAR(s.object_mass, cylinderBody().mass, 1e-12);
  EXPECT_NEAR(cylinderBody().mass, 500.0 * M_PI * 0.04 * 0.04 * 0.12, 0.01 * cylinderBody().mass);
}

TEST(Mjcf, MuJoCoErrorsAreReported) {
  std::string xml = buildMjcf(hand(), cylinderBody(), openHandAt({0.0, 0.0, -0.3}), {});
  xml.replace(xml.find("<worldbody>"), 11, "<worldbodyy>");
  EXPECT_NE(inspectMjcf(xml).error, "");
  EXPECT_THROW_MSG((void)checkGrasp(xml, hand(), openHandAt({0, 0, -0.3}), {}), InputError, "MuJoCo refused");
}

TEST(Physics, OptionsAreValidated) {
  PhysicsOptions o;
  o.density = 0.0;
  EXPECT_THROW_MSG(o.validate(), InputError, "physics.density = 0");
  o.density = 500.0;
  o.mu = -0.5;
  EXPECT_THROW_MSG(o.validate(), InputError, "physics.mu");
}

// Nothing holds the object: a constant force F = 10 m through the centre of mass moves it by
// a t^2 / 2 = 10 * 2^2 / 2 = 20 m in 2 s, without turning (semi-implicit Euler, positions read one
// step behind the integration: a dt^2 n (n - 1) / 2 = a t^2 / 2 * (1 - dt / t)).
TEST(Physics, UnheldObjectDriftsAtForceOverMass) {
  const ObjectBody sphere = makeObjectBody(io::loadObject(test::sourceDir() + "/meshes/sphere_40mm.obj", {}), {});
  const GraspPose far = openHandAt({30.0, 30.0, 30.0});  // > 40 m from every push path
  PhysicsOptions o;
  const GraspCheckResult r = checkGrasp(buildMjcf(hand(), sphere, far, o), hand(), far, o);
  EXPECT_TRUE(r.simulated);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.contacts_closed, 0);
  EXPECT_EQ(r.closing_displacement, 0.0);
  const double expected = 0.5 * o.force_per_kg * o.push_time * o.push_time * (1.0 - o.timestep / o.push_time);
  for (const PushResult& p : r.pushes) {
    EXPECT_NEAR(p.max_displacement, expected, 1e-6 * expected);
    EXPECT_LT(p.max_rotation, 1e-6);
  }
  EXPECT_NE(r.failure.find("moved 19.9800 m under the push along +x"), std::string::npos) << r.failure;
}

TEST(Physics, DeepPenetrationAtTheStartIsAFailureWithThatReason) {
  // The open hand's palm box in the middle of the cylinder.
  const GraspPose inside = openHandAt({-0.012, 0.0, -0.047});
  const GraspCheckResult r = checkGrasp(buildMjcf(hand(), cylinderBody(), inside, {}), hand(), inside, {});
  EXPECT_FALSE(r.pass);
  EXPECT_FALSE(r.simulated);
  EXPECT_GT(r.penetration_open, 0.01);
  EXPECT_NE(r.failure.find("penetration"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("with the hand open"), std::string::npos) << r.failure;
}

TEST(Physics, StoredPoseFromTheMapIsDeterministic) {
  // The pose of highest epsilon of the study cylinder's map.
  std::size_t best = 0;
  for (std::size_t i = 0; i < cylinderMap().poses.size(); ++i) {
    if (cylinderMap().poses[i].epsilon > cylinderMap().poses[best].epsilon) best = i;
  }
  const GraspPose pose = storedPose(best);
  const std::string xml = buildMjcf(hand(), cylinderBody(), pose, {});
  EXPECT_EQ(buildMjcf(hand(), cylinderBody(), pose, {}), xml);
  const GraspCheckResult a = checkGrasp(xml, hand(), pose, {});
  const GraspCheckResult b = checkGrasp(xml, hand(), pose, {});
  EXPECT_TRUE(a.simulated);
  // The generator keeps the hand out of the object at q_goal: no more than the voxel bound here.
  EXPECT_LT(a.penetration_goal, 0.002);
  EXPECT_GT(a.contacts_closed, 0);
  EXPECT_EQ(a.pass, b.pass);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.closing_displacement, b.closing_displacement);
  for (std::size_t d = 0; d < 6; ++d) {
    EXPECT_EQ(a.pushes[d].max_displacement, b.pushes[d].max_displacement);
    EXPECT_EQ(a.pushes[d].max_rotation, b.pushes[d].max_rotation);
  }
}

TEST(Physics, PoseRecordSizesAreChecked) {
  const map::PoseRecord& r = cylinderMap().poses[0];
  std::vector<float> q = r.q_goal;
  q.pop_back();
  EXPECT_THROW_MSG((void)graspPoseFromRecord(hand(), cylinderMap().fingers, r.orientation.cast<double>(),
                                             r.position.cast<double>(), q),
                   InputError, "q_goal holds");
  EXPECT_THROW_MSG(
      (void)graspPoseFromRecord(hand(), {"pinky"}, r.orientation.cast<double>(), r.position.cast<double>(), r.q_goal),
      InputError, "not a finger");
}

}  // namespace
}  // namespace graspmap::physics
