#include "graspmap/grasp/icr.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/object/object_model.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using namespace graspmap::grasp;

namespace {

struct Scene {
  object::ObjectModel model;
  object::NeighbourGraph graph;
  IcrProblem problem;
  std::vector<std::uint32_t> prototype;
};

/// A box-like object (non-uniform faces) with a prototype found by the deterministic search.
const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.004;
    sc.model = object::buildObjectModel(object::makeCylinder(0.035, 0.1, 48), "cyl", opt);
    sc.graph = object::buildNeighbourGraph(sc.model.samples.points, object::defaultNeighbourRadius(sc.model.samples.points));
    sc.problem = {&sc.model.samples, &sc.graph, sc.model.center_of_mass, sc.model.torque_scale};
    std::vector<std::uint32_t> all(sc.model.samples.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
    PrototypeOptions po;
    po.seed = 42;
    const PrototypeResult pr = findPrototype(sc.problem, {all, all, all}, po);
    EXPECT_TRUE(pr.found);
    sc.prototype = pr.contacts;
    return sc;
  }();
  return s;
}

bool subset(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  return std::includes(b.begin(), b.end(), a.begin(), a.end());
}

}  // namespace

TEST(Icr, RegionsContainPrototypeAndAreNonTrivial) {
  const Scene& s = scene();
  const IcrResult r = computeIcr(s.problem, s.prototype, {0.5, {0.5, 8}});
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_NEAR(r.rho, 0.5 * r.epsilon_prototype, 1e-15);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::binary_search(r.regions[i].begin(), r.regions[i].end(), s.prototype[i]));
    EXPECT_GT(r.regions[i].size(), 1u) << "finger " << i;
    double area = 0.0;
    for (auto k : r.regions[i]) area += s.model.samples.areas[k];
    EXPECT_DOUBLE_EQ(r.areas[i], area);
  }
}

TEST(Icr, EveryGraspFromTheRegionsHasAtLeastRho) {
  // The ICR guarantee, checked with the qhull reference on many draws.
  const Scene& s = scene();
  const IcrOptions opt{0.5, {0.5, 8}};
  const IcrResult r = computeIcr(s.problem, s.prototype, opt);
  ASSERT_TRUE(r.ok);
  SplitMix64 rng(1);
  for (int t = 0; t < 400; ++t) {
    std::vector<std::uint32_t> g(3);
    for (std::size_t i = 0; i < 3; ++i) g[i] = r.regions[i][rng.next() % r.regions[i].size()];
    const QualityResult q = epsilonHull(sampleWrenches(s.problem, g, opt.contact));
    ASSERT_TRUE(q.forceClosure()) << "draw " << t;
    ASSERT_GE(q.epsilon, r.rho - 1e-12) << "draw " << t;
  }
}

TEST(Icr, RegionsDoNotShrinkWhenQualityFractionDecreases) {
  const Scene& s = scene();
  std::vector<std::vector<std::uint32_t>> prev;
  for (double q : {0.9, 0.7, 0.5, 0.3}) {
    const IcrResult r = computeIcr(s.problem, s.prototype, {q, {0.5, 8}});
    ASSERT_TRUE(r.ok);
    if (!prev.empty()) {
      for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(subset(prev[i], r.regions[i])) << "q " << q << " finger " << i;
    }
    prev = r.regions;
  }
}

TEST(Icr, ReachableRegionsAreSubsetsOfUnrestrictedOnes) {
  const Scene& s = scene();
  const IcrResult full = computeIcr(s.problem, s.prototype, {0.5, {0.5, 8}});
  // Each finger may use only the samples within 15 mm of its prototype contact.
  std::vector<std::vector<char>> allowed(3, std::vector<char>(s.model.samples.size(), 0));
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < s.model.samples.size(); ++k)
      allowed[i][k] = (s.model.samples.points[k] - s.model.samples.points[s.prototype[i]]).norm() < 0.015;
  const IcrResult reach = computeIcr(s.problem, s.prototype, {0.5, {0.5, 8}}, &allowed);
  ASSERT_TRUE(reach.ok);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(subset(reach.regions[i], full.regions[i]));
    for (auto k : reach.regions[i]) EXPECT_TRUE(allowed[i][k]);
  }
  // A prototype contact a finger cannot reach gives no regions.
  allowed[1][s.prototype[1]] = 0;
  const IcrResult none = computeIcr(s.problem, s.prototype, {0.5, {0.5, 8}}, &allowed);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.failure.find("not reachable"), std::string::npos);
}

TEST(Icr, NotForceClosurePrototypeGivesNoRegionsAndFractionsOutsideZeroOneAreRefused) {
  const Scene& s = scene();
  const std::vector<std::uint32_t> same{s.prototype[0], s.prototype[0], s.prototype[0]};
  const IcrResult r = computeIcr(s.problem, same, {0.5, {0.5, 8}});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("not force closure"), std::string::npos);
  EXPECT_THROW_MSG((void)computeIcr(s.problem, s.prototype, {0.0, {0.5, 8}}), InputError, "quality_fraction = 0");
  EXPECT_THROW_MSG((void)computeIcr(s.problem, s.prototype, {1.5, {0.5, 8}}), InputError, "quality_fraction = 1.5");
}

