#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <functional>
#include <numbers>
#include <ostream>
#include <string>

#include "grasp_fixtures.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/grasp/quality_search.hpp"
#include "test_helpers.hpp"

using namespace graspmap::grasp;
using graspmap::SplitMix64;

namespace {
const QualityMethod kMethods[] = {QualityMethod::Fast, QualityMethod::Hull};

std::vector<Contact> sixAxisContacts() {
  std::vector<Contact> cs;
  for (int i = 0; i < 3; ++i)
    for (int s : {1, -1}) cs.push_back({s * Eigen::Vector3d::Unit(i), s * Eigen::Vector3d::Unit(i)});
  return cs;
}
}  // namespace

TEST(Wrench, TangentBasisIsNCrossTheLeastAlignedAxis) {
  // n = -x: |n_y| = |n_z| = 0, lowest index -> a = y; t1 = n x y = -z; t2 = n x t1 = -y.
  Eigen::Vector3d t1, t2;
  tangentBasis(-Eigen::Vector3d::UnitX(), t1, t2);
  EXPECT_EIGEN_NEAR(t1, -Eigen::Vector3d::UnitZ(), 1e-15);
  EXPECT_EIGEN_NEAR(t2, -Eigen::Vector3d::UnitY(), 1e-15);
}

TEST(Wrench, PrimitiveWrenchIsTheConeEdgeAndItsTorqueOverL) {
  // Contact at (0.1, 0, 0) with outward normal +x, c = 0, L = 0.2, mu = 0.5, m = 4:
  // f_0 = -x + 0.5 t1 = (-1, 0, -0.5), torque = (0.1,0,0) x f_0 / 0.2 = (0, 0.25, 0).
  const WrenchSet W = primitiveWrenches({{Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::UnitX()}}, {0.5, 4},
                                        Eigen::Vector3d::Zero(), 0.2);
  ASSERT_EQ(W.cols(), 4);
  Eigen::Matrix<double, 6, 1> expected;
  expected << -1, 0, -0.5, 0, 0.25, 0;
  EXPECT_LT((W.col(0) - expected).norm(), 1e-15);
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(W(0, k), -1.0);  // normal component 1 (L1 metric)
}

TEST(Wrench, ZeroFrictionTooFewEdgesZeroTorqueScaleAndZeroNormalsAreRefused) {
  const std::vector<Contact> one{{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}};
  EXPECT_THROW_MSG(primitiveWrenches(one, {0.0, 8}, Eigen::Vector3d::Zero(), 1.0), graspmap::InputError, "mu = 0");
  EXPECT_THROW_MSG(primitiveWrenches(one, {0.5, 2}, Eigen::Vector3d::Zero(), 1.0), graspmap::InputError, "edges = 2");
  EXPECT_THROW_MSG(primitiveWrenches(one, {0.5, 8}, Eigen::Vector3d::Zero(), 0.0), graspmap::InputError, "torque_scale");
  const std::vector<Contact> zero{{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  EXPECT_THROW_MSG(primitiveWrenches(zero, {0.5, 8}, Eigen::Vector3d::Zero(), 1.0), graspmap::InputError,
                   "contact 0: normal must be finite and non-zero");
}

TEST(Quality, CrossPolytopeIsOneOverSqrtSix) {
  // conv{+-e_i} in R^6: facets sum(s_i x_i) = 1 at distance 1/sqrt(6).
  WrenchSet X = WrenchSet::Zero(6, 12);
  for (int i = 0; i < 6; ++i) {
    X(i, 2 * i) = 1;
    X(i, 2 * i + 1) = -1;
  }
  for (QualityMethod m : kMethods) {
    const QualityResult r = epsilon(X, m);
    EXPECT_TRUE(r.forceClosure());
    EXPECT_NEAR(r.epsilon, 1.0 / std::sqrt(6.0), 1e-12) << toString(m);
  }
  EXPECT_NEAR(epsilonBruteForce(X).epsilon, 1.0 / std::sqrt(6.0), 1e-12);
  EXPECT_EQ(forceClosure(X), FcStatus::ForceClosure);
}

TEST(Quality, SphereWithSixAxisContactsHasEpsilonMuOverSqrtThree) {
  // Unit sphere, contacts at +-e_i, L = R = 1, m = 4. On a sphere the torque of f = n + mu t is
  // mu (n_out x t): every primitive wrench has one force coordinate -s (normal), one mu (friction)
  // and one torque coordinate of magnitude mu. In the pure-torque direction d = (0, b),
  // b = (+-1, +-1, +-1)/sqrt(3), the support is mu/sqrt(3), so epsilon <= mu/sqrt(3); every force
  // direction meets the normal components (support >= 1/sqrt(3) > mu/sqrt(3) for mu < 1) and
  // brute-force facet enumeration confirms that the pure-torque facets are the nearest:
  // epsilon = mu / sqrt(3).
  for (double mu : {0.2, 0.5, 0.9}) {
    const WrenchSet W = primitiveWrenches(sixAxisContacts(), {mu, 4}, Eigen::Vector3d::Zero(), 1.0);
    for (QualityMethod m : kMethods) {
      const QualityResult r = epsilon(W, m);
      EXPECT_TRUE(r.forceClosure());
      EXPECT_NEAR(r.epsilon, mu / std::sqrt(3.0), 1e-12) << "mu " << mu << " " << toString(m);
    }
    EXPECT_NEAR(epsilonBruteForce(W).epsilon, mu / std::sqrt(3.0), 1e-12);
  }
}

TEST(Quality, TwoContactsAreNeverForceClosure) {
  SplitMix64 rng(9);
  for (int t = 0; t < 200; ++t) {
    const WrenchSet W = primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, 2), {1.0, 8}, Eigen::Vector3d::Zero(), 0.05);
    EXPECT_EQ(forceClosure(W), FcStatus::RankDeficient);
    for (QualityMethod m : kMethods) {
      const QualityResult r = epsilon(W, m);
      EXPECT_FALSE(r.forceClosure());
      EXPECT_EQ(r.epsilon, 0.0);
    }
  }
}

