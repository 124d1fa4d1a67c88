#include "graspmap/grasp/quality_memo.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "grasp_fixtures.hpp"
#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using namespace graspmap::grasp;
using graspmap::SplitMix64;

namespace {

/// The same result to the bit (every field the searches read, and the expansion's own counts).
void expectSameBits(const QualityResult& a, const QualityResult& b, const std::string& where) {
  EXPECT_EQ(a.status, b.status) << where;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.epsilon), std::bit_cast<std::uint64_t>(b.epsilon)) << where;
  EXPECT_EQ(a.below_threshold, b.below_threshold) << where;
  EXPECT_EQ(a.iterations, b.iterations) << where;
  EXPECT_EQ(a.facets, b.facets) << where;
  EXPECT_EQ(a.fell_back, b.fell_back) << where;
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.direction[k]), std::bit_cast<std::uint64_t>(b.direction[k])) << where;
}

/// A pool of contacts on an ellipsoid; a combination of them is a grasp.
struct Pool {
  std::vector<Contact> contacts;
  WrenchSet wrenches(const std::vector<std::uint32_t>& combo) const {
    std::vector<Contact> cs;
    for (const std::uint32_t c : combo) cs.push_back(contacts[c]);
    return primitiveWrenches(cs, {0.5, 8}, Eigen::Vector3d::Zero(), 0.05);
  }
};

}  // namespace

// The range epsilonFastAbove reports is exact: inside it (at both ends) the call returns the very
// same result, and just outside it a different one (the run stops elsewhere).
TEST(QualityMemo, ThresholdRangeIsWhereTheResultIsTheSame) {
  SplitMix64 rng(4242);
  int full = 0, below = 0, outside_checked = 0;
  for (int t = 0; t < 1500; ++t) {
    const WrenchSet W =
        primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, 3), {0.5, 8}, Eigen::Vector3d::Zero(), 0.05);
    if (forceClosure(W) != FcStatus::ForceClosure) continue;
    const double eps = epsilonFastFullRank(W).epsilon;
    // Thresholds around epsilon, where the expansion may or may not stop early.
    const double threshold = eps * (0.8 + 2.0 * rng.uniform());
    ThresholdRange range;
    const QualityResult r = epsilonFastAbove(W, threshold, &range);
    ASSERT_TRUE(range.contains(threshold)) << t;
    ASSERT_FALSE(r.fell_back) << t;
    (r.below_threshold ? below : full) += 1;
    const std::string where = "grasp " + std::to_string(t);
    // Inside: both ends and the middle.
    std::vector<double> inside{range.hi > 0 && std::isfinite(range.hi) ? std::nextafter(range.hi, -1.0) : threshold};
    if (std::isfinite(range.lo)) inside.push_back(range.lo);
    if (std::isfinite(range.lo) && std::isfinite(range.hi)) inside.push_back(0.5 * (range.lo + range.hi));
    // And random thresholds across the range (up to 10 epsilon where it is open above).
    const double top = std::min(range.hi, 10.0 * eps), bottom = std::isfinite(range.lo) ? range.lo : 0.0;
    for (int k = 0; k < 4; ++k) inside.push_back(bottom + rng.uniform() * (top - bottom));
    for (const double u : inside) {
      ASSERT_TRUE(range.contains(u)) << where;
      expectSameBits(epsilonFastAbove(W, u), r, where + " at " + std::to_string(u));
    }
    // Outside: at hi the run stops at an earlier step (or there, for a full run); below lo it goes on.
    if (std::isfinite(range.hi)) {
      const QualityResult o = epsilonFastAbove(W, range.hi);
      EXPECT_TRUE(o.below_threshold && o.epsilon != r.epsilon) << where;
      ++outside_checked;
    }
    if (std::isfinite(range.lo)) {
      const QualityResult o = epsilonFastAbove(W, std::nextafter(range.lo, -1.0));
      EXPECT_TRUE(o.epsilon != r.epsilon || o.below_threshold != r.below_threshold) << where;
      ++outside_checked;
    }
  }
  // Both kinds of run are exercised, and the ends were checked from outside.
  EXPECT_GT(full, 30);
  EXPECT_GT(below, 30);
  EXPECT_GT(outside_checked, 100);
}

