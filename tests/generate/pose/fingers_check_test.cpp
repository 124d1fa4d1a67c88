// The fingers' check (lib/generate/pose/fingers_check.cpp): the cached verdicts against the direct one.
#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/core/random.hpp"
#include "pose_fixture.hpp"

using namespace graspmap;
namespace pose = generate::pose;

// For every combination of the takeable contacts of a pose, asked in a random order (so that the
// caches fill in any order), acceptCached gives accept's verdict.
TEST(PoseFingersCheck, CachedVerdictsAreTheDirectCheck) {
  const pose::EvaluatorTables& t = test::stageTables();
  auto sc = test::stageScratch();
  SplitMix64 rng(11);
  std::size_t clear = 0, meet = 0;
  for (const test::StagePose& p : test::bodyClearPoses(200)) {
    pose::PoseState P = test::enterPose(*sc, p);
    if (!pose::takeStage(t, *sc, P, false)) continue;
    std::vector<std::vector<std::uint32_t>> combos;
    std::vector<std::size_t> idx(t.finger_count, 0);
    std::size_t total = 1;
    for (const auto& w : sc->work) total *= w.size();
    if (total > 4000) continue;
    while (true) {
      std::vector<std::uint32_t> c(t.finger_count);
      for (std::size_t f = 0; f < t.finger_count; ++f) c[f] = sc->work[f][idx[f]];
      combos.push_back(c);
      std::size_t f = t.finger_count;
      while (f > 0 && ++idx[f - 1] == sc->work[f - 1].size()) idx[--f] = 0;
      if (f == 0) break;
    }
    for (std::size_t i = combos.size(); i > 1; --i) std::swap(combos[i - 1], combos[rng.next() % i]);
    for (const auto& c : combos) {
      const bool cached = pose::acceptCached(t, *sc, P, c);
      const bool direct = pose::accept(t, *sc, P, c);
      ASSERT_EQ(cached, direct) << "voxel " << p.voxel << " orientation " << p.orientation;
      (direct ? clear : meet) += 1;
    }
  }
  EXPECT_GT(clear, 1000u);
  EXPECT_GT(meet, 10u);
}