TEST(Quality, AntipodalPairOutsideFrictionConeIsNotForceClosure) {
  // Box half-widths a = 0.05 (x), b = 0.03 (y). Pinch p1 = (-a, -d, 0) (normal -x) and
  // p2 = (a, d, 0) (normal +x): the line p1p2 is tan(theta) = d/a = 0.6 off the normals. A third
  // contact (0, b, 0) on the +y face. Torque about z of any equilibrium:
  // d (F1 + F2) = a (t1 - t2) + b s3 <= a mu (F1 + F2) + b mu F3 and F3 = t1 + t2 <= mu (F1 + F2),
  // so force closure needs d <= a mu + b mu^2: with mu = 0.3, 0.0177 < d = 0.03: not FC.
  const double a = 0.05, b = 0.03, d = 0.03;
  const std::vector<Contact> cs{{Eigen::Vector3d(-a, -d, 0), -Eigen::Vector3d::UnitX()},
                                {Eigen::Vector3d(a, d, 0), Eigen::Vector3d::UnitX()},
                                {Eigen::Vector3d(0, b, 0), Eigen::Vector3d::UnitY()}};
  const WrenchSet W = primitiveWrenches(cs, {0.3, 8}, Eigen::Vector3d::Zero(), 0.06);
  EXPECT_NE(forceClosure(W), FcStatus::ForceClosure);
  for (QualityMethod m : kMethods) EXPECT_FALSE(epsilon(W, m).forceClosure()) << toString(m);
  // Inside the cone (mu = 0.8 > tan(theta)) the same contacts hold the box.
  const WrenchSet W2 = primitiveWrenches(cs, {0.8, 8}, Eigen::Vector3d::Zero(), 0.06);
  EXPECT_EQ(forceClosure(W2), FcStatus::ForceClosure);
  EXPECT_TRUE(epsilon(W2, QualityMethod::Hull).forceClosure());
}

TEST(Quality, DegenerateSetsAreResultsNotCrashes) {
  EXPECT_EQ(epsilonFast(WrenchSet::Zero(6, 10)).status, FcStatus::RankDeficient);
  EXPECT_EQ(epsilonHull(WrenchSet::Zero(6, 10)).status, FcStatus::RankDeficient);
  EXPECT_EQ(epsilonFast(WrenchSet(6, 0)).status, FcStatus::RankDeficient);
  // Coplanar contacts with parallel normals: all forces along z -> rank 3 + torques: deficient.
  std::vector<Contact> flat;
  for (int i = 0; i < 4; ++i) flat.push_back({Eigen::Vector3d(0.01 * i, 0.02 * (i % 2), 0), Eigen::Vector3d::UnitZ()});
  const WrenchSet W = primitiveWrenches(flat, {0.5, 8}, Eigen::Vector3d::Zero(), 0.05);
  EXPECT_FALSE(epsilonFast(W).forceClosure());
  EXPECT_FALSE(epsilonHull(W).forceClosure());
}

