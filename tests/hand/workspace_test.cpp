#include "graspmap/hand/workspace.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap::hand;

TEST(Workspace, ContainsForwardKinematicsSamplesAndExcludesFarPoints) {
  const HandModel h = graspmap::test::dlrHand();
  WorkspaceOptions opt;
  opt.resolution = 0.004;
  graspmap::SplitMix64 rng(5);
  for (const Finger& f : h.fingers) {
    const FingertipWorkspace ws = computeWorkspace(f, opt);
    ASSERT_GT(ws.occupiedVoxels(), 100u);
    int exact = 0;
    const int n = 500;
    for (int t = 0; t < n; ++t) {
      Eigen::VectorXd q(f.dofs());
      for (int k = 0; k < f.dofs(); ++k) q[k] = f.lowerLimits()[k] + rng.uniform() * (f.upperLimits()[k] - f.lowerLimits()[k]);
      const Eigen::Vector3d p = fingertipPosition(f, q);
      // Neighbouring joint samples are at most step_fraction * resolution apart at the tip.
      EXPECT_TRUE(ws.containsWithin(p, opt.step_fraction * opt.resolution)) << f.name;
      exact += ws.contains(p) ? 1 : 0;
    }
    EXPECT_GE(exact, n * 95 / 100) << f.name;
    EXPECT_FALSE(ws.contains(Eigen::Vector3d(0.5, 0.5, 0.5)));
    EXPECT_FALSE(ws.contains(Eigen::Vector3d(0.0, 0.0, 0.0)));  // the palm origin
    EXPECT_FALSE(ws.containsWithin(Eigen::Vector3d(0.0, 0.0, -0.2), 0.01));
    // Volume: a shell segment, far smaller than the ball of the finger's reach.
    EXPECT_LT(ws.volume(), 4.0 / 3.0 * std::numbers::pi * std::pow(0.105, 3));
  }
}

TEST(Workspace, PlanarFingerIsAnAnnulusSector) {
  // Planar 2-link finger: tips at distance |L1 - L2| .. L1 + L2 of the origin, in the plane z = 0.
  const Finger f = graspmap::test::planarFinger(0.05, 0.03);
  const FingertipWorkspace ws = computeWorkspace(f, {0.002, 0.5});
  for (const auto& c : ws.occupiedCentres()) {
    EXPECT_LE(c.norm(), 0.08 + 0.002);
    EXPECT_GE(c.norm(), 0.05 - 0.03 - 0.002);
    EXPECT_NEAR(c.z(), 0.0, 0.002);
  }
}

TEST(Workspace, OctreeMatchesFlatGrid) {
  const HandModel h = graspmap::test::dlrHand();
  const FingertipWorkspace ws = computeWorkspace(h.fingers[0], {0.005, 0.5});
  const std::string bt = ws.octreeBinary();
  EXPECT_EQ(countOctreeLeaves(bt), ws.occupiedVoxels());
  const auto centres = ws.occupiedCentres();
  for (std::size_t i = 0; i < centres.size(); i += 37) EXPECT_TRUE(octreeOccupied(bt, centres[i]));
  EXPECT_FALSE(octreeOccupied(bt, Eigen::Vector3d(0.5, 0.5, 0.5)));
  EXPECT_THROW_MSG((void)countOctreeLeaves("garbage"), graspmap::InputError, "OctoMap");
}

TEST(Workspace, RejectsBadResolution) {
  const Finger f = graspmap::test::planarFinger(0.05, 0.03);
  EXPECT_THROW_MSG((void)computeWorkspace(f, {0.0, 0.5}), graspmap::InputError, "workspace.resolution");
  EXPECT_THROW_MSG((void)computeWorkspace(f, {0.003, 0.0}), graspmap::InputError, "workspace.step_fraction");
  // A joint grid beyond the limit is refused before sampling, its size counted without wrapping.
  EXPECT_THROW_MSG((void)computeWorkspace(f, {1e-4, 1e-9}), graspmap::InputError,
                   "a joint grid of about 1.000000002e+18 samples (limit 50000000) at resolution 1e-04 m is too fine");
}

