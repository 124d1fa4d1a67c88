#include "graspmap/io/hand_yaml.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using graspmap::InputError;
using graspmap::io::parseHandYaml;

namespace {
const char* kMinimal = R"(name: test
fingertip_radius: 0.01
fingers:
  - name: f
    base: {xyz: [0, 0, 0.1]}
    joints:
      - {name: a, axis: [0, 0, 1], limits: [-0.5, 0.5]}
      - {name: b, origin: {xyz: [0.05, 0, 0]}, limits: [0, 1]}
      - {name: c, origin: {xyz: [0.03, 0, 0]}, coupling: {joint: b, ratio: 0.5}}
    tip: [0.02, 0, 0]
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}
}  // namespace

TEST(HandYaml, AMinimalHandParsesWithItsCouplingAndLimits) {
  const auto h = parseHandYaml(kMinimal, "mini.yaml");
  ASSERT_EQ(h.fingers.size(), 1u);
  const auto& f = h.fingers[0];
  EXPECT_EQ(f.dofs(), 2);
  EXPECT_EQ(f.joints[2].coupled_to, 1);
  EXPECT_DOUBLE_EQ(f.joints[2].upper, 0.5);
  EXPECT_DOUBLE_EQ(f.base.translation().z(), 0.1);
}

TEST(HandYaml, ShippedDlrHandLoads) {
  const auto h = graspmap::io::loadHandYaml(graspmap::test::sourceDir() + "/config/hands/dlr_hit_ii.yaml");
  EXPECT_EQ(h.fingers.size(), 5u);
  for (const auto& f : h.fingers) {
    EXPECT_EQ(f.dofs(), 3);
    EXPECT_EQ(f.joints.size(), 4u);
    EXPECT_NEAR(f.joints[0].upper, 15.0 * std::numbers::pi / 180.0, 1e-9);
    EXPECT_NEAR(f.joints[1].upper, 85.0 * std::numbers::pi / 180.0, 1e-9);
    EXPECT_NEAR(f.joints[2].upper, 65.0 * std::numbers::pi / 180.0, 1e-9);
  }
}

TEST(HandYaml, TorqueLimitsOfTheActuatedJoints) {
  // The shipped hand: 10 N at the stretched fingertip (docs/physics.md "Torque limits").
  const auto h = graspmap::io::loadHandYaml(graspmap::test::sourceDir() + "/config/hands/dlr_hit_ii.yaml");
  for (const auto& f : h.fingers) {
    EXPECT_DOUBLE_EQ(f.joints[0].torque_limit, 10.0 * (0.055 + 0.025 + 0.025)) << f.name;
    EXPECT_DOUBLE_EQ(f.joints[1].torque_limit, 10.0 * (0.055 + 0.025 + 0.025)) << f.name;
    EXPECT_DOUBLE_EQ(f.joints[2].torque_limit, 10.0 * ((0.025 + 0.025) + 0.025)) << f.name;
    EXPECT_EQ(f.joints[3].torque_limit, 0.0) << f.name;  // coupled: no actuator
  }
  // Optional (0: none), > 0, and only on actuated joints.
  EXPECT_EQ(parseHandYaml(kMinimal, "mini.yaml").fingers[0].joints[0].torque_limit, 0.0);
  const std::string a = "limits: [-0.5, 0.5]}";
  EXPECT_DOUBLE_EQ(parseHandYaml(replace(kMinimal, a, "limits: [-0.5, 0.5], torque_limit: 0.4}"), "t.yaml")
                       .fingers[0]
                       .joints[0]
                       .torque_limit,
                   0.4);
  EXPECT_THROW_MSG((void)parseHandYaml(replace(kMinimal, a, "limits: [-0.5, 0.5], torque_limit: -1}"), "t.yaml"),
                   InputError, "hand.fingers[0].joints[0].torque_limit: -1: must be > 0 and <= 1000 (N m)");
  EXPECT_THROW_MSG((void)parseHandYaml(replace(kMinimal, "ratio: 0.5}", "ratio: 0.5}, torque_limit: 1"), "t.yaml"),
                   InputError, "hand.fingers[0].joints[2].torque_limit: a coupled joint has no actuator");
}

TEST(HandYaml, RpyIsUrdfConvention) {
  // Rz(yaw) Ry(pitch) Rx(roll): roll pi/2 maps y to z.
  const Eigen::Matrix3d R = graspmap::io::rpyToMatrix(std::numbers::pi / 2, 0, 0);
  EXPECT_EIGEN_NEAR(R * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 1e-15);
  const Eigen::Matrix3d P = graspmap::io::rpyToMatrix(0, -std::numbers::pi / 2, 0);
  EXPECT_EIGEN_NEAR(P * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), 1e-15);
}