TEST(Quality, WrenchCountAboveTheLimitIsRefusedBeforeTheHull) {
  WrenchSet W = WrenchSet::Random(6, kMaxQualityWrenches + 1);
  EXPECT_THROW_MSG((void)epsilon(W, QualityMethod::Hull), graspmap::InputError, "2049 primitive wrenches");
  EXPECT_THROW_MSG((void)epsilon(W, QualityMethod::Fast), graspmap::InputError, "limit of 2048");
}

TEST(Quality, FastEqualsHullOnThousandsOfRandomGrasps) {
  SplitMix64 rng(2026);
  int fc = 0, fallbacks = 0;
  for (int contacts : {3, 4}) {
    const int n = contacts == 3 ? 1200 : 600;
    for (int t = 0; t < n; ++t) {
      const WrenchSet W = primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, contacts), {0.5, 8},
                                            Eigen::Vector3d::Zero(), 0.05);
      const QualityResult h = epsilonHull(W);
      const QualityResult f = epsilonFast(W);
      ASSERT_EQ(f.forceClosure(), h.forceClosure()) << contacts << " contacts, grasp " << t;
      ASSERT_NEAR(f.epsilon, h.epsilon, 1e-9) << contacts << " contacts, grasp " << t;
      // The pre-test agrees with the hull's verdict.
      ASSERT_EQ(forceClosure(W) == FcStatus::ForceClosure, h.forceClosure()) << contacts << " contacts, grasp " << t;
      fc += h.forceClosure() ? 1 : 0;
      fallbacks += f.fell_back ? 1 : 0;
    }
  }
  EXPECT_GT(fc, 300);         // the sample exercises both verdicts
  EXPECT_LT(fallbacks, 18);   // the hull fallback stays rare (< 1 %)
}

TEST(Quality, BruteForceEqualsHullOnSmallSets) {
  SplitMix64 rng(77);
  int fc = 0;
  for (int t = 0; t < 150; ++t) {
    const WrenchSet W = primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, 3), {0.7, 4}, Eigen::Vector3d::Zero(), 0.05);
    const QualityResult b = epsilonBruteForce(W);
    const QualityResult h = epsilonHull(W);
    ASSERT_EQ(b.forceClosure(), h.forceClosure()) << t;
    ASSERT_NEAR(b.epsilon, h.epsilon, 1e-9) << t;
    fc += b.forceClosure() ? 1 : 0;
  }
  EXPECT_GT(fc, 10);
}

TEST(Quality, InvariantUnderRigidMotionOfObjectAndContacts) {
  SplitMix64 rng(5);
  const auto rotations = graspmap::test::axisRotations();
  ASSERT_EQ(rotations.size(), 24u);
  int tested = 0;
  for (int t = 0; t < 60 && tested < 20; ++t) {
    const auto cs = graspmap::test::randomEllipsoidContacts(rng, 4);
    const Eigen::Vector3d c(0.003, -0.002, 0.001);
    const QualityResult ref = epsilonFast(primitiveWrenches(cs, {0.5, 8}, c, 0.05));
    if (!ref.forceClosure()) continue;
    ++tested;
    const Eigen::Matrix3d& R = rotations[static_cast<std::size_t>(t) % rotations.size()];
    const Eigen::Vector3d shift(rng.normal(), rng.normal(), rng.normal());
    std::vector<Contact> moved;
    for (const auto& k : cs) moved.push_back({R * k.position + shift, R * k.normal});
    const QualityResult r = epsilonFast(primitiveWrenches(moved, {0.5, 8}, R * c + shift, 0.05));
    EXPECT_NEAR(r.epsilon, ref.epsilon, 1e-12);
  }
  EXPECT_EQ(tested, 20);
}

TEST(Quality, NonDecreasingInFriction) {
  SplitMix64 rng(6);
  for (int t = 0; t < 100; ++t) {
    const auto cs = graspmap::test::randomEllipsoidContacts(rng, 3);
    double prev = 0.0;
    for (double mu : {0.2, 0.4, 0.6, 0.8, 1.2}) {
      const double e = epsilonFast(primitiveWrenches(cs, {mu, 8}, Eigen::Vector3d::Zero(), 0.05)).epsilon;
      EXPECT_GE(e, prev - 1e-12) << "grasp " << t << " mu " << mu;
      prev = e;
    }
  }
}

