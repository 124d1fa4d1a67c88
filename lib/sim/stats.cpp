#include "graspmap/sim/stats.hpp"

#include <cmath>
#include <limits>

#include "graspmap/core/error.hpp"

namespace graspmap::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The continued fraction of I_x(a, b) (modified Lentz), converging fast for x < (a + 1)/(a + b + 2).
double betaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));  // even step
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));  // odd step
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}

/// F and its p from the sums of squares and degrees of freedom of an effect and its error term.
/// `scale`: the data's raw sum of squares; sums of squares below 1e-20 of it (1e-10 in standard
/// deviations) are the rounding of an exact zero (e.g. a success rate of 100 % in every cell).
AnovaEffect effect(std::string name, double ss, int df, double ss_error, int df_error, double scale) {
  AnovaEffect e{std::move(name), ss, ss_error, df, df_error, 0.0, 0.0};
  const double noise = 1e-20 * scale;
  const bool no_error = ss_error <= noise, no_effect = ss <= noise;
  if (no_error) {
    e.f = no_effect ? kNaN : kInf;
    e.p = no_effect ? kNaN : 0.0;
    return e;
  }
  e.f = (ss / df) / (ss_error / df_error);
  e.p = fUpperTail(e.f, df, df_error);
  return e;
}

double meanOf(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

double regularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0 && x <= 1.0)) {
    throw InputError("regularizedIncompleteBeta(a = " + std::to_string(a) + ", b = " + std::to_string(b) +
                     ", x = " + std::to_string(x) + "): needs a > 0, b > 0 and x in [0, 1]");
  }
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * betaContinuedFraction(a, b, x) / a;
  return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

double studentTwoSidedP(double t, double df) {
  if (std::isnan(t)) return kNaN;
  if (std::isinf(t)) return 0.0;
  return regularizedIncompleteBeta(df / 2.0, 0.5, df / (df + t * t));
}

double fUpperTail(double f, double d1, double d2) {
  if (std::isnan(f)) return kNaN;
  if (f <= 0.0) return 1.0;
  if (std::isinf(f)) return 0.0;
  return regularizedIncompleteBeta(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f));
}

PairedTTest pairedTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2) {
    throw InputError("pairedTTest: needs two samples of the same size >= 2 (sizes " + std::to_string(a.size()) +
                     " and " + std::to_string(b.size()) + ")");
  }
  PairedTTest r;
  r.n = static_cast<int>(a.size());
  r.df = r.n - 1;
  r.mean_a = meanOf(a);
  r.mean_b = meanOf(b);
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  r.mean_diff = meanOf(d);
  double ss = 0.0;
  for (const double x : d) ss += (x - r.mean_diff) * (x - r.mean_diff);
  r.sd_diff = std::sqrt(ss / r.df);
  const double scale = std::fabs(r.mean_a) + std::fabs(r.mean_b);
  if (r.sd_diff <= 1e-12 * scale || r.sd_diff == 0.0) {  // no spread: only an exact zero or an infinite t
    const bool no_diff = std::fabs(r.mean_diff) <= 1e-12 * scale;
    r.t = no_diff ? kNaN : std::copysign(kInf, r.mean_diff);
    r.p = no_diff ? kNaN : 0.0;
    return r;
  }
  r.t = r.mean_diff / (r.sd_diff / std::sqrt(static_cast<double>(r.n)));
  r.p = studentTwoSidedP(r.t, r.df);
  return r;
}

AnovaEffect oneWayRepeatedMeasures(const std::vector<std::vector<double>>& y, const std::string& name) {
  const std::vector<AnovaEffect> e = twoWayRepeatedMeasures({y}, "", name);
  return e[1];
}

std::vector<AnovaEffect> twoWayRepeatedMeasures(const std::vector<std::vector<std::vector<double>>>& y,
                                                const std::string& name_a, const std::string& name_b) {
  const std::size_t na = y.size(), nb = na ? y[0].size() : 0, ns = nb ? y[0][0].size() : 0;
  const double fa = static_cast<double>(na), fb = static_cast<double>(nb), fs = static_cast<double>(ns);
  bool ragged = false;
  for (const auto& ya : y) {
    ragged = ragged || ya.size() != nb;
    for (const auto& yab : ya) ragged = ragged || yab.size() != ns;
  }
  if (ragged || na < 1 || nb < 2 || ns < 2 || (na < 2 && !name_a.empty())) {
    throw InputError(
        "repeated-measures ANOVA: needs y[" + name_a + "][" + name_b +
        "][subject] with at least two levels per factor and two subjects, the same subjects in every cell");
  }
  // Cell, level, subject and grand means.
  std::vector<std::vector<double>> cell(na, std::vector<double>(nb)), as(na, std::vector<double>(ns, 0.0)),
      bs(nb, std::vector<double>(ns, 0.0));
  std::vector<double> ma(na, 0.0), mb(nb, 0.0), msub(ns, 0.0);
  double g = 0.0;
  for (std::size_t i = 0; i < na; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      cell[i][j] = meanOf(y[i][j]);
      for (std::size_t k = 0; k < ns; ++k) {
        const double v = y[i][j][k];
        as[i][k] += v / fb;
        bs[j][k] += v / fa;
        ma[i] += v / (fb * fs);
        mb[j] += v / (fa * fs);
        msub[k] += v / (fa * fb);
        g += v / (fa * fb * fs);
      }
    }
  double scale = 0.0;
  for (const auto& ya : y)
    for (const auto& yab : ya)
      for (const double v : yab) scale += v * v;
  double ss_a = 0, ss_b = 0, ss_ab = 0, ss_as = 0, ss_bs = 0, ss_abs = 0;
  for (std::size_t i = 0; i < na; ++i) ss_a += fb * fs * (ma[i] - g) * (ma[i] - g);
  for (std::size_t j = 0; j < nb; ++j) ss_b += fa * fs * (mb[j] - g) * (mb[j] - g);
  for (std::size_t i = 0; i < na; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      const double r = cell[i][j] - ma[i] - mb[j] + g;
      ss_ab += fs * r * r;
    }
  for (std::size_t k = 0; k < ns; ++k) {
    for (std::size_t i = 0; i < na; ++i) {
      const double r = as[i][k] - ma[i] - msub[k] + g;
      ss_as += fb * r * r;
    }
    for (std::size_t j = 0; j < nb; ++j) {
      const double r = bs[j][k] - mb[j] - msub[k] + g;
      ss_bs += fa * r * r;
    }
    for (std::size_t i = 0; i < na; ++i)
      for (std::size_t j = 0; j < nb; ++j) {
        const double r = y[i][j][k] - cell[i][j] - as[i][k] - bs[j][k] + ma[i] + mb[j] + msub[k] - g;
        ss_abs += r * r;
      }
  }
  const int da = static_cast<int>(na) - 1, db = static_cast<int>(nb) - 1, ds = static_cast<int>(ns) - 1;
  std::vector<AnovaEffect> out;
  out.push_back(da > 0 ? effect(name_a, ss_a, da, ss_as, da * ds, scale) : AnovaEffect{name_a});
  out.push_back(effect(name_b, ss_b, db, ss_bs, db * ds, scale));
  out.push_back(da > 0 ? effect(name_a + " x " + name_b, ss_ab, da * db, ss_abs, da * db * ds, scale) : AnovaEffect{});
  return out;
}

}  // namespace graspmap::sim
