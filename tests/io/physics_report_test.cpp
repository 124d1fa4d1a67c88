// Statistics of physics results (include/graspmap/io/physics_report.hpp).
#include "graspmap/io/physics_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "graspmap/map/map_file.hpp"
#include "test_helpers.hpp"

namespace graspmap::io {
namespace {

TEST(PhysicsReport, SpearmanEqualsHandComputedRanksWithTies) {
  // Ranks of b: 5 -> 1, 6 -> 2, 7 and 7 -> 3.5 each, 8 -> 5; Pearson of the ranks = 8 / sqrt(10 * 9.5).
  EXPECT_NEAR(spearman({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}), 8.0 / std::sqrt(95.0), 1e-15);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3}, {10, 20, 300}), 1.0);  // monotone, not linear
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3}, {3, 2, 1}), -1.0);
  EXPECT_TRUE(std::isnan(spearman({1, 2, 3}, {4, 4, 4})));  // constant
  EXPECT_TRUE(std::isnan(spearman({1}, {2})));              // too short
  EXPECT_TRUE(std::isnan(spearman({1, 2}, {2})));           // unequal
}

TEST(PhysicsReport, DecilesFailuresAndCorrelations) {
  const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  // 25 poses; the worst displacement falls as epsilon rises (a perfectly predictive quality) and
  // the 5 of lowest epsilon fail.
  std::vector<std::uint32_t> poses(25);
  std::iota(poses.begin(), poses.end(), 100u);
  std::vector<std::uint32_t> by_eps = poses;
  std::sort(by_eps.begin(), by_eps.end(), [&](auto a, auto b) { return m.poses[a].epsilon < m.poses[b].epsilon; });
  map::PhysicsResults r;
  r.map_xxh3 = "0000000000000000";
  r.map_poses = static_cast<std::uint32_t>(m.poses.size());
  r.mu = {0.5};
  r.poses = poses;
  r.results.resize(1);
  for (const std::uint32_t p : poses) {
    const auto rank = static_cast<std::size_t>(std::find(by_eps.begin(), by_eps.end(), p) - by_eps.begin());
    map::PhysicsPoseResult x;
    x.pose = p;
    x.simulated = true;
    x.pass = rank >= 5;
    x.failure = x.pass ? 0 : 5;
    x.failure_direction = x.pass ? -1 : 2;
    x.displacement.fill(0.001f * static_cast<float>(25 - rank));
    x.rotation.fill(0.0f);
    r.results[0].push_back(x);
  }
  const PhysicsSummary s = summarizePhysics(m, r, 0);
  EXPECT_EQ(s.checked, 25u);
  EXPECT_EQ(s.passed, 20u);
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(s.failures[0].first, "moved under a push");
  EXPECT_EQ(s.failures[0].second, 5u);
  EXPECT_EQ(s.failed_direction[2], 5u);
  ASSERT_EQ(s.deciles.size(), 10u);
  std::size_t total = 0;
  for (std::size_t d = 0; d < 10; ++d) {
    EXPECT_EQ(s.deciles[d].poses, d < 5 ? 3u : 2u) << d;  // 25 = 5 x 3 + 5 x 2
    EXPECT_LE(s.deciles[d].epsilon_min, s.deciles[d].epsilon_max);
    if (d > 0) {
      EXPECT_LE(s.deciles[d - 1].epsilon_max, s.deciles[d].epsilon_min);
    }
    total += s.deciles[d].poses;
  }
  EXPECT_EQ(total, 25u);
  EXPECT_EQ(s.deciles[0].passed, 0u);  // the three of lowest epsilon
  EXPECT_EQ(s.deciles[1].passed, 1u);  // ranks 3, 4, 5
  EXPECT_EQ(s.deciles[9].passed, 2u);
  EXPECT_EQ(s.simulated, 25u);
  if (std::adjacent_find(by_eps.begin(), by_eps.end(),
                         [&](auto a, auto b) { return m.poses[a].epsilon == m.poses[b].epsilon; }) == by_eps.end()) {
    EXPECT_DOUBLE_EQ(s.spearman_epsilon_displacement, -1.0);
    EXPECT_DOUBLE_EQ(s.spearman_epsilon_motion, -1.0);
  }
  const std::string text = physicsSummaryText(s);
  EXPECT_NE(text.find("physics mu 0.5  passed 20 of 25 (80.0%)"), std::string::npos) << text;
  EXPECT_NE(text.find("spearman     epsilon vs worst displacement -1.000"), std::string::npos) << text;
}

}  // namespace
}  // namespace graspmap::io