TEST(Quality, LinfLiesBetweenL1AndContactsTimesL1) {
  // conv(U_i W_i) is inside the Minkowski sum of conv({0} U W_i) (choose zero for all contacts but
  // one), which is inside k conv(U_i W_i) for k contacts: eps_L1 <= eps_Linf <= k eps_L1.
  // Fast and hull agree on the Minkowski sum too.
  SplitMix64 rng(8);
  int checked = 0;
  for (int t = 0; t < 16; ++t) {
    const auto cs = graspmap::test::randomEllipsoidContacts(rng, 3);
    const WrenchSet W = primitiveWrenches(cs, {0.5, 6}, Eigen::Vector3d::Zero(), 0.05);
    const QualityResult l1 = epsilonFast(W);
    const QualityResult lf = epsilonLinf(W, 6, QualityMethod::Fast);
    const QualityResult lh = epsilonLinf(W, 6, QualityMethod::Hull);
    EXPECT_EQ(lf.forceClosure(), l1.forceClosure());
    EXPECT_NEAR(lf.epsilon, lh.epsilon, 1e-9);
    if (l1.forceClosure()) {
      EXPECT_GE(lf.epsilon, l1.epsilon - 1e-12);
      EXPECT_LE(lf.epsilon, 3 * l1.epsilon + 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1);
}

// The cheap bounds used to prune searches, against the qhull reference on random grasps:
// epsilonUpperBound() >= epsilon, <= 0 only for non-force-closure sets; separatedFromOrigin()
// never claims a force-closure set; epsilonFastAbove() equals the full expansion unless it stops
// early, and then the true epsilon is at most the threshold (and at most the reported bound).
TEST(Quality, PruningBoundsAreSoundOnRandomGrasps) {
  SplitMix64 rng(4242);
  int separated = 0, bounded_out = 0, stopped_early = 0, fc = 0;
  for (int t = 0; t < 800; ++t) {
    const WrenchSet W = primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, 3), {0.5, 8}, Eigen::Vector3d::Zero(), 0.05);
    const QualityResult h = epsilonHull(W);
    const double ub = epsilonUpperBound(W);
    if (h.forceClosure()) {
      ++fc;
      ASSERT_GE(ub, h.epsilon - 1e-12) << t;
      ASSERT_FALSE(separatedFromOrigin(W, 64)) << t;
      for (double frac : {0.5, 0.99, 1.01, 2.0}) {
        const double threshold = frac * h.epsilon;
        const QualityResult a = epsilonFastAbove(W, threshold);
        if (a.below_threshold) {
          ++stopped_early;
          ASSERT_LE(h.epsilon, threshold + 1e-12) << t;
          ASSERT_LE(h.epsilon, a.epsilon + 1e-12) << t;
          ASSERT_NEAR(a.direction.norm(), 1.0, 1e-12);
        } else {
          ASSERT_NEAR(a.epsilon, h.epsilon, 1e-9) << t;
        }
      }
    } else {
      Eigen::Matrix<double, 6, 1> d;
      if (separatedFromOrigin(W, 32, &d)) {
        ++separated;
        double hmax = -1e300;
        for (Eigen::Index i = 0; i < W.cols(); ++i) hmax = std::max(hmax, d.dot(W.col(i)));
        ASSERT_LT(hmax, 0.0) << t;  // a separating direction indeed
      }
      bounded_out += ub <= 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(fc, 100);
  EXPECT_GT(separated, 100);     // the cheap test decides most of the non-force-closure draws
  EXPECT_GT(bounded_out, 10);
  EXPECT_GT(stopped_early, 100);  // thresholds above epsilon stop the expansion early
}

// The bounding directions the searches learn from, against the qhull reference: supportBelow()
// claims epsilon < t only when the direction it returns has support below t (and the reference
// epsilon is below t too), and at t = 0 it answers as separatedFromOrigin(); a refusing NNLS test
// returns a unit direction along which W has (numerically) no positive support.
TEST(Quality, LearntDirectionsBoundEpsilonOnRandomGrasps) {
  SplitMix64 rng(777);
  int below = 0, refused = 0;
  auto support = [](const WrenchSet& W, const Eigen::Matrix<double, 6, 1>& d) {
    double h = -1e300;
    for (Eigen::Index i = 0; i < W.cols(); ++i) h = std::max(h, d.dot(W.col(i)));
    return h;
  };
  for (int t = 0; t < 600; ++t) {
    const WrenchSet W =
        primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, 3), {0.5, 8}, Eigen::Vector3d::Zero(), 0.05);
    const QualityResult h = epsilonHull(W);
    const double eps = h.forceClosure() ? h.epsilon : 0.0;
    Eigen::Matrix<double, 6, 1> d0, d1;
    ASSERT_EQ(supportBelow(W, 0.0, 32, &d0), separatedFromOrigin(W, 32, &d1)) << t;
    for (double threshold : {0.5 * eps, 1.5 * eps, 2.0 * eps + 0.01, -0.01}) {
      Eigen::Matrix<double, 6, 1> d;
      if (!supportBelow(W, threshold, 32, &d)) continue;
      ++below;
      ASSERT_NEAR(d.norm(), 1.0, 1e-12) << t;
      ASSERT_LT(support(W, d), threshold) << t;
      ASSERT_TRUE(!h.forceClosure() || eps < threshold + 1e-12) << t;
      ASSERT_TRUE(threshold > 0.0 || !h.forceClosure()) << t;
    }
    Eigen::Matrix<double, 6, 1> d;
    const FcStatus fc = forceClosure(W, &d);
    ASSERT_EQ(fc == FcStatus::ForceClosure, h.forceClosure()) << t;
    if (fc == FcStatus::NotForceClosure) {
      ++refused;
      ASSERT_NEAR(d.norm(), 1.0, 1e-12) << t;
      ASSERT_LE(support(W, d), 1e-9) << t;
    }
  }
  // A planar set (no torque about z, no force along z): rank deficient, the direction is the gap.
  WrenchSet P(6, 8);
  for (int i = 0; i < 8; ++i) {
    const double a = 0.25 * std::numbers::pi * i;
    P.col(i) << std::cos(a), std::sin(a), 0.0, 0.0, 0.0, 0.0;
  }
  P.row(3).setConstant(0.1);
  P.row(4).setConstant(-0.1);
  Eigen::Matrix<double, 6, 1> d;
  ASSERT_EQ(forceClosure(P, &d), FcStatus::RankDeficient);
  ASSERT_NEAR(d.norm(), 1.0, 1e-12);
  EXPECT_LE((P.transpose() * d).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(below, 200);
  EXPECT_GT(refused, 20);
}

// ---- One invariant battery, run on every grasp metric (manif's common_tester.h style) ------------
//
// Each metric is a function of the primitive wrenches; each invariant below is a property every
// metric must have, checked on random grasps (contacts on an ellipsoid, exact normals):
//   rigid motion  object and contacts moved together (the 24 axis rotations, under which the
//                 linearised cones rotate with the contacts, and a random translation): same epsilon
//   scaling       object, contacts and torque scale L scaled together: same epsilon (torques / L)
//   friction      epsilon non-decreasing in mu (each cone grows)
//   cone edges    epsilon non-decreasing from m to 2m edges (the 2m edge directions include the m)
//   reference     equal to an independent algorithm for the same quantity (fast vs qhull, qhull vs
//                 brute force) in value and verdict
//   two contacts  never force closure (no moment about the line through them)
namespace {

struct Metric {
  const char* name;
  /// The metric of primitive wrenches with `edges` columns per contact.
  std::function<QualityResult(const WrenchSet&, int edges)> eval;
  /// An independent algorithm for the same quantity.
  std::function<QualityResult(const WrenchSet&, int edges)> reference;
  int edges;   ///< base edge count (the edge invariant doubles it)
  int trials;  ///< random grasps per invariant
};

std::ostream& operator<<(std::ostream& os, const Metric& m) { return os << m.name; }

const Metric kMetrics[] = {
    {"L1Fast", [](const WrenchSet& W, int) { return epsilon(W, QualityMethod::Fast); },
     [](const WrenchSet& W, int) { return epsilonHull(W); }, 8, 40},
    {"L1Hull", [](const WrenchSet& W, int) { return epsilon(W, QualityMethod::Hull); },
     [](const WrenchSet& W, int) { return epsilon(W, QualityMethod::Fast); }, 8, 40},
    {"L1BruteForce", [](const WrenchSet& W, int) { return epsilonBruteForce(W); },
     [](const WrenchSet& W, int) { return epsilonHull(W); }, 4, 12},
    {"LinfFast", [](const WrenchSet& W, int e) { return epsilonLinf(W, e, QualityMethod::Fast); },
     [](const WrenchSet& W, int e) { return epsilonLinf(W, e, QualityMethod::Hull); }, 4, 16},
    {"LinfHull", [](const WrenchSet& W, int e) { return epsilonLinf(W, e, QualityMethod::Hull); },
     [](const WrenchSet& W, int e) { return epsilonLinf(W, e, QualityMethod::Fast); }, 4, 10},
};

constexpr double kBatteryTol = 1e-10;
constexpr double kTorqueScale = 0.05;

class MetricInvariants : public ::testing::TestWithParam<Metric> {
 protected:
  [[nodiscard]] QualityResult rate(const std::vector<Contact>& cs, double mu, int edges, const Eigen::Vector3d& c,
                                   double L) const {
    return GetParam().eval(primitiveWrenches(cs, {mu, edges}, c, L), edges);
  }
  /// The next random 3-contact grasp that is force closure for the reference at (mu, edges).
  std::vector<Contact> forceClosureGrasp(SplitMix64& rng, double mu, int edges) const {
    for (int k = 0; k < 1000; ++k) {
      auto cs = graspmap::test::randomEllipsoidContacts(rng, 3);
      if (epsilonHull(primitiveWrenches(cs, {mu, edges}, Eigen::Vector3d::Zero(), kTorqueScale)).forceClosure()) return cs;
    }
    ADD_FAILURE() << "no force-closure grasp in 1000 draws";
    return {};
  }
};

}  // namespace

TEST_P(MetricInvariants, RigidMotionOfObjectAndContactsLeavesEpsilonUnchanged) {
  const Metric& m = GetParam();
  SplitMix64 rng(5);
  const auto rotations = graspmap::test::axisRotations();
  for (int t = 0; t < m.trials; ++t) {
    const auto cs = forceClosureGrasp(rng, 0.5, m.edges);
    const Eigen::Vector3d c(0.003, -0.002, 0.001);
    const QualityResult ref = rate(cs, 0.5, m.edges, c, kTorqueScale);
    ASSERT_TRUE(ref.forceClosure()) << m.name << " grasp " << t;
    const Eigen::Matrix3d& R = rotations[static_cast<std::size_t>(t) % rotations.size()];
    const Eigen::Vector3d shift(rng.normal(), rng.normal(), rng.normal());
    std::vector<Contact> moved;
    for (const auto& k : cs) moved.push_back({R * k.position + shift, R * k.normal});
    EXPECT_NEAR(rate(moved, 0.5, m.edges, R * c + shift, kTorqueScale).epsilon, ref.epsilon, kBatteryTol)
        << m.name << " grasp " << t;
  }
}

TEST_P(MetricInvariants, ScalingObjectContactsAndTorqueScaleLeavesEpsilonUnchanged) {
  const Metric& m = GetParam();
  SplitMix64 rng(15);
  for (int t = 0; t < m.trials; ++t) {
    const auto cs = forceClosureGrasp(rng, 0.5, m.edges);
    const Eigen::Vector3d c(0.002, 0.001, -0.003);
    const double ref = rate(cs, 0.5, m.edges, c, kTorqueScale).epsilon;
    for (double s : {0.01, 7.0}) {
      std::vector<Contact> scaled;
      for (const auto& k : cs) scaled.push_back({s * k.position, k.normal});
      EXPECT_NEAR(rate(scaled, 0.5, m.edges, s * c, s * kTorqueScale).epsilon, ref, kBatteryTol)
          << m.name << " grasp " << t << " scale " << s;
    }
  }
}

TEST_P(MetricInvariants, EpsilonIsNonDecreasingInFriction) {
  const Metric& m = GetParam();
  SplitMix64 rng(6);
  int fc = 0;
  for (int t = 0; t < m.trials; ++t) {
    const auto cs = graspmap::test::randomEllipsoidContacts(rng, 3);
    double prev = 0.0;
    for (double mu : {0.2, 0.4, 0.6, 0.8, 1.2}) {
      const QualityResult r = rate(cs, mu, m.edges, Eigen::Vector3d::Zero(), kTorqueScale);
      EXPECT_GE(r.epsilon, prev - kBatteryTol) << m.name << " grasp " << t << " mu " << mu;
      prev = r.epsilon;
      fc += r.forceClosure() ? 1 : 0;
    }
  }
  EXPECT_GT(fc, m.trials / 2) << m.name;  // the sample exercises force-closure grasps
}

TEST_P(MetricInvariants, EpsilonIsNonDecreasingFromMToTwoMConeEdges) {
  const Metric& m = GetParam();
  SplitMix64 rng(16);
  int fc = 0;
  for (int t = 0; t < m.trials; ++t) {
    const auto cs = graspmap::test::randomEllipsoidContacts(rng, 3);
    const QualityResult coarse = rate(cs, 0.6, m.edges, Eigen::Vector3d::Zero(), kTorqueScale);
    const QualityResult fine = rate(cs, 0.6, 2 * m.edges, Eigen::Vector3d::Zero(), kTorqueScale);
    EXPECT_GE(fine.epsilon, coarse.epsilon - kBatteryTol) << m.name << " grasp " << t;
    if (coarse.forceClosure()) {
      EXPECT_TRUE(fine.forceClosure()) << m.name << " grasp " << t;
    }
    fc += coarse.forceClosure() ? 1 : 0;
  }
  EXPECT_GT(fc, 0) << m.name;
}

TEST_P(MetricInvariants, EpsilonEqualsAnIndependentReference) {
  const Metric& m = GetParam();
  SplitMix64 rng(26);
  int fc = 0;
  for (int t = 0; t < 2 * m.trials; ++t) {
    const WrenchSet W = primitiveWrenches(graspmap::test::randomEllipsoidContacts(rng, 3), {0.5, m.edges},
                                          Eigen::Vector3d::Zero(), kTorqueScale);
    const QualityResult a = m.eval(W, m.edges), b = m.reference(W, m.edges);
    ASSERT_EQ(a.forceClosure(), b.forceClosure()) << m.name << " grasp " << t;
    EXPECT_NEAR(a.epsilon, b.epsilon, 1e-9) << m.name << " grasp " << t;
    fc += a.forceClosure() ? 1 : 0;
  }
  EXPECT_GT(fc, 0) << m.name;
}

TEST_P(MetricInvariants, TwoContactsAreNeverForceClosure) {
  const Metric& m = GetParam();
  SplitMix64 rng(36);
  for (int t = 0; t < m.trials; ++t) {
    const QualityResult r = rate(graspmap::test::randomEllipsoidContacts(rng, 2), 1.0, m.edges, Eigen::Vector3d::Zero(),
                                 kTorqueScale);
    EXPECT_FALSE(r.forceClosure()) << m.name << " grasp " << t;
    EXPECT_EQ(r.epsilon, 0.0) << m.name << " grasp " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryMetric, MetricInvariants, ::testing::ValuesIn(kMetrics),
                         [](const ::testing::TestParamInfo<Metric>& p) { return std::string(p.param.name); });

// hasFullRank() answers most sets by a trace certificate before its eigensolver: on random wrench
// sets squeezed along a random direction by factors from 1 to 1e-10 its answer equals the singular
// values' ratio against 1e-7 computed by an SVD, away from the boundary itself.
TEST(Quality, RankTestEqualsTheSingularValueRatio) {
  SplitMix64 rng(41);
  int deficient = 0, full = 0;
  for (int t = 0; t < 300; ++t) {
    WrenchSet W(6, 24);
    for (Eigen::Index i = 0; i < W.size(); ++i) W.data()[i] = rng.normal();
    Eigen::Matrix<double, 6, 1> d;
    for (int k = 0; k < 6; ++k) d[k] = rng.normal();
    d.normalize();
    const double squeeze = std::pow(10.0, -10.0 * rng.uniform());
    W = (Eigen::Matrix<double, 6, 6>::Identity() - (1.0 - squeeze) * d * d.transpose()) * W;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
    const double ratio = svd.singularValues()(5) / svd.singularValues()(0);
    if (ratio > 0.5e-7 && ratio < 2e-7) continue;  // the boundary: round-off may decide either way
    ASSERT_EQ(hasFullRank(W), ratio > 1e-7) << t << " ratio " << ratio;
    (ratio > 1e-7 ? full : deficient) += 1;
  }
  EXPECT_GT(full, 50);
  EXPECT_GT(deficient, 50);
}