TEST(HandYaml, BadInputNamesFileFieldAndLine) {
  EXPECT_THROW_MSG(parseHandYaml("name: [unclosed", "bad.yaml"), InputError, "bad.yaml:1: malformed YAML");
  EXPECT_THROW_MSG(parseHandYaml("- 1\n- 2\n", "list.yaml"), InputError, "must be a YAML mapping");
  EXPECT_THROW_MSG(
      parseHandYaml(replace(kMinimal, "fingertip_radius: 0.01", "fingertip_radius: 0.01\ncolour: red"), "k.yaml"),
      InputError, "k.yaml:3: hand.colour: unknown key");
  EXPECT_THROW_MSG(
      parseHandYaml(replace(kMinimal, "fingertip_radius: 0.01", "fingertip_radius: 0.01\nfingertip_radius: 0.02"),
                    "d.yaml"),
      InputError, "d.yaml:3: hand.fingertip_radius: duplicate key");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "limits: [-0.5, 0.5]", "limits: [0.5, -0.5]"), "l.yaml"), InputError,
                   "hand.fingers[0].joints[0].limits: lower");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "limits: [0, 1]", "limits: [0, 90]"), "deg.yaml"), InputError,
                   "radians expected");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "fingertip_radius: 0.01", "fingertip_radius: -1"), "r.yaml"),
                   InputError, "hand.fingertip_radius");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "tip: [0.02, 0, 0]", "tip: [0.02, 0]"), "t.yaml"), InputError,
                   "hand.fingers[0].tip: must be a list of 3 numbers");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "tip: [0.02, 0, 0]", "tip: [0.02, .nan, 0]"), "n.yaml"), InputError,
                   "must be finite");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "joint: b", "joint: zz"), "c.yaml"), InputError,
                   "'zz' is not an earlier joint");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "    tip: [0.02, 0, 0]\n", ""), "m.yaml"), InputError,
                   "hand.fingers[0].tip: missing");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "axis: [0, 0, 1]", "axis: [0, 0, 0]"), "a.yaml"), InputError,
                   "must not be zero");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "name: b,", "name: a,"), "d.yaml"), InputError,
                   "duplicate joint name");
  EXPECT_THROW_MSG(parseHandYaml(replace(kMinimal, "limits: [0, 1]", "limits: [0, x]"), "x.yaml"), InputError,
                   "'x' is not a number");
}

// The collision model's additions: the TCP (default: centroid of the finger bases), the rest
// configuration of fingers that take no part, and their errors.
TEST(HandYaml, TcpAndRestConfiguration) {
  const auto h = parseHandYaml(kMinimal, "mini.yaml");
  EXPECT_EIGEN_NEAR(h.tcp, Eigen::Vector3d(0, 0, 0.1), 1e-15);  // the one finger base
  EXPECT_EQ(h.fingers[0].restConfiguration(), Eigen::VectorXd::Zero(2));
  const auto g = parseHandYaml(
      replace(replace(kMinimal, "fingertip_radius: 0.01\n", "fingertip_radius: 0.01\ntcp: [0.01, 0.02, 0.03]\n"),
              "    tip: [0.02, 0, 0]\n", "    tip: [0.02, 0, 0]\n    rest: [0.1, 0.9]\n"),
      "t.yaml");
  EXPECT_EIGEN_NEAR(g.tcp, Eigen::Vector3d(0.01, 0.02, 0.03), 1e-15);
  EXPECT_DOUBLE_EQ(g.fingers[0].restConfiguration()[1], 0.9);
  EXPECT_THROW_MSG(
      (void)parseHandYaml(replace(kMinimal, "    tip: [0.02, 0, 0]\n", "    tip: [0.02, 0, 0]\n    rest: [0.1]\n"),
                          "r.yaml"),
      InputError, "rest: must list one value per actuated joint (2)");
  EXPECT_THROW_MSG(
      (void)parseHandYaml(replace(kMinimal, "    tip: [0.02, 0, 0]\n", "    tip: [0.02, 0, 0]\n    rest: [0.1, 1.5]\n"),
                          "r.yaml"),
      InputError, "rest[1]: outside the limits of joint 'b'");
  EXPECT_THROW_MSG(
      (void)parseHandYaml(replace(kMinimal, "fingertip_radius: 0.01\n", "fingertip_radius: 0.01\ntcp: [0, 0, 102]\n"),
                          "mm.yaml"),
      InputError, "hand.tcp: more than 1 m from the hand origin");
  // The shipped hand: the documented TCP, ring and little curled at rest, a distal capsule per finger.
  const auto d = graspmap::io::loadHandYaml(std::string(GRASPMAP_SOURCE_DIR) + "/config/hands/dlr_hit_ii.yaml");
  EXPECT_EIGEN_NEAR(d.tcp, Eigen::Vector3d(0.011, 0.006, 0.102), 1e-15);
  EXPECT_NEAR(d.fingers[static_cast<std::size_t>(d.fingerIndex("ring"))].restConfiguration()[1], 1.4835298642, 1e-12);
  for (const auto& f : d.fingers) {
    ASSERT_EQ(f.links.size(), 4u) << f.name;
    EXPECT_EQ(f.links[0].frame, -1) << f.name;  // knuckle on the base
    EXPECT_EQ(f.links[3].frame, 3) << f.name;   // distal phalanx on the distal joint
  }
}

// A second YAML document would be dropped by yaml-cpp's Load: the file is refused instead.
TEST(HandYaml, ASecondDocumentIsRefused) {
  EXPECT_THROW_MSG((void)parseHandYaml(std::string(kMinimal) + "---\nname: other\n", "two.yaml"), InputError,
                   "two.yaml:12: a second YAML document (after '---' or '...'): the file must hold one");
  EXPECT_THROW_MSG((void)parseHandYaml(std::string(kMinimal) + "...\nname: other\n", "end.yaml"), InputError,
                   "end.yaml:12: a second YAML document");
  EXPECT_NO_THROW((void)parseHandYaml("---\n" + std::string(kMinimal) + "...\n", "one.yaml"));  // markers of one
}
