#pragma once
/// The statistics of the paper's Sec. IV-B, for the simulated study's per-participant means:
/// repeated-measures ANOVA (one within-subject factor, as the paper ran it per control mode, and two
/// within-subject factors, mapping x assistance), two-sided paired t-tests, and the F and t
/// distributions' tail probabilities through the regularized incomplete beta function. No
/// dependencies beyond the standard library.

#include <string>
#include <vector>

namespace graspmap::sim {

/// I_x(a, b), the regularized incomplete beta function, for a, b > 0 and x in [0, 1] (continued
/// fraction, modified Lentz; relative accuracy about 1e-14). Throws InputError outside the domain.
[[nodiscard]] double regularizedIncompleteBeta(double a, double b, double x);

/// Two-sided p of Student's t with df degrees of freedom: P(|T| >= |t|) = I_{df/(df+t^2)}(df/2, 1/2).
[[nodiscard]] double studentTwoSidedP(double t, double df);

/// Upper tail of Fisher's F(d1, d2): P(F >= f) = I_{d2/(d2+d1 f)}(d2/2, d1/2); 1 for f <= 0, 0 for f = inf.
[[nodiscard]] double fUpperTail(double f, double d1, double d2);

/// A two-sided paired-difference t-test of a - b (the same subjects, in the same order).
struct PairedTTest {
  int n = 0;  ///< pairs
  double mean_a = 0.0, mean_b = 0.0;
  double mean_diff = 0.0;  ///< mean of a - b
  double sd_diff = 0.0;    ///< sample sd of a - b (n - 1)
  double t = 0.0;  ///< mean_diff / (sd_diff / sqrt(n)); +-inf when sd_diff = 0 and mean_diff != 0, NaN when both 0
  int df = 0;      ///< n - 1
  double p = 0.0;  ///< two-sided; NaN when t is NaN
};
/// Throws InputError when the sizes differ or fewer than two pairs are given.
[[nodiscard]] PairedTTest pairedTTest(const std::vector<double>& a, const std::vector<double>& b);

/// One effect of a repeated-measures ANOVA, tested against its own effect x subject error term.
struct AnovaEffect {
  std::string name;
  double ss = 0.0, ss_error = 0.0;  ///< sums of squares of the effect and of its error term
  int df = 0, df_error = 0;
  double f = 0.0;  ///< (ss/df) / (ss_error/df_error); +inf when ss_error = 0 < ss, NaN when both are 0
  double p = 0.0;  ///< fUpperTail(f, df, df_error); NaN when f is NaN
};

/// One-way repeated-measures ANOVA: y[level][subject] (every level the same subjects). Effect
/// `name`, df = levels - 1, error df = (levels - 1)(subjects - 1). Throws InputError for fewer than
/// two levels or two subjects, or ragged input.
[[nodiscard]] AnovaEffect oneWayRepeatedMeasures(const std::vector<std::vector<double>>& y, const std::string& name);

/// Two-way repeated-measures ANOVA with both factors within subjects: y[a][b][subject]. Returns the
/// main effect of A (`name_a`), of B (`name_b`) and the interaction (`name_a x name_b`), each
/// against its own error term (A x S, B x S, A x B x S). Throws InputError as the one-way.
[[nodiscard]] std::vector<AnovaEffect> twoWayRepeatedMeasures(const std::vector<std::vector<std::vector<double>>>& y,
                                                              const std::string& name_a, const std::string& name_b);

}  // namespace graspmap::sim
