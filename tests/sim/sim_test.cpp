#include "graspmap/sim/sim.hpp"

#include <gtest/gtest.h>

#include "graspmap/core/random.hpp"
#include "graspmap/sim/script.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

TEST(Sim, DistortionKeepsMagnitudeAndPushesAway) {
  SplitMix64 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d g(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d w = sim::distort(v, g);
    EXPECT_NEAR(w.norm(), v.norm(), 1e-12);
  }
  // v along x towards a goal at +x and +y: the y component added pushes away (-y), magnitude kept.
  const Eigen::Vector3d w = sim::distort({1, 0, 0}, {1, 1, 1});
  EXPECT_LT(w.y(), 0.0);
  EXPECT_LT(w.z(), 0.0);
  EXPECT_NEAR(w.norm(), 1.0, 1e-15);
  EXPECT_NEAR(w.y() / w.x(), -0.3, 1e-12);  // |off-diagonal| = 0.3, diagonal 1
}

TEST(Sim, ManualStraightLineHasClosedFormTimeAndPath) {
  // A cylinder of radius 0.04 m: samples on its side; start 0.3 m away on +x, 0.05 m/s towards it.
  map::GraspMap m;
  m.sigma = 0.02;
  m.dims = {1, 1, 1};
  m.voxel_first = {0};
  m.voxel_count = {0};
  m.nearest = {-1};
  m.nearest_distance = {-1};
  m.object.cylinder_radius = 0.04;
  for (int i = 0; i < 360; ++i) {
    const float a = static_cast<float>(i * M_PI / 180.0);
    for (float z : {-0.02f, 0.0f, 0.02f}) {
      m.object.sample_points.emplace_back(0.04f * std::cos(a), 0.04f * std::sin(a), z);
      m.object.sample_normals.emplace_back(std::cos(a), std::sin(a), 0.0f);
    }
  }
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  s.trigger = 3.0;  // pressed early: the trial ends when the hand is within 0.05 m of the surface
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::Manual;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0, 0}, Eigen::Quaterniond::Identity(), sim::scriptedOperator(s));
  ASSERT_TRUE(r.success) << r.failure;
  // Allowed at x = 0.09: t = 0.21 / 0.05 = 4.2 s (checked at 100 Hz), path 0.21 m.
  EXPECT_NEAR(r.time_to_complete, 4.2, 0.011);
  EXPECT_NEAR(r.path_length, 0.21, 0.0006);
  // Never near enough: failure at the time limit.
  s.commands = {{0.0, Eigen::Vector3d(0, 0.05, 0)}};
  const sim::Metrics f = sim::simulate(m, cfg, {0.3, 0, 0}, Eigen::Quaterniond::Identity(), sim::scriptedOperator(s));
  EXPECT_FALSE(f.success);
  EXPECT_EQ(f.time_to_complete, 20.0);
}
