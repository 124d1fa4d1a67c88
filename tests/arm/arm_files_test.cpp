// Arms are data: the second shipped arm description (config/arms/kuka_iiwa14.urdf, a KUKA LBR iiwa
// 14 R820) goes through the same URDF reader, kinematics and IK as the default Gen3, checked
// against closed-form poses of its straight-up chain.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "eigen_testing.hpp"
#include "graspmap/arm/arm.hpp"
#include "graspmap/arm/reach.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/io/urdf.hpp"
#include "test_helpers.hpp"

namespace {

using graspmap::arm::Arm;
using graspmap::arm::forwardKinematics;

Arm iiwa() {
  return graspmap::io::loadArmUrdf(graspmap::test::sourceDir() + "/config/arms/kuka_iiwa14.urdf");
}

Eigen::VectorXd joint(int i, double value) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[i] = value;
  return q;
}

TEST(ArmFiles, IiwaHasSevenJointsWithKukasAxisRanges) {
  const Arm a = iiwa();
  ASSERT_EQ(a.dofs(), 7);
  constexpr double deg = std::numbers::pi / 180.0;
  const double range[7] = {170, 120, 170, 120, 170, 120, 175};
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(a.upperLimits()[i], range[i] * deg, 1e-15) << "A" << i + 1;
    EXPECT_NEAR(a.lowerLimits()[i], -range[i] * deg, 1e-15) << "A" << i + 1;
  }
  // A1 stops short of a full turn: the reachability map takes the full 3-D form, not the axial one.
  EXPECT_FALSE(graspmap::arm::isAxial(a));
}

TEST(ArmFiles, IiwaStandsStraightUpAtZeroWithTheDataSheetsLinkLengths) {
  const Eigen::Isometry3d t = forwardKinematics(iiwa(), Eigen::VectorXd::Zero(7));
  EXPECT_EIGEN_NEAR(t.translation(), Eigen::Vector3d(0, 0, 0.36 + 0.42 + 0.40 + 0.126), 1e-12);
  EXPECT_EIGEN_NEAR(t.linear(), Eigen::Matrix3d::Identity(), 1e-12);
}

TEST(ArmFiles, IiwaShoulderElbowAndWristBendTheRestOfTheChainAboutTheirAxes) {
  const Arm a = iiwa();
  const double h = std::numbers::pi / 2;
  // A2 (+y) at 90 degrees lays everything above the shoulder along +x: 0.42 + 0.40 + 0.126 from it.
  EXPECT_EIGEN_NEAR(forwardKinematics(a, joint(1, h)).translation(), Eigen::Vector3d(0.946, 0, 0.36), 1e-12);
  // A4 turns about -y: the forearm and flange point along -x from the elbow at 0.78 m.
  EXPECT_EIGEN_NEAR(forwardKinematics(a, joint(3, h)).translation(), Eigen::Vector3d(-0.526, 0, 0.78), 1e-12);
  // A6 (+y) swings only the 0.126 m flange offset.
  EXPECT_EIGEN_NEAR(forwardKinematics(a, joint(5, h)).translation(), Eigen::Vector3d(0.126, 0, 1.18), 1e-12);
  // A1, A3, A5, A7 turn about the vertical line of the straight arm: the flange stays put and turns.
  for (int i : {0, 2, 4, 6}) {
    const Eigen::Isometry3d t = forwardKinematics(a, joint(i, 0.3));
    EXPECT_EIGEN_NEAR(t.translation(), Eigen::Vector3d(0, 0, 1.306), 1e-12) << "A" << i + 1;
    EXPECT_EIGEN_NEAR(t.linear(), Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12);
  }
}

TEST(ArmFiles, IiwaIkReturnsToRandomReachablePosesWithinTheLimits) {
  const Arm a = iiwa();
  graspmap::SplitMix64 rng(11);
  const Eigen::VectorXd lo = a.lowerLimits(), hi = a.upperLimits();
  int converged = 0;
  const int total = 100;
  for (int trial = 0; trial < total; ++trial) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * rng.uniform();
    const Eigen::Isometry3d target = forwardKinematics(a, q);
    const auto r = graspmap::arm::solveIk(a, target, Eigen::VectorXd());
    if (r.status != graspmap::arm::IkStatus::Converged) continue;
    ++converged;
    EXPECT_TRUE(a.withinLimits(r.q)) << r.q.transpose();
    const Eigen::Isometry3d back = forwardKinematics(a, r.q);
    EXPECT_LT((back.translation() - target.translation()).norm(), 1e-6);
    EXPECT_LT(Eigen::AngleAxisd(back.linear() * target.linear().transpose()).angle(), 1e-6);
  }
  EXPECT_GE(converged, total * 98 / 100) << converged << " of " << total;
}

}  // namespace
