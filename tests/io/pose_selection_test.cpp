#include "graspmap/io/pose_selection.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "graspmap/core/error.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using Indices = std::vector<std::size_t>;

namespace {

/// Three voxels: voxel 0 holds poses 0-2, voxel 1 none, voxel 2 poses 3-4; epsilons with a tie
/// (poses 1 and 3).
map::GraspMap smallMap() {
  map::GraspMap m;
  m.voxel_first = {0, 3, 3};
  m.voxel_count = {3, 0, 2};
  for (const float e : {0.1f, 0.3f, 0.2f, 0.3f, 0.05f}) {
    map::PoseRecord p;
    p.epsilon = e;
    m.poses.push_back(p);
  }
  return m;
}

/// Brute force: pose i is among the best k of `poses` when fewer than k of them rank before it
/// (higher epsilon, or the same and a lower index).
bool inBest(const map::GraspMap& m, const Indices& poses, std::size_t i, std::size_t k) {
  std::size_t before = 0;
  for (const std::size_t j : poses) {
    const float a = m.poses[j].epsilon, b = m.poses[i].epsilon;
    before += (a > b || (a == b && j < i)) ? 1 : 0;
  }
  return before < k;
}

}  // namespace

TEST(PoseSelection, TopPosesRankByEpsilonWithTiesToTheLowerIndex) {
  const map::GraspMap m = smallMap();
  EXPECT_EQ(io::topPoses(m, 1), (Indices{1}));  // 0.3 at poses 1 and 3: the lower index
  EXPECT_EQ(io::topPoses(m, 2), (Indices{1, 3}));
  EXPECT_EQ(io::topPoses(m, 3), (Indices{1, 2, 3}));
  EXPECT_EQ(io::topPoses(m, 100), (Indices{0, 1, 2, 3, 4}));
  EXPECT_EQ(io::topPoses(m, 0), (Indices{}));
  EXPECT_EQ(io::topPosesPerVoxel(m, 1), (Indices{1, 3}));
  EXPECT_EQ(io::topPosesPerVoxel(m, 2), (Indices{1, 2, 3, 4}));
  EXPECT_EQ(io::topPosesPerVoxel(m, 5), (Indices{0, 1, 2, 3, 4}));
  EXPECT_EQ(io::allPoses(m), (Indices{0, 1, 2, 3, 4}));
  EXPECT_EQ(io::poseVoxels(m), (Indices{0, 0, 0, 2, 2}));
}

TEST(PoseSelection, TopPosesMatchBruteForceOnRandomMaps) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const map::GraspMap m = test::makeTestMap(seed);
    const Indices all = io::allPoses(m);
    for (const std::size_t k : {1u, 2u, 3u, 7u}) {
      Indices global, per_voxel;
      for (std::size_t i = 0; i < m.poses.size(); ++i) {
        if (inBest(m, all, i, k)) global.push_back(i);
      }
      const Indices voxel_of = io::poseVoxels(m);
      for (std::size_t i = 0; i < m.poses.size(); ++i) {
        const std::size_t v = voxel_of[i];
        Indices same;
        for (std::uint32_t j = 0; j < m.voxel_count[v]; ++j) same.push_back(m.voxel_first[v] + j);
        if (inBest(m, same, i, k)) per_voxel.push_back(i);
      }
      EXPECT_EQ(io::topPoses(m, k), global) << seed << " k " << k;
      EXPECT_EQ(io::topPosesPerVoxel(m, k), per_voxel) << seed << " k " << k;
    }
  }
}

TEST(PoseSelection, IndicesAreCheckedSortedAndUnique) {
  const map::GraspMap m = smallMap();
  EXPECT_EQ(io::posesByIndex(m, {4, 0, 2, 0}, "--poses"), (Indices{0, 2, 4}));
  EXPECT_EQ(io::posesByIndex(m, {}, "--poses"), (Indices{}));
  EXPECT_THROW_MSG((void)io::posesByIndex(m, {5}, "--pose"), InputError,
                   "--pose = 5: must be a pose index in [0, 5) (the map has 5 poses)");
  EXPECT_THROW_MSG((void)io::posesByIndex(m, {1, 1.5}, "--poses"), InputError, "--poses = 1.5: must be a pose index");
  EXPECT_THROW_MSG((void)io::posesByIndex(m, {-1}, "--poses"), InputError, "--poses = -1: must be a pose index");
  EXPECT_THROW_MSG((void)io::posesByIndex(m, {1e300}, "--poses"), InputError, "--poses = 1e+300: must be");
}

TEST(PoseSelection, TheShardsOfASelectionPartitionIt) {
  const Indices sel{3, 5, 8, 13, 21, 34, 55};
  EXPECT_EQ(io::shardOfSelection(sel, Shard{0, 1}), sel);
  EXPECT_EQ(io::shardOfSelection(sel, Shard{0, 3}), (Indices{3, 13, 55}));
  EXPECT_EQ(io::shardOfSelection(sel, Shard{1, 3}), (Indices{5, 21}));
  EXPECT_EQ(io::shardOfSelection(sel, Shard{2, 3}), (Indices{8, 34}));
  EXPECT_EQ(io::shardOfSelection(sel, Shard{9, 10}), (Indices{}));
}
