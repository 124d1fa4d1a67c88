#include "graspmap/sim/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

std::vector<double> randomSample(SplitMix64& rng, std::size_t n, double shift) {
  std::vector<double> v(n);
  for (auto& x : v) x = shift + rng.normal();
  return v;
}

}  // namespace

TEST(Stats, IncompleteBetaMatchesClosedForms) {
  for (const double x : {0.0, 0.01, 0.2, 0.5, 0.77, 0.999, 1.0}) {
    for (const double b : {0.5, 1.0, 3.0, 17.0}) {
      EXPECT_NEAR(sim::regularizedIncompleteBeta(1.0, b, x), 1.0 - std::pow(1.0 - x, b), 1e-13) << x << " " << b;
      EXPECT_NEAR(sim::regularizedIncompleteBeta(b, 1.0, x), std::pow(x, b), 1e-13) << x << " " << b;
      // Symmetry I_x(a, b) = 1 - I_{1-x}(b, a).
      EXPECT_NEAR(sim::regularizedIncompleteBeta(2.5, b, x), 1.0 - sim::regularizedIncompleteBeta(b, 2.5, 1.0 - x),
                  1e-13);
    }
    // I_x(1/2, 1/2) = (2/pi) asin(sqrt(x)); I_{1/2}(a, a) = 1/2.
    EXPECT_NEAR(sim::regularizedIncompleteBeta(0.5, 0.5, x), 2.0 / std::numbers::pi * std::asin(std::sqrt(x)), 1e-13);
  }
  for (const double a : {0.5, 4.0, 30.0}) EXPECT_NEAR(sim::regularizedIncompleteBeta(a, a, 0.5), 0.5, 1e-13);
  // Values from mpmath.betainc(regularized=True) at 30 digits.
  EXPECT_NEAR(sim::regularizedIncompleteBeta(10, 20, 0.4), 0.785318389762826177712, 1e-12);
  EXPECT_NEAR(sim::regularizedIncompleteBeta(2.5, 0.5, 0.3), 0.0189271240719456516535, 1e-13);
  EXPECT_THROW_MSG((void)sim::regularizedIncompleteBeta(0.0, 1.0, 0.5), InputError, "a > 0");
  EXPECT_THROW_MSG((void)sim::regularizedIncompleteBeta(1.0, 1.0, 1.5), InputError, "x in [0, 1]");
}

TEST(Stats, StudentTwoSidedPMatchesKnownValues) {
  // t = 2.0 with 10 degrees of freedom: p = 0.0734 (tables; mpmath 0.07338803477074).
  EXPECT_NEAR(sim::studentTwoSidedP(2.0, 10), 0.0733880347707404, 1e-12);
  EXPECT_NEAR(sim::studentTwoSidedP(-2.0, 10), 0.0733880347707404, 1e-12);
  for (const double t : {0.0, 0.3, 1.0, 2.0, 7.5, 100.0}) {
    // df = 1 (Cauchy): 1 - (2/pi) atan|t|; df = 2: 1 - |t| / sqrt(2 + t^2).
    EXPECT_NEAR(sim::studentTwoSidedP(t, 1), 1.0 - 2.0 / std::numbers::pi * std::atan(t), 1e-13) << t;
    EXPECT_NEAR(sim::studentTwoSidedP(t, 2), 1.0 - t / std::sqrt(2.0 + t * t), 1e-13) << t;
    // F(1, df) is t^2.
    EXPECT_NEAR(sim::fUpperTail(t * t, 1, 17), sim::studentTwoSidedP(t, 17), 1e-13) << t;
  }
  // The tables' critical values: t(17) = 2.110 at p = 0.05, 2.898 at 0.01.
  EXPECT_NEAR(sim::studentTwoSidedP(2.1098155778, 17), 0.05, 1e-8);
  EXPECT_NEAR(sim::studentTwoSidedP(2.8982305197, 17), 0.01, 1e-8);
  EXPECT_EQ(sim::studentTwoSidedP(INFINITY, 17), 0.0);
  EXPECT_TRUE(std::isnan(sim::studentTwoSidedP(NAN, 17)));
}

