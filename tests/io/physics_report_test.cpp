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
  EXPECT_EQ(s.robust_poses, 0u);  // no robustness trials in these results
  EXPECT_EQ(text.find("robustness"), std::string::npos) << text;
}

TEST(PhysicsReport, RobustnessAndHoldingVoxels) {
  const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  // The first pose of each of the first 12 valid voxels, and the second pose where a voxel has one;
  // the first poses hold, the second ones fail. Robustness on the first poses only: held = rank of
  // epsilon among them (0 .. 7 of 8 trials, clamped), so it rises with epsilon.
  std::vector<std::uint32_t> firsts, seconds;
  for (std::size_t v = 0; v < m.voxel_count.size() && firsts.size() < 12; ++v) {
    if (m.voxel_count[v] == 0) continue;
    firsts.push_back(m.voxel_first[v]);
    if (m.voxel_count[v] > 1) seconds.push_back(m.voxel_first[v] + 1);
  }
  ASSERT_EQ(firsts.size(), 12u);
  ASSERT_FALSE(seconds.empty());
  std::vector<std::uint32_t> by_eps = firsts;
  std::stable_sort(by_eps.begin(), by_eps.end(),
                   [&](auto a, auto b) { return m.poses[a].epsilon < m.poses[b].epsilon; });
  map::PhysicsResults r;
  r.map_xxh3 = "0000000000000000";
  r.map_poses = static_cast<std::uint32_t>(m.poses.size());
  r.mu = {0.5};
  r.poses = firsts;
  r.poses.insert(r.poses.end(), seconds.begin(), seconds.end());
  std::sort(r.poses.begin(), r.poses.end());
  r.results.resize(1);
  std::vector<std::size_t> expected_by_held(9, 0);
  double sum = 0.0;
  for (const std::uint32_t p : r.poses) {
    map::PhysicsPoseResult x;
    x.pose = p;
    x.simulated = true;
    const bool first = std::find(firsts.begin(), firsts.end(), p) != firsts.end();
    x.pass = first;
    x.failure = first ? 0 : 6;
    if (first) {
      const auto rank = std::find(by_eps.begin(), by_eps.end(), p) - by_eps.begin();
      x.robustness_trials = 8;
      x.robustness_held = static_cast<std::uint8_t>(std::min<long>(rank, 8));
      ++expected_by_held[x.robustness_held];
      sum += x.robustness_held / 8.0;
    }
    r.results[0].push_back(x);
  }
  const PhysicsSummary s = summarizePhysics(m, r, 0);
  EXPECT_EQ(s.voxels_valid, m.validVoxels());
  EXPECT_EQ(s.voxels_checked, 12u);  // the second poses are in the same voxels
  EXPECT_EQ(s.voxels_holding, 12u);
  EXPECT_EQ(s.robust_poses, 12u);
  EXPECT_DOUBLE_EQ(s.robustness_mean, sum / 12.0);
  EXPECT_EQ(s.robust_by_held, expected_by_held);
  // Held rises with epsilon (ties in epsilon or the clamp at 8 give equal ranks): strongly positive.
  EXPECT_GT(s.spearman_epsilon_robustness, 0.9);
  std::size_t robust_in_deciles = 0;
  for (const PhysicsDecile& d : s.deciles) robust_in_deciles += d.robust_poses;
  EXPECT_EQ(robust_in_deciles, 12u);
  const std::string text = physicsSummaryText(s);
  EXPECT_NE(text.find("voxels       12 of 12 checked voxels hold a pose"), std::string::npos) << text;
  EXPECT_NE(text.find("robustness   12 poses, mean"), std::string::npos) << text;
  // Without a holding pose a voxel is checked, not holding.
  for (auto& x : r.results[0]) {
    if (x.pose == firsts[0]) {
      x.pass = false;
      x.failure = 5;
    }
  }
  EXPECT_EQ(summarizePhysics(m, r, 0).voxels_holding, 11u);  // its second pose, if any, fails too
  EXPECT_EQ(summarizePhysics(m, r, 0).voxels_checked, 12u);
}

}  // namespace
}  // namespace graspmap::io