// The IK seed of a voxel is a joint sample within the limits whose fingertip lies in that very
// voxel, and the nearest to its centre among the joint grid's samples there (checked against
// the grid step: within step_fraction * resolution of any reachable point of the voxel).
TEST(Workspace, SeedsLieInTheirVoxelAndStartIkThere) {
  const HandModel h = graspmap::test::dlrHand();
  const WorkspaceOptions opt{0.004, 0.5};
  graspmap::SplitMix64 rng(8);
  for (const Finger& f : h.fingers) {
    const FingertipWorkspace ws = computeWorkspace(f, opt);
    int seeded_ik_faster = 0;
    for (int t = 0; t < 200; ++t) {
      Eigen::VectorXd q(f.dofs());
      for (int k = 0; k < f.dofs(); ++k) q[k] = f.lowerLimits()[k] + rng.uniform() * (f.upperLimits()[k] - f.lowerLimits()[k]);
      const Eigen::Vector3d p = fingertipPosition(f, q);
      Eigen::VectorXd seed;
      if (!ws.seed(p, seed)) {
        EXPECT_FALSE(ws.contains(p));
        continue;
      }
      ASSERT_EQ(seed.size(), f.dofs());
      for (int k = 0; k < f.dofs(); ++k) {
        EXPECT_GE(seed[k], f.lowerLimits()[k]);
        EXPECT_LE(seed[k], f.upperLimits()[k]);
      }
      const Eigen::Vector3d s = fingertipPosition(f, seed);
      const Eigen::Vector3d vox_p = (p / opt.resolution).array().floor(), vox_s = (s / opt.resolution).array().floor();
      EXPECT_TRUE(vox_p == vox_s) << f.name << " trial " << t;
      // IK from the seed reaches p, and in fewer evaluations than from the default starts.
      IkOptions seeded;
      seeded.initial = &seed;
      seeded.starts = 1;
      seeded.tolerance = 1e-6;
      const IkResult a = solvePositionIk(f, p, seeded);
      const IkResult b = solvePositionIk(f, p);
      EXPECT_EQ(a.status, IkStatus::Converged) << f.name << " trial " << t << " residual " << a.residual;
      seeded_ik_faster += a.evaluations <= b.evaluations ? 1 : 0;
    }
    EXPECT_GT(seeded_ik_faster, 150) << f.name;
    Eigen::VectorXd untouched = Eigen::VectorXd::Constant(f.dofs(), 7.0);
    EXPECT_FALSE(ws.seed(Eigen::Vector3d(0.5, 0.5, 0.5), untouched));
    EXPECT_EQ(untouched[0], 7.0);
  }
}

// The generator's IK (projected Gauss-Newton from the workspace seed) against the SLSQP solver
// from 9 starts, on targets spread uniformly over every workspace voxel — including the boundary
// voxels, where part of the voxel is out of reach: both must agree on reachability, and a
// converged answer is within the tolerance by construction (its residual is recomputed here).
TEST(Workspace, SeededNewtonIkAgreesWithMultiStartSlsqp) {
  const HandModel h = graspmap::test::dlrHand();
  WorkspaceOptions opt;
  opt.resolution = 0.002;
  graspmap::SplitMix64 rng(17);
  for (const Finger& f : h.fingers) {
    const FingertipWorkspace ws = computeWorkspace(f, opt);
    const auto centres = ws.occupiedCentres();
    int converged = 0, disagree = 0, tested = 0;
    for (std::size_t c = 0; c < centres.size(); c += 7) {
      const Eigen::Vector3d p =
          centres[c] + opt.resolution * Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      Eigen::VectorXd seed;
      if (!ws.seed(p, seed)) continue;
      ++tested;
      const IkResult a = refinePositionIk(f, p, seed, 1e-4);
      const IkResult b = solvePositionIk(f, p, {1e-4, 400, 9, &seed});
      if (a.status == IkStatus::Converged) {
        ++converged;
        EXPECT_LE((fingertipPosition(f, a.q) - p).norm(), 1e-4);
        EXPECT_TRUE((a.q.array() >= f.lowerLimits().array()).all() && (a.q.array() <= f.upperLimits().array()).all());
      }
      if (a.status != b.status) {
        ++disagree;
        ADD_FAILURE() << f.name << " target (" << p.transpose() << "): Newton q " << a.q.transpose() << " SLSQP q " << b.q.transpose() << " seed " << seed.transpose() << " " << toString(a.status) << " residual "
                      << a.residual << ", SLSQP " << toString(b.status) << " residual " << b.residual;
        if (disagree > 5) return;
      }
    }
    EXPECT_GT(tested, 1000) << f.name;
    EXPECT_GT(converged, tested * 3 / 4) << f.name;  // most of the workspace is reachable
    EXPECT_LT(converged, tested) << f.name;          // and the boundary voxels are not all
  }
}