TEST(Prototype, DeterministicAndForceClosure) {
  const Scene& s = scene();
  std::vector<std::uint32_t> all(s.model.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  PrototypeOptions po;
  po.seed = 42;
  const PrototypeResult a = findPrototype(s.problem, {all, all, all}, po);
  const PrototypeResult b = findPrototype(s.problem, {all, all, all}, po);
  ASSERT_TRUE(a.found);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.epsilon, b.epsilon);
  const QualityResult q = epsilonHull(sampleWrenches(s.problem, a.contacts, po.contact));
  EXPECT_NEAR(q.epsilon, a.epsilon, 1e-9);
  // Improvement never loses quality against the initial draws alone.
  PrototypeOptions no_improve = po;
  no_improve.improve_rounds = 0;
  EXPECT_GE(a.epsilon, findPrototype(s.problem, {all, all, all}, no_improve).epsilon);
  // A finger without candidates: no grasp.
  EXPECT_FALSE(findPrototype(s.problem, {all, {}, all}, po).found);
}

// The bounds that cut draws early (remembered directions, fixed-direction bound, Frank-Wolfe
// separation, the expansion's threshold) never change the search's result: the real search with
// and without them (PrototypeOptions::prune), from the same seeds.
TEST(Prototype, PruningGivesTheUnprunedResult) {
  const Scene& s = scene();
  SplitMix64 rng(9);
  int found = 0, pruned = 0;
  for (int t = 0; t < 40; ++t) {
    // Random candidate subsets per finger, as reachability would give.
    std::vector<std::vector<std::uint32_t>> cand(3);
    for (auto& c : cand) {
      for (std::uint32_t i = 0; i < s.model.samples.size(); ++i)
        if (rng.uniform() < 0.3) c.push_back(i);
    }
    PrototypeOptions po;
    po.seed = 100 + static_cast<std::uint64_t>(t);
    po.initial_tries = 16;
    po.improve_rounds = 1;
    po.candidates_per_round = 8;
    const PrototypeResult fast = findPrototype(s.problem, cand, po);
    PrototypeOptions unpruned = po;
    unpruned.prune = false;
    const PrototypeResult ref = findPrototype(s.problem, cand, unpruned);
    EXPECT_EQ(ref.bounded + ref.separated, 0) << t;  // the switch turns every cut off
    ASSERT_EQ(fast.found, ref.found) << t;
    EXPECT_EQ(fast.contacts, ref.contacts) << t;
    EXPECT_EQ(fast.epsilon, ref.epsilon) << t;
    found += fast.found ? 1 : 0;
    pruned += fast.bounded + fast.separated;
  }
  EXPECT_GT(found, 10);
  EXPECT_GT(pruned, 100);  // the pruning is exercised
}

// The same with the generator's settings (opposition sweep, every candidate in the improvement
// sweeps) and an acceptance test, which the old test-private unpruned copy could not follow.
TEST(Prototype, PruningGivesTheUnprunedResultWithTheGeneratorsSweepsAndAnAcceptTest) {
  const Scene& s = scene();
  SplitMix64 rng(19);
  int found = 0;
  for (int t = 0; t < 6; ++t) {
    std::vector<std::vector<std::uint32_t>> cand(3);
    for (auto& c : cand) {
      for (std::uint32_t i = 0; i < s.model.samples.size(); ++i)
        if (rng.uniform() < 0.1) c.push_back(i);
    }
    PrototypeOptions po;
    po.seed = 300 + static_cast<std::uint64_t>(t);
    po.initial_tries = 8;
    po.opposition_sweep = true;
    po.sweep_all = true;
    po.accept = [](const std::vector<std::uint32_t>& contacts) { return contacts[1] % 3 != 0; };
    const PrototypeResult fast = findPrototype(s.problem, cand, po);
    PrototypeOptions unpruned = po;
    unpruned.prune = false;
    const PrototypeResult ref = findPrototype(s.problem, cand, unpruned);
    ASSERT_EQ(fast.found, ref.found) << t;
    EXPECT_EQ(fast.contacts, ref.contacts) << t;
    EXPECT_EQ(fast.epsilon, ref.epsilon) << t;
    EXPECT_LT(fast.evaluations, ref.evaluations) << t;  // the cuts do save work
    if (fast.found) {
      EXPECT_NE(fast.contacts[1] % 3, 0u) << t;
    }
    found += fast.found ? 1 : 0;
  }
  EXPECT_GE(found, 3);
}

// The search zones from the own hull give exactly qhull's regions (the reference), over many
// force-closure prototypes, quality fractions and cone discretisations; the own hull answers
// every one of them (no fallback to qhull).
TEST(Icr, OwnHullGivesQhullsRegions) {
  const Scene& s = scene();
  SplitMix64 rng(5);
  const auto n = static_cast<std::uint32_t>(s.model.samples.size());
  int compared = 0;
  for (int t = 0; t < 3000 && compared < 120; ++t) {
    const std::vector<std::uint32_t> proto{static_cast<std::uint32_t>(rng.next() % n),
                                           static_cast<std::uint32_t>(rng.next() % n),
                                           static_cast<std::uint32_t>(rng.next() % n)};
    IcrOptions opt{t % 3 == 0 ? 0.3 : (t % 3 == 1 ? 0.5 : 0.9), {0.5, t % 4 == 0 ? 4 : 8}};
    const IcrResult own = computeIcr(s.problem, proto, opt);
    opt.qhull_reference = true;
    const IcrResult ref = computeIcr(s.problem, proto, opt);
    ASSERT_EQ(own.ok, ref.ok) << t << " " << own.failure << " / " << ref.failure;
    if (!own.ok) continue;
    EXPECT_FALSE(own.used_qhull) << t;
    EXPECT_TRUE(ref.used_qhull);
    EXPECT_NEAR(own.epsilon_prototype, ref.epsilon_prototype, 1e-12 * ref.epsilon_prototype) << t;
    EXPECT_EQ(own.regions, ref.regions) << t;
    ++compared;
  }
  EXPECT_EQ(compared, 120);
}
