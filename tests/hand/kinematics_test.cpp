#include "graspmap/hand/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "graspmap/core/random.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap::hand;

using graspmap::test::randomJoints;

TEST(Kinematics, PlanarTwoLinkClosedForm) {
  const double L1 = 0.055, L2 = 0.05;
  const Finger f = graspmap::test::planarFinger(L1, L2);
  for (const auto& [a, b] : {std::pair{0.0, 0.0}, std::pair{0.3, 1.1}, std::pair{-1.2, 0.4}}) {
    Eigen::VectorXd q(2);
    q << a, b;
    const Eigen::Vector3d expected(L1 * std::cos(a) + L2 * std::cos(a + b), L1 * std::sin(a) + L2 * std::sin(a + b), 0.0);
    EXPECT_EIGEN_NEAR(fingertipPosition(f, q), expected, 1e-15);
  }
}

TEST(Kinematics, DlrIndexStraightAndCoupled) {
  const HandModel h = graspmap::test::dlrHand();
  const Finger& index = h.fingers[h.fingerIndex("index")];
  // At q = 0 the finger is straight along its base x axis, which rpy (3.054326, -pi/2, 0) turns
  // into the hand's +z: tip = base + (0.055 + 0.025 + 0.025) z_hand.
  const Eigen::Vector3d base(-0.002529881, 0.03680013, 0.107783545);
  EXPECT_EIGEN_NEAR(fingertipPosition(index, Eigen::Vector3d::Zero()), base + Eigen::Vector3d(0, 0, 0.105), 1e-7);  // the file's angles have 10 digits
  // Distal coupled 1:1 to middle.
  Eigen::VectorXd q(3);
  q << 0.1, 0.5, 0.7;
  const Eigen::VectorXd full = expandJoints(index, q);
  ASSERT_EQ(full.size(), 4);
  EXPECT_EQ(full[3], 0.7);
  // Flexing the proximal joint by 90 deg with the rest straight puts the finger horizontal: the tip
  // drops 0.105 m to the base height and moves 0.105 m away from the axis.
  Eigen::VectorXd q90(3);
  q90 << 0.0, std::numbers::pi / 2, 0.0;
  const Eigen::Vector3d t90 = fingertipPosition(index, q90);
  EXPECT_NEAR(t90.z(), base.z(), 1e-7);
  EXPECT_NEAR((t90 - base).norm(), 0.105, 1e-7);
  // Fingers flex towards the palm side where the thumb sits (+x of the hand frame).
  EXPECT_GT(t90.x(), base.x() + 0.1);
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  const HandModel h = graspmap::test::dlrHand();
  graspmap::SplitMix64 rng(3);
  for (const Finger& f : h.fingers) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = randomJoints(f, rng);
      const Eigen::Matrix3Xd J = fingertipJacobian(f, q);
      for (int k = 0; k < f.dofs(); ++k) {
        Eigen::VectorXd qp = q, qm = q;
        const double e = 1e-6;
        qp[k] += e;
        qm[k] -= e;
        const Eigen::Vector3d fd = (fingertipPosition(f, qp) - fingertipPosition(f, qm)) / (2 * e);
        EXPECT_EIGEN_NEAR(J.col(k), fd, 1e-8) << f.name << " joint " << k;
      }
    }
  }
}

TEST(Kinematics, IkRoundTripOnEveryFinger) {
  const HandModel h = graspmap::test::dlrHand();
  graspmap::SplitMix64 rng(11);
  for (const Finger& f : h.fingers) {
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = randomJoints(f, rng);
      const Eigen::Vector3d p = fingertipPosition(f, q);
      const IkResult r = solvePositionIk(f, p);
      ASSERT_EQ(r.status, IkStatus::Converged) << f.name << " trial " << trial << " residual " << r.residual;
      EXPECT_EIGEN_NEAR(fingertipPosition(f, r.q), p, 1e-6) << f.name << " trial " << trial;
      EXPECT_LE(r.residual, 1e-6);
      for (int k = 0; k < f.dofs(); ++k) {
        EXPECT_GE(r.q[k], f.lowerLimits()[k]);
        EXPECT_LE(r.q[k], f.upperLimits()[k]);
      }
    }
  }
}

TEST(Kinematics, IkUnreachableIsAStatus) {
  const HandModel h = graspmap::test::dlrHand();
  const Finger& f = h.fingers[h.fingerIndex("middle")];
  const IkResult far = solvePositionIk(f, Eigen::Vector3d(1.0, 1.0, 1.0));
  EXPECT_EQ(far.status, IkStatus::Unreachable);
  EXPECT_GT(far.residual, 1.0);
  // Behind the finger base, inside the hand: reachable by no joint configuration.
  const IkResult behind = solvePositionIk(f, Eigen::Vector3d(0.0, 0.01, 0.0));
  EXPECT_EQ(behind.status, IkStatus::Unreachable);
  const IkResult nan = solvePositionIk(f, Eigen::Vector3d(std::nan(""), 0, 0));
  EXPECT_EQ(nan.status, IkStatus::InvalidInput);
}