// The memo answers every question as the calls do, bit for bit, whatever it holds: a small table
// (slots overwritten often), combinations repeated in and out of order, thresholds anywhere, the
// NNLS verdict with and without its direction.
TEST(QualityMemo, AnswersAsTheCallsDo) {
  SplitMix64 rng(77);
  Pool pool{graspmap::test::randomEllipsoidContacts(rng, 10)};
  // 60 combinations, asked in random order: a table of 64 slots holds most of them, and
  // overwrites some (two combinations with one slot).
  std::vector<std::vector<std::uint32_t>> combos;
  for (int k = 0; k < 60; ++k) {
    std::vector<std::uint32_t> combo(3);
    for (auto& c : combo) c = static_cast<std::uint32_t>(rng.uniform() * 10) % 10;
    combos.push_back(combo);
  }
  QualityMemo memo(6);
  int fc = 0, not_fc = 0;
  for (int t = 0; t < 3000; ++t) {
    const auto& combo = combos[static_cast<std::size_t>(rng.uniform() * 60) % 60];
    const WrenchSet W = pool.wrenches(combo);
    const std::string where = "question " + std::to_string(t);
    const bool with_direction = rng.uniform() < 0.7;
    Eigen::Matrix<double, 6, 1> d_memo = Eigen::Matrix<double, 6, 1>::Constant(7.0), d_call = d_memo;
    const FcStatus s_memo = memo.forceClosure(combo, W, with_direction ? &d_memo : nullptr);
    const FcStatus s_call = forceClosure(W, with_direction ? &d_call : nullptr);
    ASSERT_EQ(s_memo, s_call) << where;
    for (int k = 0; k < 6; ++k)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(d_memo[k]), std::bit_cast<std::uint64_t>(d_call[k])) << where;
    if (s_call != FcStatus::ForceClosure) {
      ++not_fc;
      continue;
    }
    ++fc;
    const double eps = epsilonFastFullRank(W).epsilon;
    const double threshold = rng.uniform() < 0.1 ? -std::numeric_limits<double>::infinity() : eps * 2.0 * rng.uniform();
    expectSameBits(memo.epsilonFastAbove(combo, W, threshold), epsilonFastAbove(W, threshold), where);
  }
  EXPECT_GT(fc, 200);
  EXPECT_GT(not_fc, 200);
  // The memo was used and was overwritten: both hits and misses.
  const auto& c = memo.counters();
  EXPECT_GT(c.fc_hits, 500u);
  EXPECT_GT(c.fc_misses, 500u);
  EXPECT_GT(c.epsilon_hits, 50u);
  EXPECT_GT(c.epsilon_misses, 50u);
}

TEST(QualityMemo, LongCombinationsAreAnsweredWithoutTheMemo) {
  SplitMix64 rng(3);
  Pool pool{graspmap::test::randomEllipsoidContacts(rng, 6)};
  QualityMemo memo(2);
  const std::vector<std::uint32_t> six{0, 1, 2, 3, 4, 5};
  const WrenchSet W = pool.wrenches(six);
  EXPECT_EQ(memo.forceClosure(six, W, nullptr), forceClosure(W));
  expectSameBits(memo.epsilonFastAbove(six, W, 0.0), epsilonFastAbove(W, 0.0), "six contacts");
  EXPECT_EQ(memo.counters().fc_hits + memo.counters().fc_misses, 0u);
}

TEST(QualityMemo, RefusesATableSizeOutsideItsRange) {
  EXPECT_THROW_MSG(QualityMemo(0), graspmap::InputError, "slots_log2 = 0 is outside 1..26");
  EXPECT_THROW_MSG(QualityMemo(27), graspmap::InputError, "slots_log2 = 27 is outside 1..26");
}