TEST(Stats, FUpperTailMatchesClosedFormsAndTables) {
  // d1 = 2: P(F >= f) = (1 + 2 f / d2)^(-d2 / 2).
  for (const double f : {0.1, 1.0, 3.5, 18.0, 250.0})
    for (const double d2 : {1.0, 4.0, 34.0})
      EXPECT_NEAR(sim::fUpperTail(f, 2, d2), std::pow(1.0 + 2.0 * f / d2, -d2 / 2.0), 1e-13) << f << " " << d2;
  // F(3, 20) = 3.10 is the tables' 5 % point (mpmath: 0.04992453304568); F(2, 34) = 3.276 likewise.
  EXPECT_NEAR(sim::fUpperTail(3.1, 3, 20), 0.0499245330456787, 1e-12);
  EXPECT_NEAR(sim::fUpperTail(3.2759, 2, 34), 0.05, 1e-4);
  EXPECT_EQ(sim::fUpperTail(0.0, 2, 34), 1.0);
  EXPECT_EQ(sim::fUpperTail(INFINITY, 2, 34), 0.0);
}

TEST(Stats, PairedTTestByHand) {
  // Differences (1, 3, 2): mean 2, sd 1, t = 2 / (1 / sqrt 3) = 2 sqrt 3 with 2 df.
  const sim::PairedTTest r = sim::pairedTTest({3, 5, 4}, {2, 2, 2});
  EXPECT_EQ(r.n, 3);
  EXPECT_EQ(r.df, 2);
  EXPECT_DOUBLE_EQ(r.mean_a, 4.0);
  EXPECT_DOUBLE_EQ(r.mean_b, 2.0);
  EXPECT_DOUBLE_EQ(r.mean_diff, 2.0);
  EXPECT_NEAR(r.sd_diff, 1.0, 1e-15);
  EXPECT_NEAR(r.t, 2.0 * std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(r.p, 1.0 - r.t / std::sqrt(2.0 + r.t * r.t), 1e-13);
  // Swapped: t changes sign, p does not.
  const sim::PairedTTest s = sim::pairedTTest({2, 2, 2}, {3, 5, 4});
  EXPECT_NEAR(s.t, -r.t, 1e-14);
  EXPECT_NEAR(s.p, r.p, 1e-15);
  // No spread: an infinite t when the means differ, NaN when they do not.
  const sim::PairedTTest c = sim::pairedTTest({1, 2, 3}, {0, 1, 2});
  EXPECT_TRUE(std::isinf(c.t) && c.t > 0);
  EXPECT_EQ(c.p, 0.0);
  EXPECT_TRUE(std::isnan(sim::pairedTTest({100, 100}, {100, 100}).t));
  EXPECT_THROW_MSG((void)sim::pairedTTest({1, 2}, {1}), InputError, "same size");
  EXPECT_THROW_MSG((void)sim::pairedTTest({1}, {1}), InputError, ">= 2");
}

TEST(Stats, OneWayRepeatedMeasuresByHand) {
  // Three subjects (rows) under three conditions: condition means 3, 6, 9, subject means 5, 7, 6,
  // grand mean 6. SS_condition = 3 (9 + 0 + 9) = 54 (df 2), SS_subject = 3 (1 + 1 + 0) = 6,
  // SS_total = 66, SS_error = 66 - 54 - 6 = 6 (df 4): F = 27 / 1.5 = 18, p = (1 + 2 * 18 / 4)^-2 = 0.01.
  const std::vector<std::vector<double>> y{{3, 4, 2}, {5, 6, 7}, {7, 11, 9}};  // y[condition][subject]
  const sim::AnovaEffect e = sim::oneWayRepeatedMeasures(y, "assistance");
  EXPECT_EQ(e.name, "assistance");
  EXPECT_NEAR(e.ss, 54.0, 1e-12);
  EXPECT_NEAR(e.ss_error, 6.0, 1e-12);
  EXPECT_EQ(e.df, 2);
  EXPECT_EQ(e.df_error, 4);
  EXPECT_NEAR(e.f, 18.0, 1e-12);
  EXPECT_NEAR(e.p, 0.01, 1e-14);
  // Adding a constant per subject (between-subject offsets) changes nothing.
  std::vector<std::vector<double>> shifted = y;
  for (auto& level : shifted)
    for (std::size_t k = 0; k < level.size(); ++k) level[k] += 10.0 * static_cast<double>(k);
  EXPECT_NEAR(sim::oneWayRepeatedMeasures(shifted, "a").f, 18.0, 1e-10);
  // Identical conditions: no effect and no error (NaN, not a significant result).
  EXPECT_TRUE(std::isnan(sim::oneWayRepeatedMeasures({{1, 2}, {1, 2}}, "a").p));
  // 100 % success in every cell of 18 participants: the rounding of the means is no effect.
  const std::vector<std::vector<std::vector<double>>> all(
      2, std::vector<std::vector<double>>(3, std::vector<double>(18, 100.0)));
  for (const auto& effect : sim::twoWayRepeatedMeasures(all, "mapping", "assistance"))
    EXPECT_TRUE(std::isnan(effect.f) && std::isnan(effect.p)) << effect.name << ": F = " << effect.f;
  EXPECT_TRUE(std::isnan(sim::oneWayRepeatedMeasures(all[0], "a").p));
  // One participant below 100 % in one cell: a finite F (its own error term is not zero).
  std::vector<std::vector<double>> one = all[0];
  one[2][4] = 100.0 * 5 / 6;
  const sim::AnovaEffect e1 = sim::oneWayRepeatedMeasures(one, "a");
  EXPECT_NEAR(e1.f, 1.0, 1e-9);  // a single deviant value gives F = 1 for any size (SS split evenly)
  EXPECT_THROW_MSG((void)sim::oneWayRepeatedMeasures({{1, 2}, {1}}, "a"), InputError, "same subjects");
}

TEST(Stats, RepeatedMeasuresAgreeWithPairedTests) {
  // Two independent algorithms on random data: with two levels F = t^2 and both give one p; in the
  // two-way design each main effect is the one-way ANOVA of the means over the other factor, and
  // with two levels of A the interaction is the one-way ANOVA of the differences A1 - A2 over B.
  SplitMix64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t n = 3 + static_cast<std::size_t>(trial % 16);
    const std::vector<double> a = randomSample(rng, n, 0.4), b = randomSample(rng, n, 0.0);
    const sim::PairedTTest t = sim::pairedTTest(a, b);
    const sim::AnovaEffect e = sim::oneWayRepeatedMeasures({a, b}, "x");
    EXPECT_NEAR(e.f, t.t * t.t, 1e-9 * (1 + e.f));
    EXPECT_NEAR(e.p, t.p, 1e-12);

    std::vector<std::vector<std::vector<double>>> y(2, std::vector<std::vector<double>>(3));
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) y[i][j] = randomSample(rng, n, 0.3 * i + 0.5 * j * (trial % 3));
    const std::vector<sim::AnovaEffect> two = sim::twoWayRepeatedMeasures(y, "mapping", "assistance");
    ASSERT_EQ(two.size(), 3u);
    EXPECT_EQ(two[2].name, "mapping x assistance");
    EXPECT_EQ(two[0].df, 1);
    EXPECT_EQ(two[0].df_error, static_cast<int>(n) - 1);
    EXPECT_EQ(two[1].df_error, 2 * (static_cast<int>(n) - 1));
    EXPECT_EQ(two[2].df, 2);
    std::vector<double> mean_a0(n, 0.0), mean_a1(n, 0.0);
    std::vector<std::vector<double>> mean_b(3, std::vector<double>(n)), diff(3, std::vector<double>(n));
    for (std::size_t k = 0; k < n; ++k)
      for (int j = 0; j < 3; ++j) {
        mean_a0[k] += y[0][j][k] / 3;
        mean_a1[k] += y[1][j][k] / 3;
        mean_b[j][k] = (y[0][j][k] + y[1][j][k]) / 2;
        diff[j][k] = y[0][j][k] - y[1][j][k];
      }
    const sim::PairedTTest ta = sim::pairedTTest(mean_a0, mean_a1);
    EXPECT_NEAR(two[0].f, ta.t * ta.t, 1e-9 * (1 + two[0].f));
    EXPECT_NEAR(two[0].p, ta.p, 1e-11);
    const sim::AnovaEffect eb = sim::oneWayRepeatedMeasures(mean_b, "b");
    EXPECT_NEAR(two[1].f, eb.f, 1e-9 * (1 + eb.f));
    EXPECT_NEAR(two[1].p, eb.p, 1e-11);
    const sim::AnovaEffect ed = sim::oneWayRepeatedMeasures(diff, "d");
    EXPECT_NEAR(two[2].f, ed.f, 1e-9 * (1 + ed.f));
    EXPECT_NEAR(two[2].p, ed.p, 1e-11);
  }
}
