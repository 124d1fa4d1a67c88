#include "graspmap/hand/reach_bound.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/core/random.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "hand_fixtures.hpp"

using namespace graspmap::hand;

using graspmap::test::randomJoints;

// Every fingertip position within the joint limits (random joints, and the joint box's corners
// where the reachable set has its edges) gets the bound 0: it never refuses a reachable target.
TEST(ReachBound, ZeroOnEveryReachablePosition) {
  const HandModel hand = graspmap::test::dlrHand();
  graspmap::SplitMix64 rng(5);
  for (const Finger& f : hand.fingers) {
    const ReachBound rb(f);
    ASSERT_TRUE(rb.applies()) << f.name;
    EXPECT_LT(rb.slack(), 3e-4) << f.name;
    for (int t = 0; t < 20000; ++t) ASSERT_EQ(rb.lowerBound(fingertipPosition(f, randomJoints(f, rng))), 0.0) << f.name;
    const Eigen::VectorXd lo = f.lowerLimits(), hi = f.upperLimits();
    for (int c = 0; c < (1 << f.dofs()); ++c) {
      Eigen::VectorXd q(f.dofs());
      for (int k = 0; k < f.dofs(); ++k) q[k] = (c >> k) & 1 ? hi[k] : lo[k];
      EXPECT_EQ(rb.lowerBound(fingertipPosition(f, q)), 0.0) << f.name << " corner " << c;
    }
  }
}

// The refusal test through the tiles decides as the full bound does, and its value is a bound too:
// on reachable positions moved by up to 6 mm (both sides of the reachable set's edges and of the
// tiles' boundaries), far targets and several tolerances.
TEST(ReachBound, TiledRefusalDecidesAsTheFullBound) {
  const HandModel hand = graspmap::test::dlrHand();
  graspmap::SplitMix64 rng(13);
  int refused = 0, kept = 0;
  for (const Finger& f : hand.fingers) {
    const ReachBound rb(f);
    for (int t = 0; t < 20000; ++t) {
      const Eigen::Vector3d p = fingertipPosition(f, randomJoints(f, rng));
      const Eigen::Vector3d d = Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      const double reach = t % 10 == 0 ? 0.2 : 0.006;
      const Eigen::Vector3d target = p + reach * rng.uniform() * d.normalized();
      const double full = rb.lowerBound(target);
      for (const double tol : {0.0, 1e-4, 5e-4, 2e-3}) {
        const double tiled = rb.lowerBoundAbove(target, tol);
        ASSERT_EQ(tiled > tol, full > tol) << f.name << " target " << t << " tolerance " << tol;
        ASSERT_LE(tiled, full) << f.name << " target " << t;
        (full > tol ? refused : kept) += 1;
      }
    }
  }
  EXPECT_GT(refused, 10000);  // both answers are exercised
  EXPECT_GT(kept, 10000);
}

// Against the multi-start SLSQP IK as the oracle of the distance to the reachable set: on targets
// around the workspace the bound never exceeds the best residual found, the IK never converges
// where the bound exceeds the tolerance, and the bound refuses most targets that are clearly out
// of reach (farther than twice its slack plus the tolerance).
TEST(ReachBound, BelowTheIkResidualAndRefusesMostUnreachableTargets) {
  const HandModel hand = graspmap::test::dlrHand();
  const Finger& f = hand.fingers[1];
  const ReachBound rb(f);
  graspmap::SplitMix64 rng(9);
  int far = 0, refused_far = 0, refused = 0;
  for (int t = 0; t < 600; ++t) {
    // A reachable position moved by up to 4 mm in a random direction.
    const Eigen::Vector3d p = fingertipPosition(f, randomJoints(f, rng));
    const Eigen::Vector3d d = Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    const Eigen::Vector3d target = p + 0.004 * rng.uniform() * d.normalized();
    const IkResult ik = solvePositionIk(f, target, {1e-4, 400, 9});
    const double b = rb.lowerBound(target);
    ASSERT_LE(b, ik.residual + 1e-9) << t;
    if (b > 1e-4) {
      ++refused;
      ASSERT_NE(ik.status, IkStatus::Converged) << t;
    }
    if (ik.residual > 2.0 * rb.slack() + 1e-4) {
      ++far;
      refused_far += b > 1e-4 ? 1 : 0;
    }
  }
  EXPECT_GT(refused, 50);
  ASSERT_GT(far, 50);
  EXPECT_GE(refused_far, 0.9 * far);
  // Far outside (beyond the raster) and non-finite targets.
  EXPECT_GT(rb.lowerBound(Eigen::Vector3d(1.0, 0.0, 0.0)), 0.5);
  EXPECT_EQ(rb.lowerBound(Eigen::Vector3d(std::nan(""), 0.0, 0.0)), 0.0);
}

// Fingers of another structure get no bound: every target 0.
TEST(ReachBound, OtherStructuresGetNoBound) {
  const HandModel hand = graspmap::test::dlrHand();
  Finger tilted = hand.fingers[1];
  tilted.joints[0].axis = Eigen::Vector3d(0.0, 1.0, 0.0);  // abduction not about the base z axis
  Finger offset = hand.fingers[1];
  offset.joints[1].origin.translation() = Eigen::Vector3d(0.0, 0.0, 0.01);  // flexion axis off the abduction axis
  Finger two_active = hand.fingers[1];
  two_active.joints[3].coupled_to = -1;  // the distal joint actuated too: no single planar parameter
  Finger out_of_plane = hand.fingers[1];
  out_of_plane.tip.z() = 0.002;
  for (const Finger* f : {&tilted, &offset, &two_active, &out_of_plane}) {
    const ReachBound rb(*f);
    EXPECT_FALSE(rb.applies());
    EXPECT_EQ(rb.lowerBound(Eigen::Vector3d(1.0, 0.0, 0.0)), 0.0);
  }
  EXPECT_FALSE(ReachBound().applies());
}