// The generator's IK path: a seed found by index, its start computed once (ikStart) and refined
// from (refinePositionIkFrom), gives refinePositionIk's very result from the seed itself.
TEST(Workspace, PrecomputedIkStartsRefineAsTheSeed) {
  const HandModel h = graspmap::test::dlrHand();
  WorkspaceOptions opt;
  opt.resolution = 0.003;
  graspmap::SplitMix64 rng(23);
  const Finger& f = h.fingers[1];
  const FingertipWorkspace ws = computeWorkspace(f, opt);
  const int size = ikStartSize(f);
  ASSERT_EQ(size, 4 * f.dofs() + 3);
  std::vector<double> start(static_cast<std::size_t>(size));
  int tested = 0;
  for (int t = 0; t < 3000; ++t) {
    const Eigen::Vector3d p =
        ws.boundsMin() +
        (ws.boundsMax() - ws.boundsMin()).cwiseProduct(Eigen::Vector3d(rng.uniform(), rng.uniform(), rng.uniform()));
    Eigen::VectorXd seed;
    const bool has = ws.seed(p, seed);
    const std::ptrdiff_t c = ws.seedIndex(p);
    ASSERT_EQ(has, c >= 0);
    if (!has) continue;
    ASSERT_LT(static_cast<std::size_t>(c), ws.occupiedVoxels());
    ASSERT_TRUE(seed == Eigen::Map<const Eigen::VectorXd>(ws.seedValues(static_cast<std::size_t>(c)), f.dofs()));
    ASSERT_TRUE(ikStart(f, seed.data(), start.data()));
    const IkResult a = refinePositionIk(f, p, seed, 1e-4);
    const IkResult b = refinePositionIkFrom(f, p, start.data(), 1e-4);
    ASSERT_EQ(a.status, b.status);
    ASSERT_EQ(a.evaluations, b.evaluations);
    ASSERT_EQ(a.residual, b.residual);
    ASSERT_TRUE(a.q == b.q);
    ++tested;
  }
  EXPECT_GT(tested, 300);
  // Refusals: a non-finite seed has no start; a non-finite target is invalid input.
  Eigen::VectorXd bad = Eigen::VectorXd::Constant(f.dofs(), std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(ikStart(f, bad.data(), start.data()));
  ASSERT_TRUE(ikStart(f, ws.seedValues(0), start.data()));
  EXPECT_EQ(refinePositionIkFrom(f, Eigen::Vector3d::Constant(std::nan("")), start.data(), 1e-4).status,
            IkStatus::InvalidInput);
  // A finger of more than 8 joints has no start (refinePositionIk takes the SLSQP path for it), and
  // asking to refine from one is a programming error.
  Finger longer = f;
  while (longer.joints.size() <= 8) {
    longer.joints.push_back(f.joints.front());
    longer.actuated.push_back(static_cast<int>(longer.joints.size()) - 1);
  }
  std::vector<double> seed9(static_cast<std::size_t>(longer.dofs()), 0.1);
  std::vector<double> start9(static_cast<std::size_t>(ikStartSize(longer)));
  EXPECT_FALSE(ikStart(longer, seed9.data(), start9.data()));
  EXPECT_THROW_MSG((void)refinePositionIkFrom(longer, Eigen::Vector3d::Zero(), start9.data(), 1e-4), std::logic_error,
                   "no start for a finger of 9 joints");
}
