#include "graspmap/grasp/support_bounds.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/core/random.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/object/object_model.hpp"

using namespace graspmap;
using namespace graspmap::grasp;

namespace {

struct Scene {
  object::ObjectModel model;
  object::NeighbourGraph graph;
  IcrProblem problem;
  ContactModel contact{0.5, 8};
  SupportBounds bounds;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.006;
    sc.model = object::buildObjectModel(object::makeBox(Eigen::Vector3d(0.05, 0.07, 0.09)), "box", opt);
    sc.graph = object::buildNeighbourGraph(sc.model.samples.points, object::defaultNeighbourRadius(sc.model.samples.points));
    sc.problem = {&sc.model.samples, &sc.graph, sc.model.center_of_mass, sc.model.torque_scale};
    sc.bounds = SupportBounds(sc.problem, sc.contact);
    return sc;
  }();
  return s;
}

std::vector<std::uint32_t> randomList(SplitMix64& rng, std::size_t n, std::size_t of) {
  std::vector<std::uint32_t> out;
  while (out.size() < n) {
    const auto c = static_cast<std::uint32_t>(rng.next() % of);
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

/// Brute force: every combination, epsilon by the full qhull hull, the best accepted one.
double bruteBest(const Scene& s, const std::vector<std::vector<std::uint32_t>>& lists,
                 const std::function<bool(const std::vector<std::uint32_t>&)>& accept) {
  double best = 0.0;
  std::vector<std::uint32_t> c(3);
  for (auto a : lists[0])
    for (auto b : lists[1])
      for (auto d : lists[2]) {
        c = {a, b, d};
        const WrenchSet W = sampleWrenches(s.problem, c, s.contact);
        if (forceClosure(W) != FcStatus::ForceClosure) continue;
        const QualityResult q = epsilonHull(W);
        if (q.forceClosure() && q.epsilon > best && (!accept || accept(c))) best = q.epsilon;
      }
  return best;
}

}  // namespace

// h_s(d) is the support of the sample's own cone-edge wrenches, and the fixed directions bound
// epsilon: for any combination, epsilon <= max over its contacts of h_c(d_k), for every k.
TEST(SupportBounds, SupportValuesBoundEpsilon) {
  const Scene& s = scene();
  SplitMix64 rng(3);
  const std::size_t n = s.model.samples.size();
  ASSERT_EQ(s.bounds.samples(), n);
  for (int t = 0; t < 50; ++t) {
    const auto smp = static_cast<std::uint32_t>(rng.next() % n);
    Eigen::Matrix<double, 6, 1> d;
    for (int k = 0; k < 6; ++k) d[k] = rng.uniform() - 0.5;
    const WrenchSet W = sampleWrenches(s.problem, {smp}, s.contact);
    EXPECT_NEAR(s.bounds.supportAlong(smp, d), (d.transpose() * W).maxCoeff(), 1e-15);
  }
  int fc = 0;
  for (int t = 0; t < 400; ++t) {
    const auto c = randomList(rng, 3, n);
    const QualityResult q = epsilonHull(sampleWrenches(s.problem, c, s.contact));
    if (!q.forceClosure()) continue;
    for (int k = 0; k < SupportBounds::kDirections; ++k) {
      const double h = std::max({s.bounds.support(c[0], k), s.bounds.support(c[1], k), s.bounds.support(c[2], k)});
      ASSERT_LE(q.epsilon, h + 1e-12) << "direction " << k;
    }
    // The masks: a bit set for every contact means epsilon below that threshold.
    std::uint64_t m[3][SupportBounds::kWords];
    const double threshold = 0.02;
    for (int i = 0; i < 3; ++i) s.bounds.mask(c[static_cast<std::size_t>(i)], threshold, m[i]);
    for (int w = 0; w < SupportBounds::kWords; ++w)
      if ((m[0][w] & m[1][w] & m[2][w]) != 0) {
        EXPECT_LT(q.epsilon, threshold);
      }
    ++fc;
  }
  EXPECT_GT(fc, 20);  // the sample holds force-closure grasps to bound
}

// The pruned enumeration finds the brute-force optimum (epsilon by qhull), from scratch and from a
// given best, and never returns a combination the acceptance test refuses.
TEST(SupportBounds, EnumerationEqualsBruteForce) {
  const Scene& s = scene();
  SplitMix64 rng(11);
  const std::size_t n = s.model.samples.size();
  int found = 0;
  for (int t = 0; t < 10; ++t) {
    const std::vector<std::vector<std::uint32_t>> lists{randomList(rng, 8, n), randomList(rng, 9, n), randomList(rng, 7, n)};
    EnumerateCounters cnt;
    const PrototypeResult r = enumerateBest(s.problem, s.bounds, lists, s.contact, nullptr, {}, &cnt);
    const double brute = bruteBest(s, lists, nullptr);
    EXPECT_EQ(r.found, brute > 0.0) << "trial " << t;
    EXPECT_NEAR(r.epsilon, brute, 1e-9) << "trial " << t;
    EXPECT_EQ(cnt.combinations, 8u * 9u * 7u);
    if (!r.found) continue;
    ++found;
    // The answer is one of the combinations and its epsilon is its own.
    for (std::size_t f = 0; f < 3; ++f)
      EXPECT_NE(std::find(lists[f].begin(), lists[f].end(), r.contacts[f]), lists[f].end());
    EXPECT_NEAR(epsilonHull(sampleWrenches(s.problem, r.contacts, s.contact)).epsilon, r.epsilon, 1e-9);
    // From a best above the optimum: nothing better, the start returned unchanged.
    PrototypeResult high;
    high.epsilon = brute + 1e-3;
    const PrototypeResult h = enumerateBest(s.problem, s.bounds, lists, s.contact, nullptr, high);
    EXPECT_FALSE(h.found);
    EXPECT_EQ(h.epsilon, high.epsilon);
    // Refuse the optimum's thumb contact: the best of the rest.
    const std::uint32_t banned = r.contacts[0];
    const auto accept = [banned](const std::vector<std::uint32_t>& c) { return c[0] != banned; };
    // The acceptance test is asked of every combination the masks leave, before any exact test;
    // the counters say how many were asked and refused.
    std::uint64_t asked = 0, refused = 0;
    const auto counting = [&](const std::vector<std::uint32_t>& c) {
      ++asked;
      refused += accept(c) ? 0 : 1;
      return accept(c);
    };
    EnumerateCounters ca;
    const PrototypeResult a = enumerateBest(s.problem, s.bounds, lists, s.contact, counting, {}, &ca);
    EXPECT_NEAR(a.epsilon, bruteBest(s, lists, accept), 1e-9);
    EXPECT_EQ(ca.evaluated, asked);
    EXPECT_EQ(ca.refused, refused);
    EXPECT_EQ(ca.combinations, ca.pruned + ca.evaluated);
    EXPECT_GT(refused, 0u);  // the banned thumb contact meets every other combination once unpruned
    if (a.found) {
      EXPECT_NE(a.contacts[0], banned);
    }
  }
  EXPECT_GE(found, 4);
}

// Ties: the result is the first of the best combinations in candidate order (finger 0 most
// significant), whatever the start. Two fingers share their candidates, so every combination has a
// twin with the same contacts swapped (the same wrenches: a tie, or a difference in the last bits).
// From the twin of the answer, and from each of the twenty best combinations as the start, the
// enumeration returns the same combination; the lists are not sorted, so the order is the lists'.
TEST(SupportBounds, TiesGoToTheFirstInCandidateOrderFromAnyStart) {
  const Scene& s = scene();
  SplitMix64 rng(31);
  const std::size_t n = s.model.samples.size();
  int checked = 0, ties = 0;
  for (int t = 0; t < 6; ++t) {
    const std::vector<std::uint32_t> shared = randomList(rng, 8, n);
    const std::vector<std::vector<std::uint32_t>> lists{shared, shared, randomList(rng, 7, n)};
    const PrototypeResult r0 = enumerateBest(s.problem, s.bounds, lists, s.contact, nullptr, {});
    if (!r0.found) continue;
    // Every force-closure combination with its epsilon as enumerateBest computes it.
    std::vector<std::pair<double, std::vector<std::uint32_t>>> all;
    for (auto a : lists[0])
      for (auto b : lists[1])
        for (auto c : lists[2]) {
          const std::vector<std::uint32_t> combo{a, b, c};
          const QualityResult q = epsilonFast(sampleWrenches(s.problem, combo, s.contact));
          if (q.forceClosure()) all.emplace_back(q.epsilon, combo);
        }
    std::stable_sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    ASSERT_FALSE(all.empty());
    EXPECT_EQ(r0.epsilon, all.front().first) << t;
    // The first in list order among those with the best epsilon.
    std::vector<std::uint32_t> first;
    for (auto a : lists[0])
      for (auto b : lists[1])
        for (auto c : lists[2])
          if (first.empty())
            for (const auto& [e, combo] : all)
              if (e == r0.epsilon && combo == std::vector<std::uint32_t>{a, b, c}) first = combo;
    EXPECT_EQ(r0.contacts, first) << t;
    std::vector<std::vector<std::uint32_t>> starts{{r0.contacts[1], r0.contacts[0], r0.contacts[2]}};
    for (std::size_t k = 0; k < all.size() && k < 20; ++k) starts.push_back(all[k].second);
    for (const auto& st : starts) {
      PrototypeResult start;
      start.found = true;
      start.contacts = st;
      start.epsilon = epsilonFast(sampleWrenches(s.problem, st, s.contact)).epsilon;
      ties += start.epsilon == r0.epsilon && st != r0.contacts ? 1 : 0;
      const PrototypeResult r = enumerateBest(s.problem, s.bounds, lists, s.contact, nullptr, start);
      ASSERT_EQ(r.contacts, r0.contacts) << t;
      ASSERT_EQ(r.epsilon, r0.epsilon) << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 60);
  EXPECT_GT(ties, 0);  // exact ties do occur (starts that a strict "better" would keep)
}

// The masks (vectorised where SSE2 is available) set bit k exactly when h_s(d_k) < threshold -
// 1e-12, for thresholds across the supports' range; the separating masks are the masks at 0.
TEST(SupportBounds, MasksAreTheDefinitionBitForBit) {
  const Scene& s = scene();
  SplitMix64 rng(37);
  for (int t = 0; t < 200; ++t) {
    const auto smp = static_cast<std::uint32_t>(rng.next() % s.model.samples.size());
    const double threshold = t == 0 ? 0.0 : -0.5 + rng.uniform();
    std::uint64_t m[SupportBounds::kWords];
    s.bounds.mask(smp, threshold, m);
    for (int k = 0; k < SupportBounds::kDirections; ++k)
      ASSERT_EQ((m[k / 64] >> (k % 64)) & 1u, s.bounds.support(smp, k) < threshold - 1e-12 ? 1u : 0u)
          << t << " bit " << k;
    s.bounds.mask(smp, 0.0, m);
    for (int w = 0; w < SupportBounds::kWords; ++w) ASSERT_EQ(s.bounds.separatingMask(smp)[w], m[w]);
  }
}
